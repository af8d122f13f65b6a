// TRC marker files (tab-separated; positions in the units the header names, mm or m).
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace myoknee::io {

/// Marker trajectories. Positions are converted to metres on reading; missing samples are NaN.
struct MarkerTable {
  std::vector<std::string> markers;
  std::vector<double> time;
  Eigen::MatrixXd xyz;    ///< frames × (3 · markers), metres, NaN where missing
  double dataRate = 0;    ///< Hz, from the header
  std::string units;      ///< units as written in the file (mm, m, cm)
  std::string source;
  int origDataStartFrame = 1;  ///< capture frame of the first row (header OrigDataStartFrame; 1 when absent)

  int marker(const std::string& name) const;  ///< index or -1
  Eigen::Vector3d position(Eigen::Index frame, int marker) const {
    return xyz.block<1, 3>(frame, 3 * marker).transpose();
  }
};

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
