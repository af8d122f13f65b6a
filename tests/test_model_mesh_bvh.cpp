// Ray casting: Möller–Trumbore in double precision and the Embree BVH agree on a known mesh.
#include "myoknee/model/mesh_bvh.h"

#include "contact_fixtures.h"

#include <gtest/gtest.h>

#include <array>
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

TEST(MeshBvh, AStreamOfRaysHitsWhatTheRaysHitOneAtATime) {
  // intersectMany (one coherent Embree stream) against intersect (one ray at a time) on a sphere
  // cap: rays from above and below, some missing it, some ending short of it (tfar), in streams of
  // every length up to kMaxRays.
  const model::TriangleMesh cap = test::sphereCapMesh(0.02, 0.012, 24);
  const MeshBvh bvh(cap.vertices, cap.triangles);
  std::array<Eigen::Vector3d, MeshBvh::kMaxRays> origin, direction;
  std::array<RayHit, MeshBvh::kMaxRays> hits;
  std::array<bool, MeshBvh::kMaxRays> found;
  int hitsSeen = 0, missesSeen = 0;
  for (int n = 1; n <= MeshBvh::kMaxRays; n += 9) {
    for (int k = 0; k < n; ++k) {
      const double s = double(k) / MeshBvh::kMaxRays;
      origin[k] = Eigen::Vector3d(-0.016 + 0.032 * s, (k % 3 == 0) ? -0.01 : 0.03, 0.011 - 0.02 * s);
      direction[k] = Eigen::Vector3d(0.05 * s, (k % 3 == 0) ? 1.0 : -1.0, -0.03).normalized();
    }
    bvh.intersectMany(n, origin.data(), direction.data(), 0.0, 0.035, hits.data(), found.data());
    for (int k = 0; k < n; ++k) {
      RayHit one;
      const bool f = bvh.intersect(origin[k], direction[k], 0.0, 0.035, one);
      ASSERT_EQ(found[k], f) << n << " " << k;
      (f ? hitsSeen : missesSeen) += 1;
      if (!f) continue;
      EXPECT_EQ(hits[k].triangle, one.triangle);
      EXPECT_NEAR(hits[k].distance, one.distance, 1e-7);  // single precision either way
    }
  }
  EXPECT_GT(hitsSeen, 50);
  EXPECT_GT(missesSeen, 10);
}
