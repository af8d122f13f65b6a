// Contact meshes: normals, areas, centres, regions and neighbours of a known grid; variable
// thickness from a back mesh, clamped; bad meshes are InputErrors.
#include "myoknee/model/contact_mesh.h"

#include "contact_fixtures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <algorithm>

using namespace myoknee;
using namespace myoknee::model;

TEST(ContactMesh, GeometryOfAGrid) {
  const ContactMesh m = buildContactMesh("plane", test::planeMesh(0.01, 4), {});
  ASSERT_EQ(m.numTriangles(), 32);
  double area = 0;
  for (int t = 0; t < m.numTriangles(); ++t) {
    EXPECT_NEAR((m.normals[t] - Eigen::Vector3d::UnitY()).norm(), 0, 1e-12);
    area += m.areas[t];
    // Regions: y = 0 counts as +y; x and z by their sign.
    EXPECT_TRUE(m.regions[t] & (1u << kRegionPlusY));
    EXPECT_EQ(bool(m.regions[t] & (1u << kRegionLateral)), m.centers[t].z() >= 0);
    EXPECT_EQ(bool(m.regions[t] & (1u << kRegionMedial)), m.centers[t].z() < 0);
  }
  EXPECT_NEAR(area, 0.02 * 0.02, 1e-15);
  // An interior triangle of a regular grid shares a vertex with 12 or so others; a corner one fewer.
  for (int t = 0; t < m.numTriangles(); ++t) {
    const int n = m.neighborStart[t + 1] - m.neighborStart[t];
    EXPECT_GE(n, 3);
    EXPECT_LE(n, 14);
    for (int k = m.neighborStart[t]; k < m.neighborStart[t + 1]; ++k) EXPECT_NE(m.neighbors[k], t);
  }
}

TEST(ContactMesh, VariableThicknessFromTheBackMesh) {
  // Back mesh: a plane 4 mm below the surface, tilted so that the thickness varies along x.
  model::TriangleMesh back = test::planeMesh(0.02, 8);
  for (auto& v : back.vertices) v.y() = -0.004 + 0.1 * v.x();
  ContactMeshProperties p;
  p.useVariableThickness = true;
  p.minThickness = 0.002;
  p.maxThickness = 0.005;
  const ContactMesh m = buildContactMesh("surface", test::planeMesh(0.01, 4), p, &back);
  for (int t = 0; t < m.numTriangles(); ++t) {
    const double expected = std::clamp(0.004 - 0.1 * m.centers[t].x(), 0.002, 0.005);
    EXPECT_NEAR(m.thickness[t], expected, 1e-12) << t;
  }
  // Deeper than max → max (JAM sets min there); a miss → min.
  model::TriangleMesh far = back;
  for (auto& v : far.vertices) v.y() = -0.05;
  EXPECT_NEAR(buildContactMesh("s", test::planeMesh(0.01, 4), p, &far).thickness[0], 0.005, 1e-15);
  for (auto& v : far.vertices) v.y() = +0.05;
  EXPECT_NEAR(buildContactMesh("s", test::planeMesh(0.01, 4), p, &far).thickness[0], 0.002, 1e-15);
}

TEST(ContactMesh, BadMeshesAreInputErrors) {
  model::TriangleMesh degenerate;
  degenerate.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  degenerate.triangles = {{0, 1, 2}};
  degenerate.source = "flat.stl";
  test::expectInputError([&] { buildContactMesh("m", degenerate, {}); }, {"flat.stl", "'m'", "triangle 0", "zero area"});
  ContactMeshProperties p;
  p.useVariableThickness = true;
  test::expectInputError([&] { buildContactMesh("m", test::planeMesh(0.01, 2), p); }, {"mesh_back_file"});
}
