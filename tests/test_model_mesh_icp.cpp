// ICP recovers a known similarity or rigid transform of a surface patch onto its mesh.
#include "myoknee/model/mesh_icp.h"

#include "figures.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>

using namespace myoknee::model;

namespace {

// A bumpy open surface y = f(x, z) on a grid, triangles facing +y.
double bump(double x, double z) { return 0.004 * std::sin(60 * x) * std::cos(45 * z) + 8 * x * x - 5 * z * z + 3 * x * z; }

TriangleMesh bumpySurface(double half, int n) {
  TriangleMesh m;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const double x = -half + 2 * half * i / n, z = -half + 2 * half * j / n;
      m.vertices.emplace_back(x, bump(x, z), z);
    }
  const auto id = [&](int i, int j) { return i * (n + 1) + j; };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      m.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j)});
      m.triangles.push_back({id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)});
    }
  return m;
}

// Centroids and normals of the triangles of the middle of the surface.
void patch(const TriangleMesh& m, double half, std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d>& normals) {
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
    const Eigen::Vector3d g = (a + b + c) / 3;
    if (std::abs(g.x()) > half || std::abs(g.z()) > half) continue;
    points.push_back(g);
    normals.push_back((b - a).cross(c - a).normalized());
  }
}

}  // namespace

TEST(MeshIcp, RecoversAKnownSimilarityOfAPatch) {
  const TriangleMesh surface = bumpySurface(0.04, 80);
  const MeshClosestPoint closest(surface);
  std::vector<Eigen::Vector3d> points, normals;
  patch(surface, 0.025, points, normals);
  // The patch moved off the surface by a known similarity; ICP must bring it back.
  const Similarity truth{1.04, Eigen::AngleAxisd(0.03, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix(),
                         Eigen::Vector3d(0.0015, -0.001, 0.002)};
  const Similarity away = truth.inverse();
  std::vector<Eigen::Vector3d> moved, movedNormals;
  for (size_t i = 0; i < points.size(); ++i) {
    moved.push_back(away.apply(points[i]));
    movedNormals.push_back(away.R * normals[i]);
  }
  IcpOptions o;
  o.maxIterations = 400;
  const IcpResult r = registerPointsToMesh(moved, movedNormals, closest, Similarity{}, o);
  EXPECT_TRUE(r.converged);
  // The centroids lie on the mesh's own faces, so point-to-plane steps recover the transform to
  // round-off (the surface is curved in both directions: nothing can slide).
  double worst = 0;
  for (const auto& p : moved) worst = std::max(worst, (r.transform.apply(p) - truth.apply(p)).norm());
  EXPECT_LT(MYOKNEE_FIGURE("worst_point_error_m", worst), 1e-15);
  EXPECT_LT(MYOKNEE_FIGURE("scale_error", std::abs(r.transform.scale - truth.scale)), 1e-14);
  EXPECT_LT(MYOKNEE_FIGURE("iterations", r.iterations), 12);
  EXPECT_LT(r.meanDistance, 1e-15);
}

TEST(MeshIcp, RigidModeKeepsTheScaleAndRecoversARigidMove) {
  const TriangleMesh surface = bumpySurface(0.04, 80);
  const MeshClosestPoint closest(surface);
  std::vector<Eigen::Vector3d> points, normals;
  patch(surface, 0.025, points, normals);
  const Similarity truth = Similarity::rigid(Eigen::AngleAxisd(-0.02, Eigen::Vector3d::UnitY()).toRotationMatrix(), {0.001, 0.0005, -0.0015});
  const Similarity away = truth.inverse();
  std::vector<Eigen::Vector3d> moved, movedNormals;
  for (size_t i = 0; i < points.size(); ++i) {
    moved.push_back(away.apply(points[i]));
    movedNormals.push_back(away.R * normals[i]);
  }
  IcpOptions o;
  o.withScale = false;
  o.maxIterations = 400;
  const IcpResult r = registerPointsToMesh(moved, movedNormals, closest, Similarity{}, o);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.transform.scale, 1.0);
  double worst = 0;
  for (const auto& p : moved) worst = std::max(worst, (r.transform.apply(p) - truth.apply(p)).norm());
  EXPECT_LT(worst, 1e-15);
}

TEST(MeshIcp, APatchOnItsMeshStaysPutToRoundOff) {
  const TriangleMesh surface = bumpySurface(0.04, 40);
  const MeshClosestPoint closest(surface);
  std::vector<Eigen::Vector3d> normals;
  const IcpResult r = registerPointsToMesh(surface.vertices, normals, closest, Similarity{});
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 1);
  const double error = std::max({std::abs(r.transform.scale - 1), (r.transform.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(),
                                 r.transform.t.cwiseAbs().maxCoeff()});
  EXPECT_LT(error, 1e-15);
  EXPECT_EQ(r.maxDistance, 0.0);
}

TEST(MeshIcp, NormalsKeepASurfaceFromLockingOntoTheBackOfAThinPlate) {
  // A plate 2 mm thick (top faces +y, bottom −y); the patch is the top, started 0.7 mm low: it
  // finds the top. Started 1.2 mm low, nearer the bottom face, the normal test refuses every pair
  // with the bottom and ICP reports that it did not converge rather than locking onto it.
  TriangleMesh plate = bumpySurface(0.03, 30);
  for (auto& v : plate.vertices) v.y() = 0;
  const int n = static_cast<int>(plate.vertices.size());
  for (int i = 0; i < n; ++i) plate.vertices.push_back(plate.vertices[i] - Eigen::Vector3d(0, 0.002, 0));
  const size_t top = plate.triangles.size();
  for (size_t t = 0; t < top; ++t) plate.triangles.push_back({plate.triangles[t][0] + n, plate.triangles[t][2] + n, plate.triangles[t][1] + n});
  const MeshClosestPoint closest(plate);
  for (double below : {0.0007, 0.0012}) {
    std::vector<Eigen::Vector3d> points, normals;
    for (int i = 0; i < n; ++i)
      if (std::abs(plate.vertices[i].x()) < 0.02 && std::abs(plate.vertices[i].z()) < 0.02) {
        points.push_back(plate.vertices[i] - Eigen::Vector3d(0, below, 0));
        normals.push_back(Eigen::Vector3d::UnitY());
      }
    IcpOptions o;
    o.withScale = false;
    const IcpResult r = registerPointsToMesh(points, normals, closest, Similarity{}, o);
    if (below < 0.001) {
      EXPECT_TRUE(r.converged);
      EXPECT_NEAR(r.transform.t.y(), below, 1e-15);
    } else {
      EXPECT_FALSE(r.converged);
      EXPECT_EQ(r.transform.t.y(), 0.0);
    }
  }
}
