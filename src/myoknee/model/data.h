// Per-thread mutable workspace (DESIGN habit 1): Data(model) preallocates every buffer the
// per-frame stages need; the stages write the fields their comments name.
#pragma once

#include "myoknee/model/contact_state.h"
#include "myoknee/model/model.h"
#include "myoknee/model/tree_dynamics.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace myoknee::model {

class Data {
 public:
  explicit Data(const Model& model);

  SimTK::State state;  ///< Simbody state (q, u in Simbody order)
  TreeWorkspace tree;  ///< scratch of the tree recursions (model/tree_dynamics.h)

  // Generalized coordinates in the Model's coordinate order (SI: rad, m).
  Eigen::VectorXd q, qdot, qddot;

  // Kinematics outputs.
  std::vector<SimTK::Vec3> markers_G;  ///< marker positions in ground (calcMarkerPositions)
  Eigen::MatrixXd markerJacobian;      ///< 3·markers × coordinates (calcMarkerJacobian)

  // Inverse dynamics workspace and output.
  SimTK::Vector_<SimTK::SpatialVec> bodyForces;
  SimTK::Vector mobilityForces, knownUdot, residual;
  Eigen::VectorXd tau;                 ///< generalized forces, coordinate order (calcInverseDynamics)
  PathState pathState;         ///< workspace for one path evaluation
  /// Workspace of muscle::calcMomentArms (Simbody order).
  SimTK::Vector_<SimTK::SpatialVec> pathBodyForces;
  SimTK::Vector pathMobilityForces, pathGeneralizedForces;

  // Contact (tissue/contact_stage.h): per pair, in Model::contacts() order.
  std::vector<ContactPairState> contacts;  ///< per-triangle values, resultants, stiffness
  /// Spatial forces (moment about the body origin, force; in ground) of each pair on its casting
  /// and target bodies.
  std::vector<SimTK::SpatialVec> contactOnCasting_G, contactOnTarget_G;
  std::vector<Eigen::Isometry3d> contactX_TC;  ///< pose of the casting mesh in the target mesh frame

  // Workspace of calcMarkerJacobian (Simbody order).
  SimTK::Array_<SimTK::MobilizedBodyIndex> markerBodies_;
  SimTK::Array_<SimTK::Vec3> markerStations_;
  SimTK::Matrix stationJacobian_;
};

}  // namespace myoknee::model
