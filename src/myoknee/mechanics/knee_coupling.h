// The 1-DoF knee of a model with a 12-DoF one (the seed's 1-DoF models, Methods 2.3): every
// secondary knee coordinate made a function of knee flexion (passive flexion's splines), written
// into the knee's and the patella's CustomJoint, so that the knee has one degree of freedom.
//
//   knee joint:    each TransformAxis g(q_s) of a secondary coordinate q_s (g linear: a q_s + b)
//                  becomes a·f_s(θ) + b of the flexion θ; the secondary coordinates are removed.
//   patella joint: the same with its own coordinate β (an OpenSim joint's axes may use only the
//                  joint's coordinates), held equal to θ by a CoordinateCouplerConstraint β = θ
//                  (the Rajagopal 2015 knee's knee_angle_beta).
//   forces:        ligaments and articular contacts across the knee or patellofemoral joint, springs
//                  and actuators on secondary coordinates removed (on a kinematic knee they would
//                  only add forces of θ along the passive path; the contact force is the knee
//                  joint's reaction); the muscles whose path ends on the patella continued along the
//                  patellar tendon (the mean line of the ligament bundles joining the patella to the
//                  tibia, with their wraps) to the tibia, their tendon slack length lengthened by
//                  what the path gains at the default pose, so that their pull reaches the tibia in
//                  the knee's reaction, as in OpenSim's 1-DoF knees (Rajagopal 2015, gait2392).
//
// The composition is exact: a SimmSpline's (and a piecewise-linear function's) values are linear in
// its knots' y, so a·f + b is the spline of (x, a·y + b); with DM.osim's a = ±1, b = 0 bit for bit.
#pragma once

#include "myoknee/io/function_set.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/osim_knee_coupling.h"
#include "myoknee/model/spec.h"

#include <string>
#include <vector>

namespace myoknee::mechanics {

struct KneeCouplingOptions {
  /// The knee's flexion coordinate. Empty: the first coordinate of the model's knee joint with
  /// secondary coordinates (a CustomJoint named *knee* with more than one coordinate; with two,
  /// the one whose coordinates the functions name).
  std::string flexion;
  /// The patellofemoral joint. Empty: the joint named *pf* or *patell* whose parent is the knee's
  /// parent body (none found: the knee alone); "none": the knee alone.
  std::string patellaJoint;
  /// The patella coordinate's name. Empty: <flexion>_beta.
  std::string patellaCoordinate;
  /// Continue the muscles that end on the patella along the patellar tendon to the tibia.
  bool patellarTendon = true;
  /// Other coordinates to lock at their default value (not the knee's; e.g. a free patella of the
  /// other leg that no muscle can hold in static optimisation).
  std::vector<std::string> lock;
};

/// What couples the knee of `spec` (read from its .osim) to its flexion through `functions` (read
/// from `functionsFile`: one function of flexion per secondary coordinate, named by the coordinate
/// or its path /jointset/<joint>/<coordinate>, as `passive-flexion` and COMAK write them). Tendon
/// slack lengths of extended paths are measured on the coupled model at its default pose.
/// Throws InputError naming the file and element: no knee (or the --flexion coordinate not in the
/// model), a knee without secondary coordinates, a secondary coordinate without a function, a
/// function of a coordinate that is not one of the knee's secondary coordinates, a secondary axis
/// whose function is not linear in its coordinate, a coupler or moving/conditional path point that
/// depends on a secondary coordinate, a patella coordinate name the model already has, a coordinate
/// to lock that the model lacks or that the coupling removes or keeps as the knee's.
io::OsimKneeCoupling planKneeCoupling(const model::ModelSpec& spec, const std::vector<io::NamedFunction>& functions,
                                      const std::string& functionsFile, const KneeCouplingOptions& options);

/// `spec` with `coupling` applied (what io::writeCoupledKneeOsim writes into the .osim): the same
/// model as reading the written file back.
model::ModelSpec applyKneeCoupling(const model::ModelSpec& spec, const io::OsimKneeCoupling& coupling);

/// a·f(x) + b as a function of the same kind as f (Multiplier folded into its inner function).
/// Throws InputError naming `what` for a GCVSpline unless a = 1, b = 0.
model::FunctionSpec composeLinear(const model::FunctionSpec& f, double a, double b, const std::string& what);

}  // namespace myoknee::mechanics
