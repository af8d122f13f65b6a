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

/// The seed's muscle model (Esrafilian et al. 2022, J Biomech Eng 144(12):121010, §2.2.1: the
/// EMG-assisted and static-optimisation muscles "implemented with rigid tendons and without parallel
/// elastic components", with Millard et al. 2013's force–length–velocity relation), at activation a:
///   F = a·Fmax·fL(l̃M)·fV(ṽM)·cos α   [N],   l̃M = lM/lopt, ṽM = vM/(lopt·vmax),
/// with lM, α, vM of the rigid tendon above (lM·cos α = lMT − lTs, lM·sin α = lopt·sin α0,
/// vM = vMT·cos α). No passive fibre force, no damping. Its partial derivatives (x = lMT − lTs):
///   ∂F/∂a   = Fmax·fL·fV·cos α,
///   ∂F/∂lMT = a·Fmax·[fL′·cos²α/lopt·fV + fL·fV′·vMT·sin²α/(lM·lopt·vmax)·cos α + fL·fV·sin²α/lM],
///   ∂F/∂vMT = a·Fmax·fL·fV′·cos²α/(lopt·vmax),
/// from ∂lM/∂x = cos α and ∂cos α/∂x = sin²α/lM; all 0 in lMT and vMT where the fibre is held at
/// its minimum length (that state does not move).
struct SeedMuscleForce {
  double force = 0;               ///< F [N]
  double perActivation = 0;       ///< ∂F/∂a [N]
  double dForceDLength = 0;       ///< ∂F/∂lMT [N/m]
  double dForceDSpeed = 0;        ///< ∂F/∂vMT [N·s/m]
  RigidTendonState state;         ///< the fibre state (its passiveForce is not part of F)
};

SeedMuscleForce seedMuscleForce(const MillardCurves& curves, const RigidTendonMuscle& m, double activation, double lmt,
                                double vmt);

}  // namespace myoknee::muscle
