// Iterative closest point (Besl & McKay, IEEE PAMI 14(2):239–256, 1992) of a point set onto a
// triangle mesh, point-to-plane (Chen & Medioni, Image Vis. Comput. 10(3):145–155, 1992; the
// linearised step of Low, UNC TR04-004, 2004), rigid or with a uniform scale: the registration of
// a template knee's implant surface onto a subject's implant (mechanics/knee_graft.h).
#pragma once

#include "myoknee/model/mesh_closest_point.h"
#include "myoknee/model/similarity.h"

#include <Eigen/Core>

#include <limits>
#include <vector>

namespace myoknee::model {

struct IcpOptions {
  bool withScale = true;     ///< similarity (scale free) or rigid
  int maxIterations = 200;
  /// Converged when no point moves more than this between two iterations [units of the points].
  double tolerance = 1e-9;
  /// A pair is used only when the transformed source normal and the hit triangle's normal have a
  /// cosine ≥ this (−2: normals ignored). Keeps a surface from locking onto the other side of a
  /// thin part.
  double minNormalCosine = 0.5;
  /// Pairs farther apart than this are not used [units of the points].
  double maxDistance = std::numeric_limits<double>::infinity();
};

struct IcpResult {
  Similarity transform;   ///< source → target
  int iterations = 0;
  bool converged = false;
  int pairs = 0;          ///< pairs used in the last fit
  double rmsDistance = 0, meanDistance = 0, maxDistance = 0;  ///< of those pairs, at the result
};

/// Registers `points` (with unit `normals`, or empty to ignore normals) onto `target`, starting
/// from `initial`: each iteration pairs every transformed point with its closest point on the
/// mesh, drops pairs failing the normal or distance test, and takes the step (ω, δ, σ) that
/// minimises Σ (n·(x + ω×(x − c) + σ(x − c) + δ − y))² (n the hit triangle's normal, c the pairs'
/// centroid; σ = 0 when rigid), applied as c + (1 + σ)·Rot(ω)·(x − c) + δ, until no point moves by
/// more than the tolerance. Points already on the mesh give a zero step: the identity stays exact.
IcpResult registerPointsToMesh(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                               const MeshClosestPoint& target, const Similarity& initial, const IcpOptions& options = {});

}  // namespace myoknee::model
