// Contact pressure maps for ParaView: one VTK XML PolyData file (.vtp) per mesh and frame with
// the mesh's points and per-triangle CellData as little-endian binary in an <AppendedData> block
// (zlib-compressed as VTK's vtkZLibDataCompressor writes it, or raw), and a ParaView data
// collection (.pvd) listing the series (one part per mesh).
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

/// How the appended arrays are stored.
enum class VtpCompression {
  None,  ///< raw: [UInt64 byte count][bytes]
  ZLib,  ///< compressor="vtkZLibDataCompressor": the bytes cut into blocks of 32768, each deflated
         ///< (zlib format), preceded by the UInt64 header [blocks, block size, size of a partial
         ///< last block (0: full), compressed size of each block]
};

/// Writes the mesh (vertices as given, e.g. posed in ground; stored as Float32) with `cells` as
/// CellData, atomically: VTKFile version 1.0, header_type UInt64, every array appended (raw or
/// compressed, VtpCompression) at its `offset` after the '_' that opens <AppendedData>.
/// Throws InputError when an array's size differs from the triangle count (nothing written).
/// The writer keeps its conversion buffers, so a series of maps of one mesh does not reallocate.
class ContactVtpWriter {
 public:
  explicit ContactVtpWriter(VtpCompression compression = VtpCompression::ZLib) : compression_(compression) {}
  VtpCompression compression() const { return compression_; }
  void write(const std::string& path, const std::vector<Eigen::Vector3d>& vertices, const std::vector<std::array<int, 3>>& triangles,
             const std::vector<CellArray>& cells);

 private:
  std::vector<float> points_;
  std::vector<std::vector<float>> cells_;
  std::vector<std::int32_t> connectivity_, offsets_;
  VtpCompression compression_;
  std::vector<std::vector<unsigned char>> encoded_;  ///< per array: its appended block (header + data)
};

/// One map with a writer of its own.
void writeContactVtp(const std::string& path, const std::vector<Eigen::Vector3d>& vertices,
                     const std::vector<std::array<int, 3>>& triangles, const std::vector<CellArray>& cells,
                     VtpCompression compression = VtpCompression::ZLib);

/// One data set of a .pvd collection: time, part (e.g. the mesh) and file relative to the .pvd.
struct PvdEntry {
  double time = 0;
  int part = 0;
  std::string file;
};

/// Writes a .pvd collection, one DataSet per entry.
void writePvd(const std::string& path, const std::vector<PvdEntry>& series);

}  // namespace myoknee::io
