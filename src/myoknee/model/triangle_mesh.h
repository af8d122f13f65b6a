// An indexed triangle mesh: what io/mesh reads (STL, VTP, OBJ) and the contact meshes are built from.
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace myoknee::model {

/// An indexed triangle mesh, in the units of the file (OpenSim meshes are in metres).
/// Duplicate STL vertices are merged exactly (bitwise-equal coordinates) so that triangle
/// adjacency can be computed.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
  std::string source;
};

}  // namespace myoknee::model
