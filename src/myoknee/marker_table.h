// Marker trajectories: what the .trc reader fills and inverse kinematics and scaling track. A core
// data type, below every layer as myoknee/table.h is: io/ reads and writes it (io/trc.h: readTrc /
// writeTrc), mechanics/ computes with it without including a reader.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace myoknee {

/// Marker trajectories. Positions are in metres (the reader converts them); missing samples are NaN.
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

}  // namespace myoknee
