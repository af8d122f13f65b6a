// Reading triangle meshes (STL binary/ASCII, VTK XML PolyData, Wavefront OBJ) and writing binary STL.
#include "myoknee/io/mesh.h"

#include "myoknee/io/osim_xml.h"

#include "myoknee/error.h"
#include "myoknee/version.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/text_scan.h"

#include <Eigen/Geometry>
#include <pugixml.hpp>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string_view>

namespace myoknee::io {
namespace {

namespace fs = std::filesystem;
using text::lineRef;
using text::nextToken;

// Binary STL is little-endian; the float and integer copies below assume a little-endian host.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "binary STL I/O assumes a little-endian host");

// ---------------------------------------------------------------------------------------------
// Shared helpers

// Merges bitwise-identical vertices: each distinct (x, y, z) gets one index. -0.0 is folded into
// +0.0 first, so the two zeros (geometrically the same point) share a vertex. An open-addressing
// hash table of vertex indices (linear probing, load factor at most 1/2) keeps this to a few
// nanoseconds per vertex with no per-entry allocation.
class VertexMerger {
 public:
  VertexMerger(model::TriangleMesh& mesh, std::size_t expected) : mesh_(mesh) {
    std::size_t capacity = 64;
    while (capacity < 2 * expected) capacity *= 2;
    slots_.assign(capacity, -1);
  }

  int add(double x, double y, double z) {
    const Eigen::Vector3d v(x + 0.0, y + 0.0, z + 0.0);
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = hash(v) & mask;; i = (i + 1) & mask) {
      const int k = slots_[i];
      if (k < 0) {
        slots_[i] = static_cast<int>(mesh_.vertices.size());
        mesh_.vertices.push_back(v);
        if (2 * mesh_.vertices.size() > slots_.size()) grow();
        return static_cast<int>(mesh_.vertices.size()) - 1;
      }
      if (sameBits(mesh_.vertices[k], v)) return k;
    }
  }

 private:
  static bool sameBits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0;
  }
  static std::size_t hash(const Eigen::Vector3d& v) {
    std::uint64_t h = 0x9E3779B97F4A7C15ull;
    for (int i = 0; i < 3; ++i) {
      std::uint64_t bits;
      std::memcpy(&bits, &v[i], sizeof bits);
      h ^= bits;
      h *= 0xBF58476D1CE4E5B9ull;
      h ^= h >> 31;
    }
    return static_cast<std::size_t>(h);
  }
  // Doubles the table and re-inserts every vertex index.
  void grow() {
    slots_.assign(2 * slots_.size(), -1);
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t k = 0; k < mesh_.vertices.size(); ++k) {
      std::size_t i = hash(mesh_.vertices[k]) & mask;
      while (slots_[i] >= 0) i = (i + 1) & mask;
      slots_[i] = static_cast<int>(k);
    }
  }

  model::TriangleMesh& mesh_;
  std::vector<int> slots_;
};

// Appends a polygon of vertex indices as a triangle fan (v0, vi, vi+1).
void addFan(model::TriangleMesh& mesh, const std::vector<int>& poly) {
  for (std::size_t i = 1; i + 1 < poly.size(); ++i) mesh.triangles.push_back({poly[0], poly[i], poly[i + 1]});
}

std::string lowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// A number as the mesh formats write it (decimal or scientific, optional sign).
bool parseNumber(std::string_view token, double& v) { return text::parseDouble(token, v) == text::NumberStatus::ok; }

// ---------------------------------------------------------------------------------------------
// STL

// Binary STL: 80-byte header, uint32 triangle count, then per triangle 12 little-endian float32
// (normal, three vertices) and a uint16 attribute: 50 bytes.
void readBinaryStl(const std::string& path, const std::string& bytes, std::uint32_t count, model::TriangleMesh& mesh) {
  mesh.triangles.reserve(count);
  mesh.vertices.reserve(count / 2 + 16);
  VertexMerger merge(mesh, count / 2 + 16);
  const char* p = bytes.data() + 84;
  for (std::uint32_t t = 0; t < count; ++t, p += 50) {
    float f[9];
    std::memcpy(f, p + 12, sizeof f);
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) tri[k] = merge.add(f[3 * k], f[3 * k + 1], f[3 * k + 2]);
    mesh.triangles.push_back(tri);
  }
}

