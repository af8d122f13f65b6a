// The residual of quasi-static knee equilibrium and its Jacobian: the net generalized force on
// the secondary knee coordinates (ligaments, articular contact, muscles, springs, gravity,
// external loads, minus the inertial forces of the given motion) and its derivative with respect
// to those coordinates.
#pragma once

#include "myoknee/mechanics/inverse_dynamics.h"
#include "myoknee/model/knee_side.h"
#include "myoknee/muscle/rigid_tendon.h"
#include "myoknee/tissue/articular_contact.h"

#include <Eigen/Core>
#include <Eigen/LU>

#include <string>
#include <vector>

namespace myoknee::mechanics {

/// The secondary knee coordinates of OpenSim JAM's models: every unlocked coordinate of the
/// joints knee_<side> and pf_<side> except knee_flex_<side>, in model order (11 on lenhart2015, DM
/// and a grafted left knee). Throws InputError naming the model when there is none.
std::vector<model::CoordinateId> kneeSecondaryCoordinates(const Model& model, model::KneeSide side);

/// kneeSecondaryCoordinates(model, model::twelveDofKneeSide(model)).
std::vector<model::CoordinateId> defaultKneeSecondaryCoordinates(const Model& model);

/// The coordinates named in `names` (InputError naming `context` for an unknown one).
std::vector<model::CoordinateId> coordinatesByName(const Model& model, const std::vector<std::string>& names,
                                                   const std::string& context);

/// Muscle and external loads of one equilibrium.
struct EquilibriumLoads {
  /// Per muscle (Model::muscles() order): activation → rigid-tendon Millard force on its path
  /// (muscle/rigid_tendon.h). Empty: every muscle at `defaultActivation`.
  Eigen::VectorXd activation;
  double defaultActivation = 0.0;
  bool passiveMuscleForce = true;  ///< add the fibre's passive force Fmax·fPE·cos α
  /// Per muscle: a given tendon tension [N] used instead of the activation when non-empty.
  Eigen::VectorXd tension;
  std::vector<BodyLoad> external;  ///< in ground, applied to the bodies
};

/// Which forces take part, and the finite-difference step of the non-contact Jacobian.
struct ResidualOptions {
  bool gravity = true, springs = true, ligaments = true, muscles = true, contact = true;
  bool temporalCoherence = true;  ///< contact rays try their previous hit first
  double fdStep = 1e-6;           ///< [rad or m] forward difference of the cheap part
  /// ∂q̇/∂q of the secondary coordinates in the Jacobian: 0 when their speeds are held (quasi-
  /// static), 1/Δt when they follow q̇ = (q − q_previous frame)/Δt (COMAK), so the damping of
  /// ligaments and springs enters the Jacobian.
  double speedPerPosition = 0;
};

/// Per-thread buffers of the residual and Jacobian (sized once; no allocation per call).
struct ResidualWorkspace {
  /// `rows`: the coordinates whose net generalized force is the residual; empty: the secondary
  /// ones (a square system).
  ResidualWorkspace(const Model& model, std::vector<model::CoordinateId> secondary, std::vector<model::CoordinateId> rows = {});

  std::vector<model::CoordinateId> secondary;  ///< the unknowns (Jacobian columns), in this order
  std::vector<model::CoordinateId> rows;       ///< the equations (residual rows), in this order
  std::vector<bool> translational;            ///< per secondary coordinate
  std::vector<muscle::MillardCurves> curves;  ///< per muscle
  std::vector<muscle::RigidTendonMuscle> muscleParams;
  Eigen::VectorXd muscleTension;              ///< last evaluated tension per muscle [N]
  std::vector<char> muscleSpansSecondary;     ///< per muscle: its path spans a secondary coordinate
  /// Per muscle j (ligament l) and secondary coordinate i, at j·ns + i: its path spans coordinate i
  /// (the finite difference of column i evaluates only those paths).
  std::vector<char> muscleSpansColumn, ligamentSpansColumn;
  /// Columns whose differences evaluate the same paths form a group: per column its group, per
  /// group its first column, and per group the base value of the cheap residual (rows × groups).
  std::vector<int> columnGroup, groupColumn;
  Eigen::MatrixXd r0Group;

