// A bounding-volume hierarchy of a triangle mesh for ray casting (Embree 3, single precision).
// Embree finds which triangle a ray hits; the caller refines the hit in double precision
// (intersectTriangle) where the distance matters. Embree stays private to this file's .cpp.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <memory>
#include <vector>

namespace myoknee::model {

/// A ray hit: the triangle, the signed distance along the ray and the barycentric coordinates.
struct RayHit {
  int triangle = -1;
  double distance = 0;
  double u = 0, v = 0;
};

/// Möller–Trumbore ray/triangle intersection in double precision (Möller & Trumbore 1997,
/// J. Graphics Tools 2(1)). Returns false when the ray is parallel to the triangle
/// (|det| < 1e-14 relative to the edge lengths) or the hit falls outside the triangle by more than
/// `slack` in barycentric terms. The distance is signed (no t ≥ 0 test): the caller filters it.
bool intersectTriangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, const Eigen::Vector3d& v0,
                       const Eigen::Vector3d& v1, const Eigen::Vector3d& v2, double slack, RayHit& hit);

/// Immutable BVH over a mesh, built once; intersect() is thread-safe.
class MeshBvh {
 public:
  MeshBvh(const std::vector<Eigen::Vector3d>& vertices, const std::vector<std::array<int, 3>>& triangles);
  ~MeshBvh();
  MeshBvh(const MeshBvh&) = delete;
  MeshBvh& operator=(const MeshBvh&) = delete;

  /// The nearest triangle hit by origin + t·direction with tnear ≤ t ≤ tfar (direction need not
  /// be unit; t in its units). Single precision: refine with intersectTriangle. False on a miss.
  bool intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double tnear, double tfar,
                 RayHit& hit) const;

  /// The most rays one intersectMany call takes.
  static constexpr int kMaxRays = 64;
  /// intersect() for n ≤ kMaxRays rays origin[k] + t·direction[k], tnear ≤ t ≤ tfar, traced as one
  /// coherent stream (Embree's packets: the same hits as one at a time, fewer BVH visits). found[k]
  /// tells whether ray k hit, and then hits[k] holds the hit. No allocation.
  void intersectMany(int n, const Eigen::Vector3d* origin, const Eigen::Vector3d* direction, double tnear, double tfar,
                     RayHit* hits, bool* found) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace myoknee::model
