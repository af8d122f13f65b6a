// The labelled time series the readers fill and the algorithms take and return (coordinates,
// loads, EMG, activations, forces, contact). A core data type, below every layer: io/ reads and
// writes it (io/table.h: readSto / writeSto), mechanics/, signal/, solve/ compute with it without
// including a reader.
#pragma once

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace myoknee {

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

}  // namespace myoknee
