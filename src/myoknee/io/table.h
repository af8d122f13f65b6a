// The OpenSim Storage file formats (.sto / .mot): readSto and writeSto of a Table (myoknee/table.h).
#pragma once

#include "myoknee/table.h"

#include <string>

namespace myoknee::io {

// The type lives below the readers (myoknee/table.h, issue 24 item 5); these names keep io::Table
// and io::makeTable, as readers, writers, study/ and the tool spell them, meaning the same type.
using myoknee::Table;
using myoknee::makeTable;

/// Reads an OpenSim .sto/.mot file: the version=1 header (name line first) or version=3
/// (starts with key=value lines, no name line), ending with `endheader`, then a label row and
/// whitespace-separated numbers. Throws InputError (file, line, what was expected) for a missing
/// endheader, a row with the wrong number of values, a non-numeric value, NaN, or time that is
/// not increasing. `allowNaN` admits NaN values (e.g. marker gaps), never in the time column.
/// Also rejected: a file without data rows, infinite values, duplicate or empty labels, nRows/nColumns that disagree with
/// the file, inDegrees other than yes/no. The first column is time whatever its label
/// (kept in timeLabel); nRows, nColumns, inDegrees and version are interpreted, not kept in
/// `header`; a first line without '=' is the name, else the name is the file stem.
Table readSto(const std::string& path, bool allowNaN = false);

/// Writes a version=1 .sto with full precision (shortest round-trip), atomically (a temporary file
/// renamed into place), so a failed write leaves no partial file. Writes header entries and comments
/// after inDegrees. Throws InputError (nothing written) if the data size disagrees with time/labels, a
/// label is empty or holds a tab, time is not finite and increasing, or a value is infinite or NaN
/// (OpenSim's Storage reads no NaN; an undefined quantity is written as 0 with a flag column).
void writeSto(const Table& table, const std::string& path);

}  // namespace myoknee::io