// ASCII STL: solid / facet normal / outer loop / vertex x y z (three or more) / endloop / endfacet /
// endsolid. Loops with more than three vertices are fanned.
void readAsciiStl(const std::string& path, const std::string& bytes, model::TriangleMesh& mesh) {
  VertexMerger merge(mesh, bytes.size() / 200);
  text::LineReader lines(bytes);
  std::string_view line;
  std::vector<int> loop;
  bool inLoop = false, inFacet = false, ended = false;
  while (lines.next(line)) {
    std::string_view rest = line;
    const std::string_view key = nextToken(rest);
    if (key.empty()) continue;
    if (ended) throw InputError(inputMessage(path, lineRef(lines.lineNumber()), "unexpected \"" + std::string(key) + "\" after endsolid"));
    if (key == "solid") continue;
    if (key == "endsolid") {
      if (inFacet) throw InputError(inputMessage(path, lineRef(lines.lineNumber()), "expected endfacet before endsolid"));
      ended = true;
      continue;
    }
    if (key == "facet") {
      if (inFacet || inLoop) throw InputError(inputMessage(path, lineRef(lines.lineNumber()), "expected endfacet before a new facet"));
      inFacet = true;
      continue;
    }
    if (key == "endfacet") {
      if (!inFacet || inLoop) throw InputError(inputMessage(path, lineRef(lines.lineNumber()), "endfacet without a complete facet"));
      inFacet = false;
      continue;
    }
    if (key == "outer") {
      if (inLoop) throw InputError(inputMessage(path, lineRef(lines.lineNumber()), "expected endloop before a new outer loop"));
      inLoop = true;
      loop.clear();
    } else if (key == "vertex") {
      double x, y, z;
      if (!inLoop) throw InputError(inputMessage(path, lineRef(lines.lineNumber()), "vertex outside an outer loop"));
      if (!parseNumber(nextToken(rest), x) || !parseNumber(nextToken(rest), y) || !parseNumber(nextToken(rest), z))
        throw InputError(inputMessage(path, lineRef(lines.lineNumber()), "expected \"vertex x y z\" with three numbers"));
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
        throw InputError(inputMessage(path, lineRef(lines.lineNumber()), "expected a vertex of three finite numbers"));
      loop.push_back(merge.add(x, y, z));
    } else if (key == "endloop") {
      if (!inLoop || loop.size() < 3)
        throw InputError(inputMessage(path, lineRef(lines.lineNumber()), "expected at least three vertices before endloop"));
      addFan(mesh, loop);
      inLoop = false;
    } else {
      throw InputError(inputMessage(path, lineRef(lines.lineNumber()),
                                    "unexpected \"" + std::string(key) + "\" (expected an ASCII STL keyword)"));
    }
  }
  if (inLoop) throw InputError(inputMessage(path, lineRef(lines.lineNumber()), "file ends inside an outer loop"));
  if (inFacet) throw InputError(inputMessage(path, lineRef(lines.lineNumber()), "file ends inside a facet (truncated?)"));
  if (!ended) throw InputError(inputMessage(path, lineRef(lines.lineNumber()), "file ends without endsolid (truncated?)"));
}

// Binary or ASCII is decided by size: a binary STL is exactly 84 + 50 n bytes where n is the
// count at byte 80 (binary files may also start with "solid"); otherwise a file starting with
// "solid" (and has no NUL byte in its first KiB) is ASCII, and anything else is a truncated or corrupt binary STL.
void readStl(const std::string& path, const std::string& bytes, model::TriangleMesh& mesh) {
  std::uint32_t count = 0;
  if (bytes.size() >= 84) std::memcpy(&count, bytes.data() + 80, 4);
  const std::uint64_t expected = 84 + 50 * static_cast<std::uint64_t>(count);
  if (bytes.size() >= 84 && bytes.size() == expected) return readBinaryStl(path, bytes, count, mesh);
  const std::size_t start = std::min(bytes.find_first_not_of(" \t\r\n\f\v"), bytes.size());
  const std::string_view head(bytes.data(), std::min<std::size_t>(bytes.size(), 1024));
  if (bytes.compare(start, 5, "solid") == 0 && head.find('\0') == std::string_view::npos)
    return readAsciiStl(path, bytes, mesh);
  if (bytes.size() < 84)
    throw InputError(inputMessage(path, "", "binary STL shorter than its 84-byte header (" +
                                                std::to_string(bytes.size()) + " bytes)"));
  throw InputError(inputMessage(path, "", "truncated or corrupt binary STL: header says " + std::to_string(count) +
                                              " triangles, so expected " + std::to_string(expected) +
                                              " bytes, found " + std::to_string(bytes.size())));
}

// ---------------------------------------------------------------------------------------------
// VTK XML PolyData

