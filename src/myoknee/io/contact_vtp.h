// Contact pressure maps for ParaView: one VTK XML PolyData file (.vtp) per mesh and frame with
// the mesh's points and per-triangle CellData as raw little-endian binary in an <AppendedData>
// block, and a ParaView data collection (.pvd) listing the series (one part per mesh).
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace myoknee::io {

/// A per-triangle array written as CellData (one component; stored as Float32).
struct CellArray {
  std::string name;
  const std::vector<double>* values = nullptr;
};

/// Writes the mesh (vertices as given, e.g. posed in ground; stored as Float32) with `cells` as
/// CellData, atomically: VTKFile version 1.0, header_type UInt64, every array appended raw as
/// [UInt64 byte count][bytes] at its `offset` after the '_' that opens <AppendedData>.
/// Throws InputError when an array's size differs from the triangle count (nothing written).
/// The writer keeps its conversion buffers, so a series of maps of one mesh does not reallocate.
class ContactVtpWriter {
 public:
  void write(const std::string& path, const std::vector<Eigen::Vector3d>& vertices, const std::vector<std::array<int, 3>>& triangles,
             const std::vector<CellArray>& cells);

 private:
  std::vector<float> points_;
  std::vector<std::vector<float>> cells_;
  std::vector<std::int32_t> connectivity_, offsets_;
};

/// One map with a writer of its own.
void writeContactVtp(const std::string& path, const std::vector<Eigen::Vector3d>& vertices,
                     const std::vector<std::array<int, 3>>& triangles, const std::vector<CellArray>& cells);

/// One data set of a .pvd collection: time, part (e.g. the mesh) and file relative to the .pvd.
struct PvdEntry {
  double time = 0;
  int part = 0;
  std::string file;
};

/// Writes a .pvd collection, one DataSet per entry.
void writePvd(const std::string& path, const std::vector<PvdEntry>& series);

}  // namespace myoknee::io
