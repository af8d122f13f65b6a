// The trial stage: what every per-frame solver needs from one trial, prepared once.
//
//   coordinates (.mot/.sto table, matched to the model by name here, once)
//     ─► frames: the rows OpenSim's tools solve in [start, end] (signal::outputTimesLikeOpenSim),
//        or the times the caller gives
//     ─► q, q̇, q̈ at the frames: OpenSim's padding, low-pass, resampling and quintic GCV splines
//   q, q̇, q̈ + external loads ─► inverse dynamics τ of every coordinate, and τ folded onto the free
//        coordinates (neither locked nor coupler-dependent): τ_i + Σ_d τ_d ∂q_d/∂q_i
//   q, q̇ ─► muscle paths: lengths, lengthening speeds, moment arms (couplers folded)
//   EMG excitations (table, matched to the muscles by name here, once) ─► ẽ_j(t − d) at the frames
//
// Static optimisation, EMG-assisted, joint reaction, the demo and the coming COMAK, calibration
// and study stages consume a Trial; none of them prepares its own or looks results up by name.
// Everything is indexed by CoordinateId and muscle index (model order).
#pragma once

#include "myoknee/mechanics/external_loads.h"
#include "myoknee/mechanics/inverse_dynamics.h"
#include "myoknee/muscle/path_trial.h"
#include "myoknee/table.h"

#include <Eigen/Core>

#include <limits>
#include <string>
#include <vector>

namespace myoknee::mechanics {

struct TrialSettings {
  /// Low-pass cut-off of the coordinates [Hz], OpenSim's filter; negative: none (OpenSim's tools'
  /// default; gait analyses use 6 Hz).
  double lowpassCutoff = 6;
  double startTime = -std::numeric_limits<double>::infinity();
  double endTime = std::numeric_limits<double>::infinity();
  /// Explicit frame times (within the coordinates' time range, or outside it by at most half a
  /// sample, as OpenSim's resampled rows can be); empty: OpenSim's rows in [start, end].
  std::vector<double> times;
  bool inverseDynamics = true;    ///< compute τ (needs the external loads, if any)
  InverseDynamicsOptions forces;  ///< which model forces inverse dynamics applies
  bool musclePaths = true;        ///< compute the muscle paths at the frames
  /// Electromechanical delay d [s] applied to the EMG (CEINMS's emDelay, a typical value).
  double electromechanicalDelay = 0.015;
};

struct Trial {
  std::vector<double> time;        ///< the frames [s]
  /// frames × model coordinates, SI: OpenSim's splines of the file's values, coupler-dependent
  /// coordinates included as the file gives them (as OpenSim's tools use them).
  Eigen::MatrixXd q, qdot, qddot;
  /// Inverse dynamics: frames × model coordinates [N·m or N] (empty when not computed).
  Eigen::MatrixXd generalizedForce;
  /// The free coordinates (model order), their row per model coordinate (−1: not free), and τ
  /// folded onto them: frames × free coordinates.
  std::vector<model::CoordinateId> freeCoordinates;
  std::vector<int> freeRow;
  Eigen::MatrixXd freeGeneralizedForce;
  /// Muscle lengths, speeds and moment arms at the frames (couplers folded; empty when not computed).
  muscle::MusclePathTrial paths;
  /// EMG: per model muscle whether it has a channel, and frames × muscles ẽ(t − d) (NaN without
  /// EMG); empty without an EMG table.
  std::vector<char> hasEmg;
  Eigen::MatrixXd emg;
  double electromechanicalDelay = 0;
  /// The external loads inverse dynamics applied (not owned; null without loads), for stages that
  /// re-evaluate them at other poses (joint reaction, COMAK).
  const ExternalLoadSet* loads = nullptr;
  std::vector<std::string> warnings;

  int frames() const { return static_cast<int>(time.size()); }
  /// Moment arms of the model's muscles about coordinate c at frame f (zero row for an unspanned c).
  double momentArm(int frame, model::CoordinateId c, int muscle) const;
};

/// Prepares the trial. `loads` may be null (no external loads) and is kept by pointer in the result;
/// `excitations` may be null (no EMG): otherwise time + one column per muscle with EMG (normalised,
/// 0..1, e.g. signal::calcExcitations). Throws InputError (naming the file and what was expected)
/// for a model coordinate without a column, a time range or explicit times outside the data or the
/// loads, an EMG column that names no model muscle, a NaN or value outside [0, 1] + 1e-9, or EMG not
/// covering the frames shifted by the delay (before its first sample, by at most the delay, the
/// first value is held, with a warning).
Trial prepareTrial(const model::Model& model, const Table& coordinates, const ExternalLoadSet* loads,
                   const Table* excitations, const TrialSettings& settings);

/// Fewest coordinate rows a trial takes: OpenSim's quintic GCV spline needs 6 points.
constexpr size_t kMinSplineRows = 6;
/// Throws InputError naming the coordinates file when it has fewer than kMinSplineRows rows
/// (prepareTrial calls it; so does any other user of the coordinate splines).
void requireSplineRows(const Table& coordinates);

/// Sets the trial's EMG (hasEmg, emg, electromechanicalDelay) from an excitation table, with the
/// checks and warnings of prepareTrial: for callers whose EMG is made after the trial (the demo).
void setTrialEmg(const model::Model& model, const Table& excitations, double electromechanicalDelay, Trial& trial);

/// Prescribed secondary coordinates that move with a driver coordinate (e.g. the 11 secondary
/// knee coordinates of a 12-DoF knee with knee_flex_r), for the solvers that track the driver's
/// moment without modelling the ligaments and contact (EMG-assisted, calibration). Each secondary
/// q_s is fitted over the frames by a least-squares cubic q_s(q_driver); its slope k_s = dq_s/dq
/// per frame folds it onto the driver by virtual work, as couplers are folded:
///   r_driver + Σ_s k_s·r_s (moment arms),  τ_driver + Σ_s k_s·τ_s (inverse dynamics),
/// so muscles that act through a secondary body (the vasti on the patella) count.
struct SecondaryFold {
  model::CoordinateId driver;
  std::vector<model::CoordinateId> secondary;
  Eigen::MatrixXd slope;       ///< frames × secondary: k_s
  std::vector<double> fitRms;  ///< per secondary: RMS of its cubic fit [rad or m]
};

/// The fold of `secondary` onto `driver` over the trial's frames. Throws InputError (`where` names
/// the setting) for a name that is not a coordinate of the model, or a driver listed as secondary.
SecondaryFold fitSecondaryFold(const model::Model& model, const Trial& trial, const std::vector<std::string>& secondary,
                               const std::string& driver, const std::string& where);

/// The driver's inverse-dynamics generalized force with the fold: frames (needs inverse dynamics;
/// the driver must be free).
Eigen::VectorXd foldedGeneralizedForce(const Trial& trial, const SecondaryFold& fold);

/// The moment arms about the driver with the fold: frames × model muscles (needs the paths).
Eigen::MatrixXd foldedMomentArm(const Trial& trial, const SecondaryFold& fold);

/// The rows of `trial.generalizedForce` as OpenSim's InverseDynamicsTool writes them: version=1
/// table "Inverse Dynamics Generalized Forces", one column per coordinate named by
/// io::generalizedForceLabel.
Table inverseDynamicsTable(const model::Model& model, const Trial& trial);

}  // namespace myoknee::mechanics
