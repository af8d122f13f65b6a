// The EMG-channel → muscle map: a CSV file with the header `emg_channel,muscle` and one row per
// (channel, muscle) pair; a channel may drive several muscles (e.g. gmax → glmax1_r, glmax2_r,
// glmax3_r). Blank lines and lines starting with '#' are ignored; fields are trimmed.
#pragma once

#include <string>
#include <vector>

namespace myoknee::io {

struct EmgMapEntry {
  std::string channel, muscle;
  int line = 0;  ///< line in the file, for messages
};

struct EmgMap {
  std::vector<EmgMapEntry> entries;  ///< in file order
  std::string source;                ///< file the map was read from

  /// The distinct channels in order of first appearance.
  std::vector<std::string> channels() const;
};

/// Reads the map. Throws InputError (file, line, what was expected) for a missing or wrong
/// header, a row without exactly two non-empty fields, a muscle mapped twice, or no rows.
EmgMap readEmgMap(const std::string& path);

}  // namespace myoknee::io
