// Passive flexion (OpenSim JAM's secondary-constraint sweep, ../shared/specs/comak-jam.md §2,
// done as a sequence of quasi-static equilibria): knee flexion stepped from start to end, the
// muscles at a small constant activation, no external load, the secondary knee coordinates in
// equilibrium at each step (warm-started from the previous one). Results as tables and as one
// SimmSpline per secondary coordinate of flexion (what a 1-DoF knee couples).
#pragma once

#include "myoknee/io/function_set.h"
#include "myoknee/mechanics/knee_equilibrium.h"
#include "myoknee/table.h"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace myoknee::mechanics {

struct PassiveFlexionOptions {
  /// The knee (none: the model's 12-DoF knee, model::twelveDofKneeSide). It names the flexion
  /// coordinate (knee_flex_<side>) and, when equilibrium.secondary is empty, the secondary
  /// coordinates (kneeSecondaryCoordinates).
  std::optional<model::KneeSide> side;
  std::string flexionCoordinate;  ///< "" = knee_flex_<side>
  double start = 0, end = 90, step = 5;  ///< [deg] (flexion of a Rotational coordinate)
  double activation = 0.01;              ///< every muscle; 0 with passiveMuscleForce = passive only
  bool passiveMuscleForce = true;
  EquilibriumOptions equilibrium;
};

/// One step of the sweep.
struct PassiveFlexionStep {
  double flexion = 0;        ///< [rad]
  EquilibriumReport report;
  double seconds = 0;        ///< wall time of the solve
};

struct PassiveFlexionResult {
  model::CoordinateId flexion;  ///< the swept coordinate
  std::vector<model::CoordinateId> secondary;
  std::vector<PassiveFlexionStep> steps;
  Eigen::MatrixXd secondaryValues;  ///< steps × secondary, SI (rad, m)
  Eigen::MatrixXd ligamentForces;   ///< steps × ligaments [N], quasi-static
  /// steps × (pairs · 12): per pair the casting resultant force (x, y, z) and moment (x, y, z) in
  /// the casting mesh frame, then the force of regions 4 and 5 (−z, +z of the casting mesh frame)
  /// — see contactForceTable for the labels.
  Eigen::MatrixXd contactForces;
  bool allConverged() const;
};

/// Runs the sweep on data (other coordinates held at data.q; start from data.q's secondary
/// values). `progress` is called after each step. Throws InputError when the flexion coordinate
/// is unknown or the step does not move from start towards end.
PassiveFlexionResult runPassiveFlexion(const Model& model, Data& data, const PassiveFlexionOptions& options,
                                       const std::function<void(int step, int steps, const PassiveFlexionStep&)>& progress = {});

/// time = step index; knee flexion and the secondary coordinates (OpenSim names; rotations in
/// degrees, inDegrees=yes).
Table secondaryKinematicsTable(const Model& model, const PassiveFlexionResult& r, const PassiveFlexionOptions& o);
/// time = step index; <ligament>.force_total [N].
Table ligamentForceTable(const Model& model, const PassiveFlexionResult& r);
/// time = step index; <force>.<casting mesh>.total.contact_force_x … regional.contact_force_{x,y,z}_{4,5}.
Table contactForceTable(const Model& model, const PassiveFlexionResult& r);
/// time = step index; flexion [deg], converged (1/0), status code, Newton iterations, settle
/// steps, residual evaluations, scaled residual norm, max |force| and |moment| residual, and with
/// `withSeconds` the wall time of each solve (left out by default: two runs give the same bytes).
Table passiveFlexionStatusTable(const PassiveFlexionResult& r, bool withSeconds = false);

/// Per secondary coordinate a SimmSpline of the converged steps, x = flexion [rad], y = the
/// coordinate [rad or m], named by the coordinate's path /jointset/<joint>/<coordinate> (as COMAK
/// names them; io::addSecondaryCouplers and io::findFunction read paths and bare names).
std::vector<io::NamedFunction> fitSecondaryFunctions(const Model& model, const PassiveFlexionResult& r);

}  // namespace myoknee::mechanics
