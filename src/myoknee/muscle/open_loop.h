// CEINMS's open-loop EMG-driven simulation of a trial, as its calibration and its open-loop
// execution run it (../shared/specs/ceinms.md §2, §3, §5, §6): per MTU, excitation (EMG through
// the excitation generator, clamped to [0, 1]) → Lloyd–Besier filter run once per EMG sample →
// exponential shape → stiff-tendon fibre length at each kinematic frame → offline fibre velocity
// (the derivative of the FMM cubic spline through the whole trial's fibre-length trace, at the
// frames) → MTU force; the fibre-length penalty 100·(lm/l0 − 1)² where |lm/l0 − 1| > 0.5. The joint
// moments are τ_k = Σ_i r_ik·F_i over the MTUs of DoF k. Used by the calibration
// (calibrate/calibration.h) and CEINMS's execution (solve/ceinms_execution.h); the trial comes from
// CEINMS's files (muscle/ceinms_trial.h) or an OpenSim model's trial (calibrate/model_problem.h).
//
// One MTU is simulated at a time (simulateOpenLoopMtu), on its own parameters only: that is what
// makes the calibration's caching possible (an SA step changes one parameter, so only the MTUs it
// touches are re-simulated). The force is returned per unit strength coefficient (F/s), because s
// only scales it. Per-call work uses the caller's OpenLoopWorkspace; nothing is allocated.
#pragma once

#include "myoknee/muscle/ceinms_muscle.h"
#include "myoknee/muscle/millard_curves.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace myoknee::muscle {

/// One trial prepared for the open-loop simulation (everything that does not depend on the
/// calibrated parameters). Muscles are in the calibration's order; DoFs in its DoF order.
struct OpenLoopTrial {
  std::string name;
  std::vector<double> frameTime;        ///< kinematic (lmt) frames [s]
  Eigen::MatrixXd lmt;                  ///< frames × muscles [m]
  std::vector<Eigen::MatrixXd> momentArm;  ///< per DoF: frames × muscles [m] (0 where the MTU is not in the DoF)
  Eigen::MatrixXd idMoment;             ///< frames × DoFs, the inverse-dynamics (external) moments [N·m]
  Eigen::MatrixXd excitation;           ///< EMG samples × muscles: the generator's output, unclamped
  std::vector<long> frameSample;        ///< per frame, the EMG sample paired with it (t_emg + d ≥ t_frame)
  std::vector<char> hasExcitation;      ///< per muscle: 0 when the generator gives it no input
  /// After the first frame, step the activation filter once per frame on the frame's EMG sample
  /// (CEINMS's offline and calibration path, ceinms.md §1: closest to its outputs of the stepping
  /// rules tried, docs/validation.md) instead of on every EMG sample.
  bool framePacedActivation = true;
  /// Start the filter at rest at the first frame's excitation (u = e, as the EMG-assisted solver
  /// starts its first frame, solve/emg_assisted.h) instead of from zero (CEINMS).
  bool steadyStart = false;
  /// CEINMS's online fibre velocity (the derivative at the newest point of the FMM spline through
  /// the last 15 fibre lengths, causal) instead of the offline one (the whole trial's spline).
  bool onlineVelocity = false;
  /// Per muscle (calibration order), or empty: the seed's muscle in place of CEINMS's stiff-tendon
  /// fibre force (muscle/rigid_tendon.h, seedMuscleForce: F = a·Fmax·fL·fV·cos α with these
  /// Millard curves of the model's muscle, the MTU speed the derivative of CEINMS's offline spline
  /// through the lmt trace; no passive force, no damping), so a calibration for a
  /// `muscle_model="seed"` variant fits the muscle that variant runs.
  std::vector<muscle::MillardCurves> seedCurves;

  long frames() const { return static_cast<long>(frameTime.size()); }
  long samples() const { return static_cast<long>(excitation.rows()); }
};

/// The parameters one MTU's open-loop simulation depends on.
struct OpenLoopMtuParameters {
  CeinmsMtuParameters mtu;  ///< strengthCoefficient is ignored here (forces are per unit s)
  double c1 = -0.5, c2 = -0.5, shapeFactor = -1;
};

/// Buffers for one simulation (sized by reserve() for the longest trial).
struct OpenLoopWorkspace {
  std::vector<double> b, c, d, fibreLength, velocity;
  void reserve(long frames);
};

/// Results of one MTU over a trial, written into the caller's arrays of trial.frames() values.
struct OpenLoopMtuOutput {
  double* activation = nullptr;   ///< may be null
  double* fibreLength = nullptr;  ///< may be null
  double* fibreVelocity = nullptr;  ///< [m/s], may be null
  double* unitForce = nullptr;    ///< F/s [N], required
};

/// Simulates MTU `muscle` of `trial` with parameters `p`; returns its penalty summed over frames.
/// With trial.seedCurves the force is the seed's muscle's (no passive force; p.mtu's damping and
/// percentageChange unused), with CEINMS's fibre-length penalty on its rigid-tendon fibre.
/// Throws InputError when C1, C2 are outside (−1, 1) (the filter would be unstable).
double simulateOpenLoopMtu(const CeinmsCurves& curves, const OpenLoopMtuParameters& p, const OpenLoopTrial& trial,
                           long muscle, OpenLoopWorkspace& ws, const OpenLoopMtuOutput& out);

/// CEINMS's fibre velocities of a fibre-length trace lm at times t (n values, into v): offline, the
/// derivative of the FMM spline through the whole trace at each point; online, at each point the
/// derivative at that point of the spline through it and the (up to) 14 points before it.
/// `ws` holds the spline's coefficients (reserve(n)). No allocation.
void ceinmsFibreVelocities(const double* t, const double* lm, long n, bool online, OpenLoopWorkspace& ws, double* v);

/// The fibre-length penalty of one frame: 100·(l̃ − 1)² when |l̃ − 1| > 0.5 (l̃ = lm/l0), else 0.
inline double fibreLengthPenalty(double normFibreLength) {
  const double e = normFibreLength - 1;
  return (e > 0.5 || e < -0.5) ? 100 * e * e : 0.0;
}

}  // namespace myoknee::muscle
