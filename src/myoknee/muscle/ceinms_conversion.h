// OpenSim Millard2012EquilibriumMuscle (and any muscle with the same four Hill parameters) →
// CEINMS MTU parameters, as a CEINMS subject file is usually made from a scaled OpenSim model
// (ceinms.md §3, "Initial l0/lts come from a scaled OpenSim model"). The five Hill parameters
// carry over as they are (CeinmsMtuParameters extends model::MuscleParameters):
//   optimalFibreLength  l0  = optimal_fiber_length          [m]
//   tendonSlackLength   lts = tendon_slack_length           [m]
//   maxIsometricForce   F0  = max_isometric_force           [N]
//   pennationAngle      φ0  = pennation_angle_at_optimal    [rad]
//   maxContractionVelocity  = max_contraction_velocity      [l0/s] (same unit in both)
//   strengthCoefficient s = 1, damping dm = 0.1, percentageChange γ = 0.15 (CEINMS defaults).
// Not carried over: Millard's curves (the CEINMS default curves are used: CeinmsCurves::defaults;
// they differ from Millard's, e.g. the CEINMS tendon reaches F0 at 3.3 % strain, Millard's at
// 4.9 %), its fibre damping and minimum-activation / maximum-pennation limits.
#pragma once

#include "myoknee/model/model.h"
#include "myoknee/muscle/ceinms_muscle.h"

namespace myoknee::muscle {

CeinmsMtuParameters ceinmsParametersFromOsim(const model::Muscle& m);

}  // namespace myoknee::muscle
