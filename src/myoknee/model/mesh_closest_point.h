// The closest point of a triangle mesh to a query point (exact), for mesh registration and for
// projecting one mesh onto another (model/mesh_icp.h, model/mesh_patch.h).
#pragma once

#include "myoknee/model/triangle_mesh.h"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace myoknee::model {

/// The closest point q of triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 2005,
/// §5.1.5: Voronoi regions of the vertices, edges and face). A vertex is returned exactly when p
/// is that vertex.
Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c);

struct ClosestPoint {
  int triangle = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double distance = 0;
};

/// Exact closest-point queries on one immutable mesh: a k-d tree of triangle centroids gives a
/// first candidate at distance d₀; every triangle whose centroid lies within d₀ + r_max of the
/// query (r_max: the largest centroid-to-vertex distance of the mesh) is then tested, so the
/// answer is the true closest point. Thread-safe after construction.
class MeshClosestPoint {
 public:
  explicit MeshClosestPoint(const TriangleMesh& mesh);
  ~MeshClosestPoint();
  MeshClosestPoint(const MeshClosestPoint&) = delete;
  MeshClosestPoint& operator=(const MeshClosestPoint&) = delete;

  ClosestPoint find(const Eigen::Vector3d& p) const;
  /// Unit normal of triangle i ((v1 − v0) × (v2 − v0), as the contact meshes define it).
  const Eigen::Vector3d& normal(int triangle) const { return normals_[static_cast<size_t>(triangle)]; }
  const TriangleMesh& mesh() const { return mesh_; }

 private:
  struct Tree;
  const TriangleMesh& mesh_;
  std::vector<Eigen::Vector3d> centroids_, normals_;
  double maxRadius_ = 0;
  std::unique_ptr<Tree> tree_;
};

}  // namespace myoknee::model
