// Muscle–tendon calibration (CEINMS's CEINMScalibrate, ../shared/specs/ceinms.md §5; the seed's
// Eq. 1 with the knee contact-force terms): simulated annealing over per-MTU parameters of the
// open-loop model (muscle/open_loop.h) to match the inverse-dynamics moments.
//
// Parameters (CalibrationParameter, one coordinate of the SA vector each): c1, c2, shapeFactor,
// optimalFibreLength, tendonSlackLength, strengthCoefficient; each applies to a set of MTUs
// (CEINMS's global = all MTUs of the step's DoFs, single = one coordinate per MTU, muscleGroups =
// one per group); absolute ranges or relativeToSubjectValue (the coordinate is a factor of each
// MTU's starting value).
//
// Objective (CalibrationObjective), for trials t, DoFs k, frames f (N_t of them):
//   ceinms: Σ_t Σ_k [ Σ_f (τ_ID − τ)² / var_t,k(τ_ID) + P_t ] / N_t   (MinTorqueError; P_t = the
//           fibre-length penalty summed over frames and MTUs, added once per DoF as CEINMS does)
//   seed:   (1/T) Σ_t [ (1/K) Σ_k (1/N_t) Σ_f (τ_ID − τ)² + φ·max_f F_med + ϕ·max_f F_lat ]  (Eq. 1)
// The contact terms (either form, when a trial has a ContactForceMap) use the medial and lateral
// tibiofemoral forces as a per-frame linear map of the MTU forces, F = offset_f + Σ_i G_fi·F_i
// (the joint reaction is linear in the muscle forces at fixed kinematics).
//
// Caching: the objective keeps each MTU's per-unit-strength forces and penalty per trial with the
// parameters they were computed for; an evaluation re-simulates only the MTUs whose parameters
// (other than the strength coefficient, which only scales) differ, then re-sums the moments. The
// result does not depend on the cache (CalibrationObjective(…, caching = false) recomputes all).
// Trials run in parallel (TBB) within an evaluation, each with its own workspace; their parts are
// added in a fixed order afterwards, so the objective is bit for bit the same on any number of threads.
#pragma once

