// Joint reaction loads, as OpenSim's JointReaction analysis reports them: the load that each
// joint's mobilizer applies to its child body, at the origin of the joint's child frame (Simbody's
// M frame), expressed in the child body, the parent body or ground.
//
// Method (per-body inertial force balance, tip to base; Simbody's "free-body" reaction method,
// SimbodyMatterSubsystem::calcMobilizerReactionForcesUsingFreebodyMethod). For body B with
// children C, spatial forces about the body origin Bo, in ground:
//
//     F_B = I_B(A_B) − F_applied,B + Σ_C shift(F_C, Bo)
//     I_B(A_B) = [ I_Bo α + ω × I_Bo ω + m c × a_Bo ;  m (a_Bo + α × c + ω × (ω × c)) ]
//
// A_B = (α, a_Bo): the body's spatial acceleration from (q, u, u̇) [rad/s², m/s²]; c: the centre of
// mass from Bo; F_applied,B: the body forces of gravity, muscle and ligament path tensions (at their
// path points and wrap bodies) and external loads; F_C: the reaction on child C, whose opposite acts
// on B. F_B is then shifted from Bo to Mo. Mobility (generalized) forces — CoordinateActuators,
// springs, the generalized-force part of moving path points, and the constraint forces of coupler
// constraints and locks, which act on mobilities too — do not appear: they act across a mobilizer,
// so they are part of the load it transmits. This is Simbody's convention (mobility forces are
// included in calcMobilizerReactionForces' reactions) and therefore OpenSim's. [N, N·m, m]
//
// Accelerations: OpenSim computes u̇ by forward dynamics with the applied forces (the static-
// optimisation forces overriding the actuators) and the constraints. When those forces reproduce
// the inverse-dynamics generalized forces on every unconstrained coordinate, that u̇ equals the
// kinematic one; this code uses the kinematic u̇ and reports the mismatch instead
// (JointReactionWorkspace::maxResidual: the largest generalized force the applied forces leave
// unexplained on an unconstrained coordinate, couplers folded onto their independent coordinate).
// Given u̇, the reactions depend on the applied body forces only; actuator forces enter the
// residual, not the reactions.
#pragma once

#include "myoknee/mechanics/external_loads.h"
#include "myoknee/mechanics/inverse_dynamics.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/table.h"

#include <string>
#include <vector>

namespace myoknee::mechanics {

/// The frame a reaction is expressed in (OpenSim's express_in_frame: child, parent or ground).
enum class ReactionFrame { Child, Parent, Ground };

/// A joint whose reaction is reported: the inboard mobilizer of its child body.
struct ReactionJoint {
  std::string name;
  model::BodyId child, parent;
  SimTK::MobilizedBodyIndex mobod;  ///< the child's mobilized body
};

/// A joint's reaction on its child at the child-frame origin, in the chosen frame.
struct JointReaction {
  SimTK::Vec3 force{0};   ///< N
  SimTK::Vec3 moment{0};  ///< N·m, about the child-frame origin
  SimTK::Vec3 point{0};   ///< m, the child-frame origin in the chosen frame
};

/// Joints by name, in the order given; empty `names`: every joint of the model in file order.
/// Throws InputError naming `context` for an unknown joint.
std::vector<ReactionJoint> findReactionJoints(const Model& model, const std::vector<std::string>& names,
                                              const std::string& context);

/// Buffers of calcJointReactions, preallocated for one model.
struct JointReactionWorkspace {
  explicit JointReactionWorkspace(const Model& model);
  SimTK::Vector_<SimTK::SpatialVec> A_GB;  ///< body spatial accelerations, ground
  SimTK::Vector_<SimTK::SpatialVec> F_GB;  ///< reaction on each body at its origin, ground
  std::vector<model::BodyId> bodyOfMobod;  ///< mobilized body index → model body
  std::vector<int> actuatorQ;              ///< model actuator → Simbody q index
  double maxResidual = 0;                  ///< see the header comment
  int maxResidualCoordinate = -1;          ///< the model coordinate it is on (−1: none)
};

/// Forces a frame applies beyond the model's own (gravity, springs, ligaments, external loads).
struct AppliedActuation {
  const Eigen::VectorXd* muscleTension = nullptr;  ///< per model muscle, N (path tension)
  const Eigen::VectorXd* actuatorForce = nullptr;  ///< per model actuator (Model::actuators()), N·m or N
};

/// Reactions of `joints` at data.q, data.qdot, data.qddot with the given loads and actuation.
/// Writes data (as calcInverseDynamics, then the muscle and actuator forces added to
/// data.bodyForces, data.mobilityForces, and the leftover generalized forces in data.residual),
/// ws (A_GB, F_GB, maxResidual) and `out` (one entry per joint, resized by the caller).
void calcJointReactions(const Model& model, Data& data, const std::vector<BodyLoad>& loads,
                        const AppliedActuation& actuation, const InverseDynamicsOptions& options,
                        const std::vector<ReactionJoint>& joints, ReactionFrame frame,
                        JointReactionWorkspace& ws, std::vector<JointReaction>& out);

struct JointReactionTrialSettings {
  /// The kinematics: filtered (6 Hz by default, as the analysis that made the forces) and splined
  /// at the forces' times (TrialSettings::times is set from them); `trial.forces`: the model forces applied.
  TrialSettings trial;
  std::vector<std::string> joints;  ///< empty: all
  ReactionFrame frame = ReactionFrame::Child;
  /// A muscle without a column applies no force (a forces file of the solved muscles only, as
  /// emg-assisted writes it) instead of being an InputError; listed in musclesNotGiven.
  bool missingMusclesAreZero = false;
};

struct JointReactionTrialResult {
  Table loads;                       ///< "Joint Reaction Loads", OpenSim's column names
  std::vector<ReactionJoint> joints;
  std::vector<double> maxResidual;       ///< per frame, N·m or N
  std::vector<int> maxResidualCoordinate;  ///< per frame, the model coordinate of maxResidual (−1: none)
  std::vector<std::string> musclesNotGiven;    ///< force-applying muscles without a column (with missingMusclesAreZero)
  std::vector<std::string> actuatorsNotGiven;  ///< force-applying actuators without a column (taken as 0)
};

/// Reactions at every time of `forces` (muscle tensions with the muscles' names, actuator forces
/// with the actuators' names, e.g. a StaticOptimization force file; other columns ignored), with the
/// coordinates filtered and splined as OpenSim's tools do. Column names
/// <joint>_on_<child>_in_<frame>_{fx,fy,fz,mx,my,mz,px,py,pz}. Throws InputError when a force-
/// applying muscle has no column (unless settings.missingMusclesAreZero) or the force times lie outside the coordinates or external loads.
JointReactionTrialResult runJointReactionTrial(const Model& model, const Table& coordinates,
                                               const ExternalLoadSet* loads, const Table& forces,
                                               const JointReactionTrialSettings& settings);

/// "child", "parent", "ground" → ReactionFrame; throws InputError otherwise.
ReactionFrame parseReactionFrame(const std::string& text);

}  // namespace myoknee::mechanics
