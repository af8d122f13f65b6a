// Triangle meshes: STL (ASCII and binary), VTK XML PolyData (.vtp, ASCII arrays), Wavefront .obj.
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace myoknee::io {

/// An indexed triangle mesh, in the units of the file (OpenSim meshes are in metres).
/// Duplicate STL vertices are merged exactly (bitwise-equal coordinates) so that triangle
/// adjacency can be computed.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
  std::string source;
};

/// Reads a mesh, choosing the format by extension (.stl, .vtp, .obj; case-insensitive).
/// Throws InputError (file, what is wrong) for a missing file, an unknown extension, a
/// truncated binary STL, or indices out of range.
TriangleMesh readMesh(const std::string& path);

/// Writes a mesh as a binary STL, atomically.
void writeStl(const TriangleMesh& mesh, const std::string& path);

}  // namespace myoknee::io
