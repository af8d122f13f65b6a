// The EMG-channel → muscle map: a CSV file with the header `emg_channel,muscle` and one row per
// (channel, muscle) pair; a channel may drive several muscles (e.g. gmax → glmax1_r, glmax2_r,
// glmax3_r). With the header `emg_channel,muscle,weight` a muscle may also take several channels,
// its excitation the weighted sum Σ wᵢ·channelᵢ (as CEINMS's excitation generator allows, e.g.
// 0.5 vaslat + 0.5 vasmed for vasint). Blank lines and lines starting with '#' are ignored;
// fields are trimmed.
#pragma once

#include "myoknee/io/table.h"

#include <string>
#include <vector>

namespace myoknee::io {

struct EmgMapEntry {
  std::string channel, muscle;
  int line = 0;       ///< line in the file, for messages
  double weight = 1;  ///< of the channel in the muscle's excitation
};

struct EmgMap {
  std::vector<EmgMapEntry> entries;  ///< in file order
  std::string source;                ///< file the map was read from

  /// The distinct channels in order of first appearance.
  std::vector<std::string> channels() const;
  /// The distinct muscles in order of first appearance.
  std::vector<std::string> muscles() const;
};

/// Per-muscle excitations from per-channel columns: one column per distinct muscle (map order),
/// Σ weight · channel over its rows; times, name and source from `channels`. Throws InputError
/// naming `channels.source` and a channel it lacks.
Table excitationsPerMuscle(const EmgMap& map, const Table& channels);

/// Per-muscle EMG excitations of a model from an envelopes table (time + one column per channel,
/// normalised) through `map`: one column per mapped muscle, values as given (excitationsPerMuscle).
/// Without a map (null) the table holds per-muscle excitations (what `myoknee emg` writes): its
/// columns named as `muscles` are taken, the others named in one entry of `warnings`; none is an
/// error. Throws InputError naming the map line of a muscle not in `muscles`, a channel the table
/// lacks, or the channel and time of a NaN in a mapped channel (NaN elsewhere is not read).
Table muscleExcitations(const Table& emg, const EmgMap* map, const std::vector<std::string>& muscles,
                        std::vector<std::string>& warnings);

/// readSto(emgFile) (NaN allowed where no muscle reads it), readEmgMap(mapFile) ("" = no map),
/// then muscleExcitations: the one reading of an EMG file for a model's muscles.
Table readMuscleExcitations(const std::string& emgFile, const std::string& mapFile, const std::vector<std::string>& muscles,
                            std::vector<std::string>& warnings);

/// Reads the map. Throws InputError (file, line, what was expected) for a missing or wrong
/// header, a row without exactly two (three with weights) non-empty fields, a weight that is not
/// a finite number > 0, a muscle mapped twice without a weight column (or to one channel twice),
/// or no rows.
EmgMap readEmgMap(const std::string& path);

}  // namespace myoknee::io