// Reads the values of an ASCII DataArray; other formats are reported as unsupported.
template <class T>
std::vector<T> readDataArray(const std::string& path, const pugi::xml_node& array, const std::string& what) {
  const std::string format = array.attribute("format").as_string("ascii");
  if (format != "ascii")
    throw InputError(inputMessage(path, what, "DataArray format=\"" + format +
                                                  "\" is not supported (only format=\"ascii\"; re-save the "
                                                  "file with ASCII data arrays)"));
  std::string_view text = array.text().get();
  std::vector<T> values;
  for (;;) {
    const std::string_view token = nextToken(text);
    if (token.empty()) break;
    if constexpr (std::is_floating_point_v<T>) {
      double v;
      if (!parseNumber(token, v)) throw InputError(inputMessage(path, what, "expected a number, found \"" + std::string(token) + "\""));
      values.push_back(v);
    } else {
      long v;
      if (!text::parseInteger(token, v)) throw InputError(inputMessage(path, what, "expected an integer, found \"" + std::string(token) + "\""));
      values.push_back(static_cast<T>(v));
    }
  }
  return values;
}

pugi::xml_node namedArray(const pugi::xml_node& parent, const char* name) {
  for (const pugi::xml_node a : parent.children("DataArray"))
    if (std::string(a.attribute("Name").as_string()) == name) return a;
  return {};
}

// Points (3-component DataArray) and Polys (connectivity + offsets) of every Piece; polygons with
// more than three vertices are fanned. Vertices are not merged: VTP indices already share them.
void readVtp(const std::string& path, const std::string& bytes, model::TriangleMesh& mesh) {
  pugi::xml_document doc;
  detail::parseXml(path, bytes, doc);
  const pugi::xml_node file = doc.child("VTKFile");
  if (!file || std::string(file.attribute("type").as_string()) != "PolyData")
    throw InputError(inputMessage(path, "<VTKFile>", "expected a VTKFile of type=\"PolyData\""));
  if (file.child("AppendedData"))
    throw InputError(inputMessage(path, "<AppendedData>", "appended VTK data is not supported (only format=\"ascii\")"));
  const pugi::xml_node poly = file.child("PolyData");
  if (!poly) throw InputError(inputMessage(path, "<VTKFile>", "expected a <PolyData> element"));

  int pieceNo = 0;
  for (const pugi::xml_node piece : poly.children("Piece")) {
    const std::string where = "Piece " + std::to_string(pieceNo++);
    const long base = static_cast<long>(mesh.vertices.size());
    const long nPoints = piece.attribute("NumberOfPoints").as_llong(-1);

    // Points.
    const pugi::xml_node pointsArray = piece.child("Points").child("DataArray");
    if (!pointsArray) throw InputError(inputMessage(path, where + " <Points>", "expected a DataArray"));
    const std::vector<double> p = readDataArray<double>(path, pointsArray, where + " <Points>");
    if (pointsArray.attribute("NumberOfComponents").as_int(3) != 3 || p.size() % 3 != 0 ||
        (nPoints >= 0 && static_cast<long>(p.size() / 3) != nPoints))
      throw InputError(inputMessage(path, where + " <Points>",
                                    "expected " + std::to_string(nPoints) + " points of 3 components, found " +
                                        std::to_string(p.size()) + " numbers"));
    for (std::size_t i = 0; i < p.size(); i += 3) mesh.vertices.emplace_back(p[i], p[i + 1], p[i + 2]);
    const long count = static_cast<long>(p.size() / 3);

    // Polys.
    const pugi::xml_node polys = piece.child("Polys");
    if (!polys) continue;
    const pugi::xml_node connArray = namedArray(polys, "connectivity"), offArray = namedArray(polys, "offsets");
    if (!connArray || !offArray)
      throw InputError(inputMessage(path, where + " <Polys>", "expected DataArrays named connectivity and offsets"));
    const std::vector<long> conn = readDataArray<long>(path, connArray, where + " <Polys> connectivity");
    const std::vector<long> off = readDataArray<long>(path, offArray, where + " <Polys> offsets");
    std::vector<int> polygon;
    long begin = 0;
    for (std::size_t k = 0; k < off.size(); ++k) {
      const long end = off[k];
      if (end < begin || end > static_cast<long>(conn.size()))
        throw InputError(inputMessage(path, where + " <Polys> offsets",
                                      "offset " + std::to_string(end) + " at position " + std::to_string(k) +
                                          " is out of range (connectivity has " + std::to_string(conn.size()) + " entries)"));
      polygon.clear();
      for (long i = begin; i < end; ++i) {
        if (conn[i] < 0 || conn[i] >= count)
          throw InputError(inputMessage(path, where + " <Polys> connectivity",
                                        "point index " + std::to_string(conn[i]) + " out of range (0.." +
                                            std::to_string(count - 1) + ")"));
        polygon.push_back(static_cast<int>(base + conn[i]));
      }
      if (polygon.size() >= 3) addFan(mesh, polygon);
      begin = end;
    }
  }
  if (pieceNo == 0) throw InputError(inputMessage(path, "<PolyData>", "expected at least one <Piece>"));
}

