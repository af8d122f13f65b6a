// TRC marker files (tab-separated; positions in the units the header names, mm or m): readTrc and
// writeTrc of a MarkerTable (myoknee/marker_table.h).
#pragma once

#include "myoknee/marker_table.h"

#include <string>
#include <vector>

namespace myoknee::io {

// The type lives below the readers (myoknee/marker_table.h, issue 24 item 5); io::MarkerTable, as
// the readers, study/, the tool and the tests spell it, names the same type.
using myoknee::MarkerTable;

/// Per marker, the number of samples at exactly (0, 0, 0): how some exporters (the Grand Challenge
/// trials among them) write gaps. Empty when there are none.
std::vector<std::pair<std::string, int>> zeroSamples(const MarkerTable& t);

/// Turns every sample at exactly (0, 0, 0) into a gap (NaN); returns how many samples changed.
/// Only for files that write gaps so: a marker really at the lab origin becomes a gap too.
int zeroSamplesToGaps(MarkerTable& t);

/// Reads a .trc. Throws InputError for unknown units, truncated rows, missing header lines.
/// Empty fields and rows shorter than the marker count are gaps: a marker with any coordinate
/// missing is NaN in all three. Also rejected (with the line): NumMarkers or NumFrames that
/// disagree with the file, duplicate marker names, non-numeric values, extra non-empty fields,
/// time that does not increase, no frames, and (plausibility) a coordinate beyond ±100 m (mm declared as m).
MarkerTable readTrc(const std::string& path);

}  // namespace myoknee::io

namespace myoknee::io {

/// Writes a .trc (PathFileType 4, tab-separated) in the given units ("mm" or "m"), missing markers
/// as NaN (OpenSim's TRCFileAdapter refuses rows ending in empty fields), OrigDataStartFrame from
/// the table, atomically. Throws InputError for other units or inconsistent sizes.
void writeTrc(const MarkerTable& markers, const std::string& path, const std::string& units = "mm");

}  // namespace myoknee::io