#include "myoknee/muscle/open_loop.h"
#include "myoknee/calibrate/simulated_annealing.h"

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace myoknee::calibrate {

enum class MtuParameterKind { c1, c2, shapeFactor, optimalFibreLength, tendonSlackLength, strengthCoefficient };

/// "c1", "c2", "shapeFactor", "optimalFibreLength", "tendonSlackLength", "strengthCoefficient".
const char* mtuParameterName(MtuParameterKind k);

/// One MTU's calibratable values (the open-loop parameters and its strength coefficient).
struct CalibratedMtu {
  std::string name;
  muscle::OpenLoopMtuParameters p;  ///< p.mtu.strengthCoefficient is the strength coefficient s
};

double getMtuParameter(const CalibratedMtu& m, MtuParameterKind k);
void setMtuParameter(CalibratedMtu& m, MtuParameterKind k, double v);

/// One coordinate of the SA vector.
struct CalibrationParameter {
  MtuParameterKind kind = MtuParameterKind::strengthCoefficient;
  std::vector<int> muscles;  ///< MTUs it sets (indices into the problem's muscles)
  bool relative = false;     ///< value = coordinate × the MTU's starting value (else the coordinate itself)
  double lower = 0, upper = 0;  ///< bounds of the coordinate
  std::string label;         ///< e.g. "c1 addbrev_r", "strengthCoefficient group 3 (gaslat_r gasmed_r)"
};

/// The medial and lateral tibiofemoral contact force of one trial as a linear map of its MTU forces.
struct ContactForceMap {
  Eigen::VectorXd medialOffset, lateralOffset;  ///< frames [N]
  Eigen::MatrixXd medialGain, lateralGain;      ///< frames × muscles [N/N]
};

enum class CalibrationObjectiveForm { ceinms, seed };

struct CalibrationProblem {
  muscle::CeinmsCurves curves;
  std::vector<CalibratedMtu> start;           ///< every MTU at its starting values
  std::vector<std::string> dofs;              ///< the calibrated DoFs (trials' idMoment / momentArm order)
  std::vector<muscle::OpenLoopTrial> trials;
  std::vector<ContactForceMap> contact;       ///< empty, or one per trial
  std::vector<CalibrationParameter> parameters;
  CalibrationObjectiveForm form = CalibrationObjectiveForm::ceinms;
  /// φ, ϕ [1/N] (seed Eq. 1, "set to 10^3 to scale the JCF to an order of magnitude comparable with
  /// joint moments"): 0.05 makes φ·(a 2000 N peak) ≈ 100, the size of the calibrated moment term
  /// (mean squared error, (N·m)²) on ps; docs/validation.md, "Calibration on an OpenSim model".
  double medialWeight = 0.05, lateralWeight = 0.05;
  /// A proximal term w·Σ_i ((x_i − c_i)/(upper_i − lower_i))² over the SA coordinates, added to the
  /// objective when `proximalCentre` is set (one value per parameter; empty: no term). The
  /// calibration loop with the 12-DoF knee centres it on the previous iteration's optimum: a
  /// coordinate the moments and contact peaks do not determine (a muscle that carries little force)
  /// then stays where it was instead of drifting across its range, and what moves is what the new
  /// kinematics ask for (a proximal-point iteration).
  Eigen::VectorXd proximalCentre;
  double proximalWeight = 0;
};

/// The proximal term of `problem` at SA coordinates x (0 without a centre).
double proximalTerm(const CalibrationProblem& problem, const Eigen::VectorXd& x);

/// The SA coordinates at the problem's starting values (relative parameters: 1) and the bounds.
Eigen::VectorXd startCoordinates(const CalibrationProblem& problem);

/// The MTUs with coordinates x applied to the starting values.
void applyCoordinates(const CalibrationProblem& problem, const Eigen::VectorXd& x, std::vector<CalibratedMtu>& mtus);

/// Everything one evaluation computed, for reports.
struct CalibrationTerms {
  double objective = 0;
  double torqueTerm = 0, penaltyTerm = 0, contactTerm = 0;
  double proximalTerm = 0;  ///< CalibrationProblem's proximal term (in `objective`; calibrate() fills it for `after`)
  std::vector<Eigen::VectorXd> rmse;  ///< per trial, per DoF [N·m]
  std::vector<double> peakMedial, peakLateral;  ///< per trial [N] (0 without a contact map)
};

class CalibrationObjective {
 public:
  /// Checks the problem (finite data, DoF variance > 0: InputError naming the trial and DoF).
  CalibrationObjective(const CalibrationProblem& problem, bool caching = true);
  /// The objective at coordinates x.
  double operator()(const Eigen::VectorXd& x);
  /// The objective and its parts at explicit MTU values (e.g. the subject's, outside the ranges).
  CalibrationTerms evaluate(const std::vector<CalibratedMtu>& mtus);
  long simulations() const { return simulations_; }  ///< MTU-trial simulations run so far
  /// Per trial, frames × DoFs: the model moments of the last evaluation.
  const std::vector<Eigen::MatrixXd>& moments() const { return moments_; }

 private:
  double compute(const std::vector<CalibratedMtu>& mtus, CalibrationTerms* terms);
  const CalibrationProblem& problem_;
  bool caching_;
  std::vector<CalibratedMtu> mtus_;
  std::vector<muscle::OpenLoopMtuParameters> cached_;   ///< per MTU: the parameters of the cached simulation
  std::vector<char> valid_;
  std::vector<Eigen::MatrixXd> unitForce_;      ///< per trial: frames × muscles (F/s)
  std::vector<Eigen::VectorXd> penalty_;        ///< per trial: per muscle
  std::vector<Eigen::MatrixXd> moments_;
  std::vector<Eigen::VectorXd> variance_;       ///< per trial, per DoF
  std::vector<std::vector<std::vector<int>>> dofMuscles_;  ///< per trial, per DoF: MTUs with a non-zero moment arm
  std::vector<muscle::OpenLoopWorkspace> ws_;           ///< per trial (trials run in parallel)
  std::vector<int> changed_;                    ///< MTUs an evaluation re-simulates
  Eigen::MatrixXd sse_;                         ///< trials × DoFs: squared moment error of the last evaluation
  std::vector<double> peakMedial_, peakLateral_;  ///< per trial: contact peaks of the last evaluation
  long simulations_ = 0;
};

struct CalibrationResult {
  SimulatedAnnealingResult sa;
  std::vector<CalibratedMtu> calibrated;
  CalibrationTerms before, after;  ///< at the starting values (as given) and at the result
  std::vector<std::pair<long, double>> history;  ///< (evaluations, best objective) after each SA stage
  std::vector<std::string> atBounds;             ///< labels of coordinates that ended within 0.1 % of the range from a bound
  double seconds = 0;                            ///< wall time of the SA
};

/// Progress after each temperature stage: (stage, evaluations, best objective).
using CalibrationProgress = std::function<void(int, long, double)>;

/// Runs the SA from the starting values (clamped into the ranges), or from SA coordinates `from`
/// (e.g. a previous calibration of the same parameters; clamped), and reports before/after (before:
/// at the starting values).
CalibrationResult calibrate(const CalibrationProblem& problem, const SimulatedAnnealingSettings& settings,
                            const CalibrationProgress& progress = {}, const Eigen::VectorXd* from = nullptr);

/// The calibration report as text (`title` first): objective before → after, evaluations and
/// time, the objective after each stage, moment RMSE per trial and DoF before/after, the medial and
/// lateral contact-force peaks per trial before/after (with a contact map), each parameter's value
/// before/after, and the coordinates that ended at a bound.
std::string calibrationReport(const std::string& title, const CalibrationProblem& problem, const CalibrationResult& r);

}  // namespace myoknee::calibrate