// ---------------------------------------------------------------------------------------------
// Wavefront OBJ

// "v x y z [w]" and "f a b c ..." with a, a/t, a//n or a/t/n (1-based; negative counts back from
// the last vertex so far). Other statements (vt, vn, o, g, s, usemtl, mtllib, #) are ignored.
void readObj(const std::string& path, const std::string& bytes, model::TriangleMesh& mesh) {
  text::LineReader lines(bytes);
  std::string_view line;
  std::vector<int> polygon;
  while (lines.next(line)) {
    std::string_view rest = line;
    const std::string_view key = nextToken(rest);
    if (key == "v") {
      double x, y, z;
      if (!parseNumber(nextToken(rest), x) || !parseNumber(nextToken(rest), y) || !parseNumber(nextToken(rest), z))
        throw InputError(inputMessage(path, lineRef(lines.lineNumber()), "expected \"v x y z\" with three numbers"));
      mesh.vertices.emplace_back(x, y, z);
    } else if (key == "f") {
      polygon.clear();
      for (std::string_view token = nextToken(rest); !token.empty(); token = nextToken(rest)) {
        long index;
        if (!text::parseInteger(token.substr(0, token.find('/')), index))
          throw InputError(inputMessage(path, lineRef(lines.lineNumber()),
                                        "expected a vertex index (i, i/t, i//n or i/t/n), found \"" + std::string(token) + "\""));
        const long n = static_cast<long>(mesh.vertices.size());
        const long zeroBased = index > 0 ? index - 1 : n + index;
        if (index == 0 || zeroBased < 0 || zeroBased >= n)
          throw InputError(inputMessage(path, lineRef(lines.lineNumber()),
                                        "vertex index " + std::to_string(index) + " out of range (" +
                                            std::to_string(n) + " vertices defined so far)"));
        polygon.push_back(static_cast<int>(zeroBased));
      }
      if (polygon.size() < 3)
        throw InputError(inputMessage(path, lineRef(lines.lineNumber()), "expected a face with at least three vertices"));
      addFan(mesh, polygon);
    }
  }
}

}  // namespace

model::TriangleMesh readMesh(const std::string& path) {
  model::TriangleMesh mesh;
  mesh.source = path;
  const std::string ext = lowerExtension(path);
  if (ext != ".stl" && ext != ".vtp" && ext != ".obj")
    throw InputError(inputMessage(path, "", "unknown mesh extension \"" + ext + "\" (expected .stl, .vtp or .obj)"));
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(inputMessage(path, "", "mesh file not found"));
  const std::string bytes = text::readFile(path);
  if (ext == ".stl") readStl(path, bytes, mesh);
  else if (ext == ".vtp") readVtp(path, bytes, mesh);
  else readObj(path, bytes, mesh);
  for (std::size_t k = 0; k < mesh.vertices.size(); ++k)
    if (!mesh.vertices[k].allFinite())
      throw InputError(inputMessage(path, "vertex " + std::to_string(k + 1), "expected three finite coordinates (NaN or infinity found)"));
  return mesh;
}

void writeStl(const model::TriangleMesh& mesh, const std::string& path) {
  // One buffer: header, count, then normal + three vertices + attribute per triangle.
  const std::size_t n = mesh.triangles.size();
  std::string bytes(84 + 50 * n, '\0');
  const std::string header = "binary STL written by " + writtenBy();  // < 80 bytes
  std::memcpy(bytes.data(), header.data(), header.size());
  const std::uint32_t count = static_cast<std::uint32_t>(n);
  std::memcpy(bytes.data() + 80, &count, 4);
  char* p = bytes.data() + 84;
  for (const auto& tri : mesh.triangles) {
    for (int k : tri)
      if (k < 0 || k >= static_cast<int>(mesh.vertices.size()))
        throw InputError(inputMessage(path, "", "cannot write STL: vertex index " + std::to_string(k) + " out of range"));
    const Eigen::Vector3d& a = mesh.vertices[tri[0]];
    const Eigen::Vector3d& b = mesh.vertices[tri[1]];
    const Eigen::Vector3d& c = mesh.vertices[tri[2]];
    Eigen::Vector3d normal = (b - a).cross(c - a);
    if (normal.norm() > 0) normal.normalize();
    float f[12];
    for (int i = 0; i < 3; ++i) {
      f[i] = static_cast<float>(normal[i]);
      f[3 + i] = static_cast<float>(a[i]);
      f[6 + i] = static_cast<float>(b[i]);
      f[9 + i] = static_cast<float>(c[i]);
    }
    std::memcpy(p, f, sizeof f);
    p += 50;
  }
  AtomicFile out(path);
  out.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.commit();
}

}  // namespace myoknee::io
