// Closest points on a triangle mesh (mesh_closest_point.h); nanoflann (Debian libnanoflann-dev,
// header only) stays private to this file.
#include "myoknee/model/mesh_closest_point.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace myoknee::model {

Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

namespace {

// nanoflann's dataset adaptor over the centroids.
struct CentroidCloud {
  const std::vector<Eigen::Vector3d>* points;
  size_t kdtree_get_point_count() const { return points->size(); }
  double kdtree_get_pt(size_t i, size_t dim) const { return (*points)[i][static_cast<int>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, CentroidCloud>, CentroidCloud, 3, size_t>;

}  // namespace

struct MeshClosestPoint::Tree {
  CentroidCloud cloud;
  KdTree index;
  explicit Tree(const std::vector<Eigen::Vector3d>& c) : cloud{&c}, index(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {
    index.buildIndex();
  }
};

MeshClosestPoint::MeshClosestPoint(const TriangleMesh& mesh) : mesh_(mesh) {
  centroids_.reserve(mesh.triangles.size());
  normals_.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[static_cast<size_t>(t[0])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<size_t>(t[1])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<size_t>(t[2])];
    const Eigen::Vector3d g = (a + b + c) / 3;
    centroids_.push_back(g);
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    normals_.push_back(len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero());
    maxRadius_ = std::max({maxRadius_, (a - g).norm(), (b - g).norm(), (c - g).norm()});
  }
  if (!centroids_.empty()) tree_ = std::make_unique<Tree>(centroids_);
}

MeshClosestPoint::~MeshClosestPoint() = default;

ClosestPoint MeshClosestPoint::find(const Eigen::Vector3d& p) const {
  ClosestPoint best;
  if (!tree_) return best;
  const auto test = [&](size_t i) {
    const auto& t = mesh_.triangles[i];
    const Eigen::Vector3d q = closestPointOnTriangle(p, mesh_.vertices[static_cast<size_t>(t[0])],
                                                     mesh_.vertices[static_cast<size_t>(t[1])], mesh_.vertices[static_cast<size_t>(t[2])]);
    const double d = (q - p).norm();
    if (best.triangle < 0 || d < best.distance) best = {static_cast<int>(i), q, d};
  };
  // The nearest centroid's triangle bounds the answer from above.
  size_t nearest = 0;
  double d2 = 0;
  tree_->index.knnSearch(p.data(), 1, &nearest, &d2);
  test(nearest);
  // Every triangle with a point within best.distance has its centroid within best.distance + r_max.
  const double r = best.distance + maxRadius_;
  std::vector<std::pair<size_t, double>> matches;
  tree_->index.radiusSearch(p.data(), r * r * (1 + 1e-12), matches, nanoflann::SearchParams(32, 0, false));
  for (const auto& m : matches) test(m.first);
  return best;
}

}  // namespace myoknee::model
