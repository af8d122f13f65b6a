// Rigid-tendon Millard2012 muscle force (Millard et al. 2013; OpenSim
// MuscleFixedWidthPennationModel, Millard2012EquilibriumMuscle):
//   fibre along the tendon axis  lM·cos α = lMT − lTs  (tendon at its slack length),
//   constant thickness            h = lopt·sin α0 = lM·sin α  ⇒  lM = √(h² + (lMT − lTs)²),
//   fibre velocity                vM = vMT·cos α  (d/dt of the above with lTs constant),
//   active force along the tendon F = a·Fmax·fL(lM/lopt)·fV(vM/(lopt·vmax))·cos α,
//   passive force along the tendon Fp = Fmax·fPE(lM/lopt)·cos α.
// Units: m, m/s, N, rad; vmax in optimal fibre lengths per second.
// OpenSim 3.3's StaticOptimization (use_muscle_physiology) writes the fibre force a·Fmax·fL·fV,
// without cos α and without passive force: the ps reference forces are reproduced to 0.25 % that
// way and are off by exactly 1/cos α otherwise (tests/test_muscle_rigid_tendon_reference.cpp).
// That force is activeForcePerActivation / cos α here.
#pragma once

#include "myoknee/model/muscle_parameters.h"
#include "myoknee/muscle/millard_curves.h"

namespace myoknee::model {
struct Muscle;
}

namespace myoknee::muscle {

/// Parameters of one muscle: its Hill parameters and the cap on its pennation.
struct RigidTendonMuscle : model::MuscleParameters {
  double maximumPennationAngle = 1.4706289056333368;  ///< acos(0.1), OpenSim's default cap [rad]
};

/// The parameters of a compiled model muscle (its Hill parameters, OpenSim's default cap).
RigidTendonMuscle rigidTendonMuscle(const model::Muscle& m);

/// Fibre state and forces for one frame.
struct RigidTendonState {
  double fibreLength = 0, normFibreLength = 0;      ///< lM [m], lM/lopt
  double pennationAngle = 0, cosPennation = 1;      ///< α [rad]
  double fibreVelocity = 0, normFibreVelocity = 0;  ///< vM [m/s] (> 0 lengthening), vM/(lopt·vmax)
  double activeForceLength = 0, forceVelocity = 0, passiveForceLength = 0;  ///< fL, fV, fPE
  double activeForcePerActivation = 0;  ///< Fmax·fL·fV·cos α [N]: F = a · this
  double passiveForce = 0;              ///< Fmax·fPE·cos α [N]
};

/// Fibre kinematics and the force terms at MTU length `lmt` [m] and lengthening speed `vmt`
/// [m/s]. The fibre is held at OpenSim's minimum length max(0.01·lopt, h/sin α_max) when the
/// MTU is shorter than that allows.
RigidTendonState rigidTendonState(const MillardCurves& curves, const RigidTendonMuscle& m, double lmt, double vmt);

/// Tendon force of the rigid-tendon muscle at activation `a`: a·Fmax·fL·fV·cos α (+ the passive
/// part when `withPassive`).
inline double rigidTendonForce(const RigidTendonState& s, double activation, bool withPassive) {
  return activation * s.activeForcePerActivation + (withPassive ? s.passiveForce : 0.0);
}

}  // namespace myoknee::muscle
