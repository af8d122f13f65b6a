// Time series tables and the OpenSim Storage file formats (.sto / .mot).
#pragma once

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace myoknee::io {

/// A time series: one row per time, one column per label. Values are as stored in the file
/// (inDegrees tells whether rotational columns are in degrees); the caller converts units.
struct Table {
  std::string name;                         ///< version=1 name line (or the file stem)
  std::string timeLabel = "time";           ///< label of the first (time) column, as written
  std::vector<std::string> labels;          ///< column labels, "time" excluded
  std::vector<double> time;                 ///< strictly increasing
  Eigen::MatrixXd data;                     ///< time.size() × labels.size()
  bool inDegrees = false;
  std::map<std::string, std::string> header;  ///< other key=value header lines, in file order by key
  std::vector<std::string> comments;        ///< free header lines that are not key=value
  std::string source;                       ///< file the table was read from, for messages

  /// Index of a column, or -1.
  int column(const std::string& label) const;
  /// Index of a column; throws InputError naming the file and the missing label.
  int requireColumn(const std::string& label) const;
  Eigen::Index rows() const { return static_cast<Eigen::Index>(time.size()); }
};

/// A table of zeros named `name`: one row per time, one column per label.
Table makeTable(const std::string& name, const std::vector<std::string>& labels, const std::vector<double>& time);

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