  SimTK::Vector_<SimTK::SpatialVec> bodyForces, contactBodyForces;
  SimTK::Vector mobilityForces, generalizedForces;
  /// The contact pairs' generalized force per Simbody u at the last full evaluation (−∂U/∂q for
  /// the elastic energy U with the hit triangles fixed).
  SimTK::Vector contactGeneralizedForce;
  /// Casting resultant of each pair (moment about the casting mesh origin, force; casting mesh
  /// frame) at the last full evaluation: held fixed by the finite differences.
  std::vector<tissue::Vector6d> frozenWrench_C;
  // Relative Jacobian of each pair: rows (δθ, δp) of the casting frame in the target frame,
  // expressed in the casting frame (the variables of the pair stiffness), columns secondary.
  SimTK::Matrix_<SimTK::SpatialVec> frameJacobian;
  Eigen::Matrix<double, 6, Eigen::Dynamic> relativeJacobian, stiffnessTimesJacobian, relativeJacobianRows;
  /// Σ_pairs J_relᵀ K J_rel on the secondary coordinates (secondary × secondary) at the last
  /// Jacobian: the contact's part of ∂r/∂q_s, i.e. minus the Hessian of the contact energy with
  /// the hit triangles fixed.
  Eigen::MatrixXd contactStiffness;
  Eigen::VectorXd r0, r1, q0;
};

/// r_i = net generalized force on row coordinate i (ws.rows) at data.q, data.qdot, data.qddot:
/// Σ applied (gravity, springs, ligaments, muscles, contact, external) − (M q̈ + c(q, q̇)), i.e.
/// minus the inverse-dynamics generalized force; zero at equilibrium. [N·m or N]
/// With `contactStiffness` the contact pairs also compute their 6×6 stiffness. Writes
/// data.state, data.tau, data.contacts, ws.muscleTension, ws.frozenWrench_C,
/// ws.contactGeneralizedForce and `r`.
void calcEquilibriumResidual(const Model& model, Data& data, const EquilibriumLoads& loads,
                             const ResidualOptions& options, ResidualWorkspace& ws, Eigen::Ref<Eigen::VectorXd> r,
                             bool contactStiffness = false);

/// ∂r/∂q_secondary at data.q, with r from calcEquilibriumResidual at the same q (called here,
/// with the stiffness): J = Σ_pairs J_relᵀ K J_rel  +  FD[r_cheap].
///  - K (6×6) is the analytic stiffness of each pair's casting resultant in the casting frame C
///    with respect to the body-fixed perturbation (δθ, δp) of C relative to the target frame T
///    (tissue/articular_contact.h); J_rel maps secondary speeds to (ω, v) of C relative to T,
///    expressed in C (Simbody frame Jacobians of the two bodies at C's origin).
///  - r_cheap is the residual with every pair's casting wrench held fixed in C: its forward
///    difference (step options.fdStep; in column i only the ligaments and muscles whose paths span
///    coordinate i, the others' generalized forces being independent of it) holds
///    the ligament, muscle, spring, gravity and inertial
///    derivatives and the geometric term (∂J_relᵀ/∂q)·W of contact, which is therefore kept.
///  - Dropped: the motion of the hit triangles (K holds them fixed) and the change of the rays'
///    hit set within the step (both zero almost everywhere).
/// With options.speedPerPosition = k, each difference also moves the coordinate's speed by k·h.
/// `evaluated`: calcEquilibriumResidual(…, contactStiffness = true) has just been called at this
/// data.q and `r` holds its result (the solver's line search does this), so it is not repeated.
/// Writes `J` (rows × secondary), `r` and data.contacts (unless `evaluated`); data.state is
/// left realized at data.q, while data.tau, data.pathState and ws.muscleTension are those of the
/// last perturbed evaluation.
void calcEquilibriumJacobian(const Model& model, Data& data, const EquilibriumLoads& loads,
                             const ResidualOptions& options, ResidualWorkspace& ws, Eigen::Ref<Eigen::VectorXd> r,
                             Eigen::Ref<Eigen::MatrixXd> J, bool evaluated = false);

/// Tension of every ligament [N] at data.state (realized to Velocity), quasi-static when
/// `withDamping` is false. Writes `force` (Model::ligaments() order) and data.pathState.
void calcLigamentTensions(const Model& model, Data& data, bool withDamping, Eigen::Ref<Eigen::VectorXd> force);

}  // namespace myoknee::mechanics
