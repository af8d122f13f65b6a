// The per-thread results of one contact pair (Data::contacts): per-triangle depth, pressure and
// energy, the resultants, and the 6×6 stiffness; written by tissue/articular_contact.h.
#pragma once

#include "myoknee/model/contact_mesh.h"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <vector>

namespace myoknee::model {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Resultants of the contacting triangles of a region (or of the whole mesh), in C.
struct ContactSummary {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   ///< Σ p·A·(−n) on the casting body [N]
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  ///< Σ c × p·A·(−n), about C's origin [N·m]
  Eigen::Vector3d centerOfPressure = Eigen::Vector3d::Constant(std::nan(""));   ///< Σ p·A·c / Σ p·A; NaN without contact
  Eigen::Vector3d centerOfProximity = Eigen::Vector3d::Constant(std::nan(""));  ///< Σ d·A·c / Σ d·A
  double contactArea = 0;                          ///< Σ A where p > 0 [m²]
  double meanProximity = 0, maxProximity = 0;      ///< over contacting triangles [m]
  double meanPressure = 0, maxPressure = 0;        ///< over contacting triangles [Pa]
  double energy = 0;                               ///< Σ U [J]
  int numContacting = 0;
};

/// Per-thread buffers of one pair, sized once for the casting mesh (no allocation per frame).
struct ContactPairState {
  ContactPairState() = default;
  explicit ContactPairState(const ContactMesh& casting) { resize(casting.numTriangles()); }
  void resize(int numCastingTriangles);

  std::vector<int> hitTriangle;         ///< target triangle hit last time (−1: none): temporal coherence
  std::vector<double> depth;            ///< proximity d per casting triangle [m] (0 without a hit)
  std::vector<double> pressure;         ///< [Pa]
  std::vector<double> energy;           ///< U per triangle [J]
  std::vector<double> pressureSlope;    ///< dp/dd [Pa/m]
  std::vector<Vector6d> depthGradient;  ///< ∂d/∂(δθ, δp) per triangle (filled when the stiffness is asked)
  ContactSummary total;
  std::array<ContactSummary, kNumContactRegions> regional;
  /// ∂(moment, force)/∂(δθ, δp): the change of (total.moment, total.force) when the casting frame
  /// moves by X_TC ← X_TC·(Rot(δθ), δp), δθ and δp in C (rotation first, SimTK SpatialVec order).
  Matrix6d stiffness = Matrix6d::Zero();
  int coherentHits = 0;  ///< rays resolved by the cached triangle or its neighbours
  int bvhQueries = 0;    ///< rays that went to the BVH
};

}  // namespace myoknee::model
