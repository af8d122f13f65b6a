// Tests of the mesh readers (STL binary/ASCII, VTP, OBJ) and the binary STL writer.
#include "myoknee/error.h"
#include "myoknee/io/mesh.h"

#include "shared_data.h"

#include <gtest/gtest.h>

#include <ctime>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <iterator>
#include <utility>

#include <unistd.h>

using myoknee::test::writeText;

namespace {

using myoknee::InputError;
using myoknee::io::readMesh;
using myoknee::model::TriangleMesh;
using myoknee::io::writeStl;
namespace fs = std::filesystem;
// Edge statistics of an indexed mesh: number of distinct undirected edges and how many
// triangles use each.
struct EdgeStats {
  std::size_t edges = 0, boundary = 0, manifold = 0, nonManifold = 0;
};
EdgeStats edgeStats(const TriangleMesh& m) {
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  EdgeStats s;
  s.edges = uses.size();
  for (const auto& [edge, n] : uses) {
    if (n == 1) ++s.boundary;
    else if (n == 2) ++s.manifold;
    else ++s.nonManifold;
  }
  return s;
}

// Euler characteristic V - E + F.
long euler(const TriangleMesh& m) {
  return static_cast<long>(m.vertices.size()) - static_cast<long>(edgeStats(m).edges) + static_cast<long>(m.triangles.size());
}

// Expects readMesh(path) to throw an InputError whose message names the file and contains `what`.
void expectInputError(const std::string& path, const std::string& what) {
  try {
    readMesh(path);
    FAIL() << "expected InputError for " << path;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

// A unit cube as 8 vertices and 12 outward triangles.
TriangleMesh unitCube() {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  m.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                 {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return m;
}

// ---------------------------------------------------------------------------------------------
// Hand-written files

TEST(IoMesh, ObjCubeWithQuadsSlashFormsAndNegativeIndices) {
  const auto dir = myoknee::test::tempDir("mesh-obj");
  const std::string path = (dir / "cube.OBJ").string();
  writeText(path,
            "# a unit cube, quads\n"
            "o cube\n"
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n"
            "vt 0 0\nvn 0 0 1\n"
            "f 1 3 4 2\n"
            "f 5/1 6/1 8/1 7/1\n"
            "f 1//1 2//1 6//1 5//1\n"
            "f 3/1/1 7/1/1 8/1/1 4/1/1\n"
            "f -8 -4 -2 -6\n"  // 1 5 7 3
            "f 2 4 8 6\n");
  const TriangleMesh m = readMesh(path);
  EXPECT_EQ(m.source, path);
  ASSERT_EQ(m.vertices.size(), 8u);
  ASSERT_EQ(m.triangles.size(), 12u);
  // A closed, edge-manifold surface of genus 0.
  const EdgeStats s = edgeStats(m);
  EXPECT_EQ(s.edges, 18u);
  EXPECT_EQ(s.boundary, 0u);
  EXPECT_EQ(s.nonManifold, 0u);
  EXPECT_EQ(euler(m), 2);
  // The negative-index face resolves to vertices 1 5 7 3 (0-based 0 4 6 2), fanned from the first.
  EXPECT_EQ(m.triangles[8], (std::array<int, 3>{0, 4, 6}));
  EXPECT_EQ(m.triangles[9], (std::array<int, 3>{0, 6, 2}));
  EXPECT_EQ(m.vertices[7], Eigen::Vector3d(1, 1, 1));
}

TEST(IoMesh, ObjIndexOutOfRangeNamesFileAndLine) {
  const auto dir = myoknee::test::tempDir("mesh-obj-bad");
  const std::string path = (dir / "bad.obj").string();
  writeText(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  expectInputError(path, "line 4");
  writeText(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n");
  expectInputError(path, "out of range");
  writeText(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  expectInputError(path, "out of range");
}

// A square pyramid: a quad base (fanned into two triangles) and four triangular sides.
const char* kPyramidVtp = R"(<?xml version="1.0"?>
<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">
  <PolyData>
    <Piece NumberOfPoints="5" NumberOfVerts="0" NumberOfLines="0" NumberOfStrips="0" NumberOfPolys="5">
      <PointData/>
      <Points>
        <DataArray type="Float32" NumberOfComponents="3" format="ascii">
          0 0 0  1 0 0  1 1 0  0 1 0
          0.5 0.5 1
        </DataArray>
      </Points>
      <Polys>
        <DataArray type="Int32" Name="connectivity" format="ascii">0 3 2 1  0 1 4  1 2 4  2 3 4  3 0 4</DataArray>
        <DataArray type="Int32" Name="offsets" format="ascii">4 7 10 13 16</DataArray>
      </Polys>
    </Piece>
  </PolyData>
</VTKFile>
)";

TEST(IoMesh, VtpPyramidFansPolygons) {
  const auto dir = myoknee::test::tempDir("mesh-vtp");
  const std::string path = (dir / "pyramid.vtp").string();
  writeText(path, kPyramidVtp);
  const TriangleMesh m = readMesh(path);
  ASSERT_EQ(m.vertices.size(), 5u);
  ASSERT_EQ(m.triangles.size(), 6u);
  EXPECT_EQ(m.triangles[0], (std::array<int, 3>{0, 3, 2}));
  EXPECT_EQ(m.triangles[1], (std::array<int, 3>{0, 2, 1}));
  EXPECT_EQ(m.vertices[4], Eigen::Vector3d(0.5, 0.5, 1));
  const EdgeStats s = edgeStats(m);
  EXPECT_EQ(s.boundary, 0u);
  EXPECT_EQ(s.nonManifold, 0u);
  EXPECT_EQ(euler(m), 2);
}

TEST(IoMesh, VtpBadInputIsReported) {
  const auto dir = myoknee::test::tempDir("mesh-vtp-bad");
  const std::string path = (dir / "bad.vtp").string();
  std::string text = kPyramidVtp;

  // Binary data arrays are unsupported, with a clear message.
  std::string binary = text;
  binary.replace(binary.find("format=\"ascii\""), 14, "format=\"binary\"");
  writeText(path, binary);
  expectInputError(path, "format=\"binary\" is not supported");

  // Appended data likewise.
  std::string appended = text;
  appended.replace(appended.find("format=\"ascii\""), 14, "format=\"appended\"");
  appended.replace(appended.find("</VTKFile>"), 10, "<AppendedData encoding=\"raw\">_</AppendedData></VTKFile>");
  writeText(path, appended);
  expectInputError(path, "not supported");

  // A point count that disagrees with the points given, including one so large that three times
  // it overflows (found by fuzz_vtp).
  for (const char* count : {"6", "9223372036854775807"}) {
    std::string wrongCount = text;
    wrongCount.replace(wrongCount.find("NumberOfPoints=\"5\""), 18, std::string("NumberOfPoints=\"") + count + "\"");
    writeText(path, wrongCount);
    expectInputError(path, std::string("expected ") + count + " points of 3 components, found 15 numbers");
  }

  // A connectivity index beyond the points.
  std::string outOfRange = text;
  outOfRange.replace(outOfRange.find("3 0 4<"), 5, "3 0 9");
  writeText(path, outOfRange);
  expectInputError(path, "point index 9 out of range");

  // Not PolyData.
  writeText(path, "<VTKFile type=\"UnstructuredGrid\"/>");
  expectInputError(path, "PolyData");
}

TEST(IoMesh, AsciiStlTetrahedronSharesVertices) {
  const auto dir = myoknee::test::tempDir("mesh-ascii-stl");
  const std::string path = (dir / "tet.stl").string();
  const std::string a = "0 0 0", b = "1 0 0", c = "0 1 0", d = "0 0 1";
  auto facet = [](const std::string& p, const std::string& q, const std::string& r) {
    return "  facet normal 0 0 0\n    outer loop\n      vertex " + p + "\n      vertex " + q + "\n      vertex " + r +
           "\n    endloop\n  endfacet\n";
  };
  writeText(path, "solid tet\n" + facet(a, c, b) + facet(a, b, d) + facet(b, c, d) + facet(c, a, d) + "endsolid tet\n");
  const TriangleMesh m = readMesh(path);
  EXPECT_EQ(m.triangles.size(), 4u);
  EXPECT_EQ(m.vertices.size(), 4u);
  EXPECT_EQ(edgeStats(m).manifold, 6u);
  EXPECT_EQ(euler(m), 2);

  // A malformed vertex line names its line.
  writeText(path, "solid tet\n  facet normal 0 0 0\n    outer loop\n      vertex 0 0\n");
  expectInputError(path, "line 4");
}

TEST(IoMesh, BinaryStlRoundTripIsExact) {
  const auto dir = myoknee::test::tempDir("mesh-roundtrip");
  const std::string path = (dir / "cube.stl").string();
  TriangleMesh cube = unitCube();
  for (auto& v : cube.vertices) v = 0.01 * v + Eigen::Vector3d(0.25, -0.5, 0.125);  // exact in float
  writeStl(cube, path);
  EXPECT_EQ(fs::file_size(path), 84u + 50u * 12u);
  EXPECT_FALSE(fs::exists(path + ".tmp-" + std::to_string(::getpid())));

  const TriangleMesh back = readMesh(path);
  ASSERT_EQ(back.triangles.size(), 12u);
  ASSERT_EQ(back.vertices.size(), 8u);
  for (std::size_t t = 0; t < 12; ++t)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(back.vertices[back.triangles[t][k]].cast<float>(), cube.vertices[cube.triangles[t][k]].cast<float>());
  EXPECT_EQ(edgeStats(back).nonManifold, 0u);
  EXPECT_EQ(euler(back), 2);

  // Stored normals are the outward unit normals of the triangles.
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  float normal[3];
  std::memcpy(normal, bytes.data() + 84, sizeof normal);
  EXPECT_FLOAT_EQ(normal[2], -1.0f);  // triangle {0,2,3} is on the z = min face
}

TEST(IoMesh, BinaryStlWhoseHeaderStartsWithSolidIsReadAsBinary) {
  const auto dir = myoknee::test::tempDir("mesh-solid-binary");
  const std::string path = (dir / "cube.stl").string();
  writeStl(unitCube(), path);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.write("solid cube", 10);
  }
  const TriangleMesh m = readMesh(path);
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_EQ(m.vertices.size(), 8u);
}

TEST(IoMesh, TruncatedBinaryStlIsReported) {
  const auto dir = myoknee::test::tempDir("mesh-truncated");
  const std::string path = (dir / "cube.stl").string();
  writeStl(unitCube(), path);
  fs::resize_file(path, 84 + 50 * 12 - 7);
  expectInputError(path, "truncated");
  expectInputError(path, "expected 684 bytes, found 677");
  fs::resize_file(path, 40);
  expectInputError(path, "84-byte header");
}

TEST(IoMesh, UnknownExtensionAndMissingFile) {
  const auto dir = myoknee::test::tempDir("mesh-misc");
  const std::string ply = (dir / "x.ply").string();
  writeText(ply, "ply\n");
  expectInputError(ply, "unknown mesh extension \".ply\"");
  expectInputError((dir / "nothing.stl").string(), "not found");
}

// ---------------------------------------------------------------------------------------------
// Shared data

struct StlCase {
  const char* file;
  std::size_t triangles;
};

void checkRealStl(const StlCase& c) {
  SCOPED_TRACE(c.file);
  const TriangleMesh m = readMesh(myoknee::test::dataPath(c.file));
  EXPECT_EQ(m.triangles.size(), c.triangles);
  // Vertices are shared: a closed triangle mesh has about half as many vertices as triangles.
  EXPECT_LT(m.vertices.size(), m.triangles.size());
  for (const auto& t : m.triangles)
    for (int k : t) ASSERT_TRUE(k >= 0 && k < static_cast<int>(m.vertices.size()));
  // Merged vertices give adjacency: nearly every edge is shared by two triangles.
  const EdgeStats s = edgeStats(m);
  EXPECT_GT(s.manifold, 0.9 * s.edges);
}

TEST(IoMeshData, DmBinaryStlTriangleCounts) {
  MYOKNEE_REQUIRE_DATA("dm/Geometry/Tibial Insert contact.stl");
  const StlCase cases[] = {
      {"dm/Geometry/Femoral Component contact.stl", 24960}, {"dm/Geometry/Femoral Component decimated.stl", 24442},
      {"dm/Geometry/Tibial Insert contact.stl", 15042},     {"dm/Geometry/Tibial Insert decimated.stl", 52918},
      {"dm/Geometry/Tibial Tray decimated.stl", 64388},     {"dm/Geometry/Patellar Button contact.stl", 16791},
      {"dm/Geometry/Patellar Button decimated.stl", 19260}, {"dm/Geometry/Patellar Button.stl", 50000},
      {"dm/Geometry/Femur.stl", 29590},                     {"dm/Geometry/Tibia.stl", 56134},
      {"dm/Geometry/Fibula.stl", 12044},                    {"dm/Geometry/patella.stl", 8662}};
  for (const auto& c : cases) checkRealStl(c);
}

TEST(IoMeshData, DmBouncyStlTriangleCountsAsciiAndBinary) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/Geometry/Tibial_Insert_Med.stl");
  const StlCase cases[] = {{"dm-bouncy/model/Geometry/Femoral_Component.stl", 15304},
                           {"dm-bouncy/model/Geometry/Tibial_Insert_Med.stl", 8554},
                           {"dm-bouncy/model/Geometry/Tibial_Insert_Lat.stl", 7135},
                           {"dm-bouncy/model/Geometry/lenhart2015-R-patella-bone.stl", 17308},
                           {"dm-bouncy/model/Geometry/lenhart2015-R-patella-cartilage.stl", 6052}};
  for (const auto& c : cases) checkRealStl(c);
}

TEST(IoMeshData, TibialInsertContactIsAnOpenSurfaceWithSharedVertices) {
  MYOKNEE_REQUIRE_DATA("dm/Geometry/Tibial Insert contact.stl");
  const TriangleMesh m = readMesh(myoknee::test::dataPath("dm/Geometry/Tibial Insert contact.stl"));
  ASSERT_EQ(m.triangles.size(), 15042u);
  const EdgeStats s = edgeStats(m);
  // An open contact patch: a boundary exists, interior edges are manifold, none is shared by three.
  EXPECT_GT(s.boundary, 0u);
  EXPECT_EQ(s.nonManifold, 0u);
  // Each interior edge has two triangles, each boundary edge one: 3F = 2 E_interior + E_boundary.
  EXPECT_EQ(3 * m.triangles.size(), 2 * s.manifold + s.boundary);
}

TEST(IoMeshData, WriteReadRoundTripOfRealMesh) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/Geometry/Tibial_Insert_Med.stl");
  const TriangleMesh m = readMesh(myoknee::test::dataPath("dm-bouncy/model/Geometry/Tibial_Insert_Med.stl"));
  const auto dir = myoknee::test::tempDir("mesh-real-roundtrip");
  const std::string path = (dir / "insert.stl").string();
  writeStl(m, path);
  const TriangleMesh back = readMesh(path);
  ASSERT_EQ(back.triangles.size(), m.triangles.size());
  // The ASCII coordinates are not exact in float, so distinct ASCII vertices could coincide in
  // float; compare coordinates to float precision.
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      ASSERT_EQ(back.vertices[back.triangles[t][k]], m.vertices[m.triangles[t][k]].cast<float>().cast<double>());
}

TEST(IoMeshData, DmBouncyVtpDisplayMeshes) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/Geometry/calcaneous_lv.vtp");
  const TriangleMesh m = readMesh(myoknee::test::dataPath("dm-bouncy/model/Geometry/calcaneous_lv.vtp"));
  EXPECT_EQ(m.vertices.size(), 550u);
  EXPECT_EQ(m.triangles.size(), 1096u);
  EXPECT_EQ(euler(m), 2);  // a closed bone surface of genus 0

  // Every VTP in the folder reads, with indices in range.
  int count = 0;
  for (const auto& entry : fs::directory_iterator(myoknee::test::dataPath("dm-bouncy/model/Geometry"))) {
    if (entry.path().extension() != ".vtp") continue;
    SCOPED_TRACE(entry.path().string());
    const TriangleMesh v = readMesh(entry.path().string());
    EXPECT_GT(v.triangles.size(), 0u);
    for (const auto& t : v.triangles)
      for (int k : t) ASSERT_TRUE(k >= 0 && k < static_cast<int>(v.vertices.size()));
    ++count;
  }
  EXPECT_EQ(count, 150);
}

}  // namespace
