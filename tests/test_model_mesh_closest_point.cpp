// Closest points on triangles and meshes against brute force.
#include "myoknee/model/mesh_closest_point.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace myoknee::model;

namespace {

// An icosphere-like closed mesh: a latitude–longitude sphere of radius r.
TriangleMesh sphereMesh(double r, int rings, int segments) {
  TriangleMesh m;
  m.vertices.emplace_back(0, r, 0);
  for (int i = 1; i < rings; ++i) {
    const double th = M_PI * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * M_PI * j / segments;
      m.vertices.emplace_back(r * std::sin(th) * std::cos(ph), r * std::cos(th), r * std::sin(th) * std::sin(ph));
    }
  }
  m.vertices.emplace_back(0, -r, 0);
  const int last = static_cast<int>(m.vertices.size()) - 1;
  const auto ring = [&](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) m.triangles.push_back({0, ring(1, j + 1), ring(1, j)});
  for (int i = 1; i < rings - 1; ++i)
    for (int j = 0; j < segments; ++j) {
      m.triangles.push_back({ring(i, j), ring(i, j + 1), ring(i + 1, j)});
      m.triangles.push_back({ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j)});
    }
  for (int j = 0; j < segments; ++j) m.triangles.push_back({last, ring(rings - 1, j), ring(rings - 1, j + 1)});
  return m;
}

// Closest point by dense sampling of the triangle (for checking the Voronoi-region code).
double sampledDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  double best = 1e9;
  const int n = 200;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n - i; ++j) {
      const double u = double(i) / n, v = double(j) / n;
      best = std::min(best, (a + u * (b - a) + v * (c - a) - p).norm());
    }
  return best;
}

}  // namespace

TEST(MeshClosestPoint, TriangleRegionsAgreeWithSampling) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0.3, 0.8, 0);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 2);
  for (int k = 0; k < 60; ++k) {
    const Eigen::Vector3d p(u(rng), u(rng), 0.5 * u(rng));
    const double d = (closestPointOnTriangle(p, a, b, c) - p).norm();
    EXPECT_LE(d, sampledDistance(p, a, b, c) + 1e-12);
    EXPECT_GE(d, sampledDistance(p, a, b, c) - 1e-2);  // the sampling's resolution
  }
  // A vertex is returned exactly.
  EXPECT_EQ(closestPointOnTriangle(c, a, b, c), c);
}

TEST(MeshClosestPoint, MeshQueriesEqualBruteForce) {
  const TriangleMesh sphere = sphereMesh(0.03, 24, 40);
  const MeshClosestPoint closest(sphere);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-0.06, 0.06);
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    double best = 1e9;
    for (const auto& t : sphere.triangles)
      best = std::min(best, (closestPointOnTriangle(p, sphere.vertices[t[0]], sphere.vertices[t[1]], sphere.vertices[t[2]]) - p).norm());
    const ClosestPoint c = closest.find(p);
    ASSERT_GE(c.triangle, 0);
    EXPECT_NEAR(c.distance, best, 1e-15);
    EXPECT_NEAR((c.point - p).norm(), c.distance, 1e-15);
  }
  // A vertex of the mesh is its own closest point, at distance 0.
  const ClosestPoint v = closest.find(sphere.vertices[100]);
  EXPECT_EQ(v.distance, 0.0);
  // Outward normals of the sphere point away from its centre.
  for (int t = 0; t < 50; ++t) {
    const auto& tri = sphere.triangles[t];
    EXPECT_GT(closest.normal(t).dot(sphere.vertices[tri[0]] + sphere.vertices[tri[1]] + sphere.vertices[tri[2]]), 0);
  }
}
