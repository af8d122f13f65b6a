#include "myoknee/io/contact_vtp.h"

#include "myoknee/error.h"
#include "myoknee/version.h"
#include "myoknee/io/atomic_file.h"

#include <fmt/format.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace myoknee::io {

namespace {

bool littleEndianHost() {
  const std::uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

/// The appended arrays in the order they are declared: their XML offsets.
class Appended {
 public:
  /// Declares the next array (its appended block `bytes` long, header included) and returns its
  /// format and offset attributes.
  std::string declare(std::uint64_t bytes) {
    const std::uint64_t offset = size_;
    size_ += bytes;
    return fmt::format("format=\"appended\" offset=\"{}\"", offset);
  }

 private:
  std::uint64_t size_ = 0;
};

constexpr std::uint64_t kBlockSize = 32768;  // VTK's default compression block

void appendBytes(std::vector<unsigned char>& out, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  out.insert(out.end(), p, p + n);
}

/// The appended block of one array: raw ([UInt64 n][n bytes]) or as vtkZLibDataCompressor
/// (header [blocks, block size, partial last size, compressed sizes…], then the deflated blocks).
void encode(const void* data, std::uint64_t bytes, VtpCompression compression, std::vector<unsigned char>& out) {
  out.clear();
  if (compression == VtpCompression::None) {
    appendBytes(out, &bytes, sizeof bytes);
    appendBytes(out, data, bytes);
    return;
  }
  const std::uint64_t blocks = (bytes + kBlockSize - 1) / kBlockSize, last = bytes % kBlockSize;
  const std::uint64_t head[3] = {blocks, kBlockSize, last};
  appendBytes(out, head, sizeof head);
  const std::size_t sizesAt = out.size();
  out.resize(out.size() + blocks * sizeof(std::uint64_t));
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::uint64_t b = 0; b < blocks; ++b) {
    const uLong n = static_cast<uLong>(std::min<std::uint64_t>(kBlockSize, bytes - b * kBlockSize));
    uLongf packed = compressBound(n);
    const std::size_t at = out.size();
    out.resize(at + packed);
    if (compress2(out.data() + at, &packed, p + b * kBlockSize, n, Z_BEST_SPEED) != Z_OK)
      throw std::runtime_error("writeContactVtp: zlib compress2 failed");
    out.resize(at + packed);
    const std::uint64_t size = packed;
    std::memcpy(out.data() + sizesAt + b * sizeof(std::uint64_t), &size, sizeof size);
  }
}

}  // namespace

void writeContactVtp(const std::string& path, const std::vector<Eigen::Vector3d>& vertices,
                     const std::vector<std::array<int, 3>>& triangles, const std::vector<CellArray>& cells,
                     VtpCompression compression) {
  ContactVtpWriter(compression).write(path, vertices, triangles, cells);
}

void ContactVtpWriter::write(const std::string& path, const std::vector<Eigen::Vector3d>& vertices,
                             const std::vector<std::array<int, 3>>& triangles, const std::vector<CellArray>& cells) {
  for (const auto& c : cells)
    if (!c.values || c.values->size() != triangles.size())
      throw InputError(inputMessage(path, c.name, fmt::format("expected {} per-triangle values", triangles.size())));
  if (!littleEndianHost()) throw std::logic_error("writeContactVtp: raw VTP output is written for little-endian hosts only");
  const std::uint64_t nv = vertices.size(), nt = triangles.size();
  // Float32 copies (a visualisation file; the .sto tables hold the full-precision results).
  std::vector<float>& points = points_;
  points.resize(3 * nv);
  for (std::uint64_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) points[3 * i + k] = static_cast<float>(vertices[i][k]);
  std::vector<std::vector<float>>& cellValues = cells_;
  cellValues.resize(cells.size());
  for (size_t c = 0; c < cells.size(); ++c) cellValues[c].assign(cells[c].values->begin(), cells[c].values->end());
  std::vector<std::int32_t>&connectivity = connectivity_, &offsets = offsets_;
  connectivity.resize(3 * nt);
  offsets.resize(nt);
  for (std::uint64_t i = 0; i < nt; ++i) {
    for (int k = 0; k < 3; ++k) connectivity[3 * i + k] = triangles[i][k];
    offsets[i] = static_cast<std::int32_t>(3 * (i + 1));
  }

  // Every array's appended block (points, cells, connectivity, offsets), so the offsets are known.
  encoded_.resize(cells.size() + 3);
  encode(points.data(), points.size() * sizeof(float), compression_, encoded_[0]);
  for (size_t c = 0; c < cells.size(); ++c)
    encode(cellValues[c].data(), cellValues[c].size() * sizeof(float), compression_, encoded_[1 + c]);
  encode(connectivity.data(), connectivity.size() * sizeof(std::int32_t), compression_, encoded_[cells.size() + 1]);
  encode(offsets.data(), offsets.size() * sizeof(std::int32_t), compression_, encoded_[cells.size() + 2]);

  Appended appended;
  AtomicFile file(path);
  std::ostream& out = file.stream();
  out << "<?xml version=\"1.0\"?>\n" << xmlWrittenByComment() << "\n"
         "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\""
      << (compression_ == VtpCompression::ZLib ? " compressor=\"vtkZLibDataCompressor\"" : "") << ">\n  <PolyData>\n";
  out << fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
                     "NumberOfPolys=\"{}\">\n",
                     nv, nt);
  out << "      <Points>\n        <DataArray type=\"Float32\" NumberOfComponents=\"3\" "
      << appended.declare(encoded_[0].size()) << "/>\n      </Points>\n";
  out << "      <CellData";
  if (!cells.empty()) out << " Scalars=\"" << cells.front().name << "\"";
  out << ">\n";
  for (size_t c = 0; c < cells.size(); ++c)
    out << "        <DataArray type=\"Float32\" Name=\"" << cells[c].name << "\" "
        << appended.declare(encoded_[1 + c].size()) << "/>\n";
  out << "      </CellData>\n";
  out << "      <Polys>\n        <DataArray type=\"Int32\" Name=\"connectivity\" "
      << appended.declare(encoded_[cells.size() + 1].size()) << "/>\n";
  out << "        <DataArray type=\"Int32\" Name=\"offsets\" " << appended.declare(encoded_[cells.size() + 2].size())
      << "/>\n      </Polys>\n    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _";
  for (const auto& e : encoded_) out.write(reinterpret_cast<const char*>(e.data()), static_cast<std::streamsize>(e.size()));
  out << "\n  </AppendedData>\n</VTKFile>\n";
  file.commit();
}

void writePvd(const std::string& path, const std::vector<PvdEntry>& series) {
  AtomicFile file(path);
  std::ostream& out = file.stream();
  out << "<?xml version=\"1.0\"?>\n" << xmlWrittenByComment() << "\n"
         "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
         "  <Collection>\n";
  for (const auto& e : series)
    out << fmt::format("    <DataSet timestep=\"{:.9g}\" group=\"\" part=\"{}\" file=\"{}\"/>\n", e.time, e.part, e.file);
  out << "  </Collection>\n</VTKFile>\n";
  file.commit();
}

}  // namespace myoknee::io
