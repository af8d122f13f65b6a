// Mapping, selecting and projecting contact patches.
#include "myoknee/model/mesh_patch.h"

#include "myoknee/model/similarity.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace myoknee::model;

namespace {

// A closed axis-aligned box [-a, a]³ with outward normals, each face split in n×n squares.
TriangleMesh boxMesh(double a, int n) {
  TriangleMesh m;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign = -1; sign <= 1; sign += 2) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const int base = static_cast<int>(m.vertices.size());
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
          Eigen::Vector3d p;
          p[axis] = sign * a;
          p[u] = -a + 2 * a * i / n;
          p[v] = -a + 2 * a * j / n;
          m.vertices.push_back(p);
        }
      const auto id = [&](int i, int j) { return base + i * (n + 1) + j; };
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          std::array<int, 3> t1{id(i, j), id(i + 1, j), id(i + 1, j + 1)}, t2{id(i, j), id(i + 1, j + 1), id(i, j + 1)};
          if (sign < 0) std::swap(t1[1], t1[2]), std::swap(t2[1], t2[2]);
          m.triangles.push_back(t1);
          m.triangles.push_back(t2);
        }
    }
  return m;
}

Eigen::Vector3d normalOf(const TriangleMesh& m, const std::array<int, 3>& t) {
  return (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]).normalized();
}

}  // namespace

TEST(MeshPatch, BoxFixtureIsClosedWithOutwardNormals) {
  const TriangleMesh box = boxMesh(0.01, 4);
  for (const auto& t : box.triangles) {
    const Eigen::Vector3d c = (box.vertices[t[0]] + box.vertices[t[1]] + box.vertices[t[2]]) / 3;
    EXPECT_GT(normalOf(box, t).dot(c), 0);
  }
  EXPECT_NEAR(meshArea(box), 6 * 0.02 * 0.02, 1e-15);
}

TEST(MeshPatch, AMirrorReWindsSoNormalsStayOutward) {
  const TriangleMesh box = boxMesh(0.01, 3);
  const TriangleMesh mirrored = mapMesh(box, sagittalMirror(), Eigen::Vector3d(0.1, 0, 0));
  for (size_t k = 0; k < box.triangles.size(); ++k) {
    // The mirrored triangle's normal is the mirror of the original's (outward again).
    EXPECT_LT((normalOf(mirrored, mirrored.triangles[k]) - sagittalMirror() * normalOf(box, box.triangles[k])).norm(), 1e-14);
  }
  // A rotation keeps the winding.
  const TriangleMesh rotated = mapMesh(box, rotationFromBodyFixedXYZ({0.1, 0.2, 0.3}), Eigen::Vector3d::Zero());
  EXPECT_EQ(rotated.triangles, box.triangles);
}

TEST(MeshPatch, SelectsTheSubjectFacesUnderAReferencePatchAndNotTheOtherSide) {
  const TriangleMesh box = boxMesh(0.01, 6);
  // Reference: the top face (+y) lifted 0.5 mm, a slightly smaller square.
  TriangleMesh top;
  top.vertices = {{-0.0095, 0.0105, -0.0095}, {0.0095, 0.0105, -0.0095}, {0.0095, 0.0105, 0.0095}, {-0.0095, 0.0105, 0.0095}};
  top.triangles = {{0, 2, 1}, {0, 3, 2}};
  ASSERT_GT(normalOf(top, top.triangles[0]).y(), 0);
  const MeshClosestPoint reference(top);
  const PatchSelection s = selectFacesNear(box, reference, 0.002, 0.5);
  // The top face's 72 triangles; the side faces fail the normal test, the bottom the distance.
  EXPECT_EQ(s.kept, 72);
  EXPECT_EQ(s.candidates, 72);
  for (const auto& t : s.patch.triangles) EXPECT_GT(normalOf(s.patch, t).y(), 0.99);
  EXPECT_NEAR(meshArea(s.patch), 0.02 * 0.02, 1e-15);
  EXPECT_EQ(countBoundaryEdges(s.patch), 4 * 6);
  TriangleMesh tetrahedron;
  tetrahedron.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tetrahedron.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  EXPECT_EQ(countBoundaryEdges(tetrahedron), 0);
  // Two separate pieces: only the larger is kept.
  TriangleMesh two = top;
  two.vertices.push_back({-0.0105, -0.005, -0.005});
  two.vertices.push_back({-0.0105, 0.005, -0.005});
  two.vertices.push_back({-0.0105, 0.0, 0.005});
  two.triangles.push_back({4, 6, 5});
  const PatchSelection s2 = selectFacesNear(box, MeshClosestPoint(two), 0.002, 0.5);
  EXPECT_GT(s2.candidates, s2.kept);
  EXPECT_EQ(s2.kept, 72);
}

TEST(MeshPatch, ProjectionPutsVerticesOnTheSurface) {
  const TriangleMesh box = boxMesh(0.01, 2);
  const MeshClosestPoint surface(box);
  TriangleMesh patch;
  patch.vertices = {{0.001, 0.0113, 0.002}, {0.004, 0.0108, -0.003}, {-0.002, 0.0111, 0.0}};
  patch.triangles = {{0, 1, 2}};
  const ProjectionReport r = projectOntoMesh(patch, surface);
  for (const auto& v : patch.vertices) EXPECT_NEAR(v.y(), 0.01, 1e-17);
  EXPECT_NEAR(r.maxDistance, 0.0013, 1e-15);
  EXPECT_NEAR(r.meanDistance, (0.0013 + 0.0008 + 0.0011) / 3, 1e-15);
}
