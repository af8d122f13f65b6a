// Ray casting: Möller–Trumbore in double precision and the Embree BVH agree on a known mesh.
#include "myoknee/model/mesh_bvh.h"

#include "contact_fixtures.h"

#include <gtest/gtest.h>

#include <limits>

using namespace myoknee;
using namespace myoknee::model;

TEST(MeshBvh, MollerTrumboreGivesSignedDistanceAndBarycentrics) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  RayHit hit;
  ASSERT_TRUE(intersectTriangle({0.25, 0.5, 2}, {0, 0, -1}, a, b, c, 0, hit));
  EXPECT_DOUBLE_EQ(hit.distance, 2);
  EXPECT_DOUBLE_EQ(hit.u, 0.25);
  EXPECT_DOUBLE_EQ(hit.v, 0.5);
  // Behind the origin: negative distance (no t ≥ 0 test).
  ASSERT_TRUE(intersectTriangle({0.25, 0.5, -1}, {0, 0, -1}, a, b, c, 0, hit));
  EXPECT_DOUBLE_EQ(hit.distance, -1);
  EXPECT_FALSE(intersectTriangle({0.9, 0.9, 1}, {0, 0, -1}, a, b, c, 0, hit));  // outside
  EXPECT_FALSE(intersectTriangle({0.2, 0.2, 1}, {1, 0, 0}, a, b, c, 0, hit));   // parallel
}

TEST(MeshBvh, FindsTheTriangleUnderEveryPointOfAPlane) {
  const model::TriangleMesh plane = test::planeMesh(0.01, 10);
  const MeshBvh bvh(plane.vertices, plane.triangles);
  int agreed = 0;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d o(-0.0095 + 0.00039 * i, 0.003, 0.0091 - 0.00037 * i);
    RayHit hit;
    ASSERT_TRUE(bvh.intersect(o, {0, -1, 0}, 0, 1, hit));
    EXPECT_NEAR(hit.distance, 0.003, 1e-7);
    const auto& t = plane.triangles[hit.triangle];
    RayHit fine;
    agreed += intersectTriangle(o, {0, -1, 0}, plane.vertices[t[0]], plane.vertices[t[1]], plane.vertices[t[2]], 1e-6, fine);
  }
  EXPECT_EQ(agreed, 50);
  RayHit miss;
  EXPECT_FALSE(bvh.intersect({0, 0.003, 0}, {0, 1, 0}, 0, 1, miss));        // pointing away
  EXPECT_FALSE(bvh.intersect({0, 0.003, 0}, {0, -1, 0}, 0, 0.002, miss));   // beyond tfar
}
