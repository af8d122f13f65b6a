// The multibody operators of the per-frame stages as our own recursions over the tree: Jᵀ·F, the
// inverse-dynamics residual, a block of the mass matrix, frame and station Jacobians. Simbody's versions of
// these (multiplyBySystemJacobianTranspose, calcResidualForceIgnoringConstraints, calcM,
// calcFrameJacobian, calcStationJacobian) allocate temporaries on every call — about 2,400 a COMAK frame. These read
// only what Simbody has cached in the realized state (hinge columns H, body poses, spatial
// inertias, Coriolis accelerations and centrifugal forces) and work in a TreeWorkspace sized once,
// so the frame loop does not allocate. Same conventions as Simbody: spatial vectors are
// (angular, linear) in ground, body forces are about the body origin, mobilized bodies are
// numbered parents before children, results in Simbody's u order. Constraints are ignored, as in
// calcResidualForceIgnoringConstraints.
#pragma once

#include <Eigen/Core>
#include <simbody/Simbody.h>

#include <vector>

namespace myoknee::model {

/// Scratch of the recursions, one per thread (model::Data holds one: data.tree).
struct TreeWorkspace {
  explicit TreeWorkspace(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state);
  std::vector<SimTK::SpatialVec> z;  ///< per body: spatial force of its subtree at its origin
  std::vector<SimTK::SpatialVec> a;  ///< per body: spatial acceleration J·u̇ of its origin
  std::vector<SimTK::SpatialVec> H;  ///< per u: hinge column (H_PB_G), gathered per call
  std::vector<int> parent;           ///< per body: parent body index (−1 for ground)
  std::vector<int> firstU, numU;     ///< per body: its mobilities in Simbody's u order
  std::vector<int> bodyOfU;          ///< per u: the body it moves
  SimTK::Vector unitUdot, column;    ///< workspace of calcMassMatrixBlock (size nu)
};

/// f = Jᵀ·F_G: the generalized forces of body forces F_G (moment about the body origin, force;
/// in ground). f is resized to nu if it has another size.
void multiplyByJacobianTranspose(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state,
                                 const SimTK::Vector_<SimTK::SpatialVec>& F_G, TreeWorkspace& ws, SimTK::Vector& f);

/// residual = M·u̇ + C(q,u) − (mobility forces + Jᵀ·body forces), as Simbody's
/// calcResidualForceIgnoringConstraints. Needs the state realized to Velocity.
void calcResidualForce(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state,
                       const SimTK::Vector& mobilityForces, const SimTK::Vector_<SimTK::SpatialVec>& bodyForces,
                       const SimTK::Vector& udot, TreeWorkspace& ws, SimTK::Vector& residual);

/// M(u_i, u_j) for the listed u indices (rows and columns in that order) into `block`
/// (resized if needed). One tree pass per listed u.
void calcMassMatrixBlock(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state,
                         const std::vector<int>& us, TreeWorkspace& ws, Eigen::Ref<Eigen::MatrixXd> block);

/// Row `row` of a frame Jacobian: J(row, u) maps u to the spatial velocity (ω, v of the station)
/// of the frame on `body` whose origin is `station_B` (in the body frame), as Simbody's
/// calcFrameJacobian. Entries of u that do not move the body are zero.
void calcFrameJacobianRow(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state,
                          SimTK::MobilizedBodyIndex body, const SimTK::Vec3& station_B, TreeWorkspace& ws, int row,
                          SimTK::Matrix_<SimTK::SpatialVec>& J);

/// Rows firstRow … firstRow + 2 of a station Jacobian: J(firstRow + a, u) maps u to component a
/// of the ground velocity of the point `station_B` on `body`, as Simbody's calcStationJacobian.
void calcStationJacobianRows(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state,
                             SimTK::MobilizedBodyIndex body, const SimTK::Vec3& station_B, TreeWorkspace& ws, int firstRow,
                             SimTK::Matrix& J);

}  // namespace myoknee::model
