#include "myoknee/io/contact_vtp.h"

#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"

#include <fmt/format.h>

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

/// The appended arrays in the order they are declared: their XML and their bytes.
class Appended {
 public:
  /// Declares the next array (`bytes` long) and returns its format and offset attributes.
  std::string declare(std::uint64_t bytes) {
    const std::uint64_t offset = size_;
    size_ += sizeof(std::uint64_t) + bytes;
    return fmt::format("format=\"appended\" offset=\"{}\"", offset);
  }
  static void block(std::ostream& out, const void* data, std::uint64_t bytes) {
    out.write(reinterpret_cast<const char*>(&bytes), sizeof bytes);
    out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
  }

 private:
  std::uint64_t size_ = 0;
};

}  // namespace

void writeContactVtp(const std::string& path, const std::vector<Eigen::Vector3d>& vertices,
                     const std::vector<std::array<int, 3>>& triangles, const std::vector<CellArray>& cells) {
  ContactVtpWriter().write(path, vertices, triangles, cells);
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

  Appended appended;
  AtomicFile file(path);
  std::ostream& out = file.stream();
  out << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
         "  <PolyData>\n";
  out << fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
                     "NumberOfPolys=\"{}\">\n",
                     nv, nt);
  out << "      <Points>\n        <DataArray type=\"Float32\" NumberOfComponents=\"3\" "
      << appended.declare(points.size() * sizeof(float)) << "/>\n      </Points>\n";
  out << "      <CellData";
  if (!cells.empty()) out << " Scalars=\"" << cells.front().name << "\"";
  out << ">\n";
  for (size_t c = 0; c < cells.size(); ++c)
    out << "        <DataArray type=\"Float32\" Name=\"" << cells[c].name << "\" "
        << appended.declare(cellValues[c].size() * sizeof(float)) << "/>\n";
  out << "      </CellData>\n";
  out << "      <Polys>\n        <DataArray type=\"Int32\" Name=\"connectivity\" "
      << appended.declare(connectivity.size() * sizeof(std::int32_t)) << "/>\n";
  out << "        <DataArray type=\"Int32\" Name=\"offsets\" " << appended.declare(offsets.size() * sizeof(std::int32_t))
      << "/>\n      </Polys>\n    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _";
  Appended::block(out, points.data(), points.size() * sizeof(float));
  for (const auto& v : cellValues) Appended::block(out, v.data(), v.size() * sizeof(float));
  Appended::block(out, connectivity.data(), connectivity.size() * sizeof(std::int32_t));
  Appended::block(out, offsets.data(), offsets.size() * sizeof(std::int32_t));
  out << "\n  </AppendedData>\n</VTKFile>\n";
  file.commit();
}

void writePvd(const std::string& path, const std::vector<PvdEntry>& series) {
  AtomicFile file(path);
  std::ostream& out = file.stream();
  out << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
         "  <Collection>\n";
  for (const auto& e : series)
    out << fmt::format("    <DataSet timestep=\"{:.9g}\" group=\"\" part=\"{}\" file=\"{}\"/>\n", e.time, e.part, e.file);
  out << "  </Collection>\n</VTKFile>\n";
  file.commit();
}

}  // namespace myoknee::io
