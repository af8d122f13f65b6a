// Concurrent optimisation of muscle activity and knee kinematics (COMAK; Smith et al. 2016,
// OpenSim JAM; ../shared/specs/comak-jam.md §1; the seed paper's Eq. 2a–2d), per frame of a
// prepared trial (mechanics/trial.h).
//
// Coordinates are prescribed (their motion is given, their generalized force is free), primary
// (e.g. hip_flex/add/rot_r, knee_flex_r, ankle_flex_r: the model's forces must produce their
// measured accelerations) or secondary (the 11 knee_*/pf_* of knee_r and pf_r: unknown, at zero
// acceleration, speed q̇ = (q − q_previous frame)/Δt). Unknowns per frame: muscle activations a,
// reserve controls c (CoordinateActuators on primary and secondary coordinates) and the secondary
// coordinates q_s. With every acceleration given (prescribed and primary from the trial, 0 for the
// secondary), the equations of motion on the primary and secondary rows read
//
//     R(a, c, q_s) = Σ_m r_m(q_s) F_m a_m + Σ_k o_k c_k + Q_passive(q_s, q̇_s) − τ_inertial(q_s) = 0
//
// (Q_passive: ligaments, articular contact, springs, gravity, external loads; τ_inertial = M q̈ + C;
// mechanics/equilibrium_residual.h computes R and ∂R/∂q_s), i.e. the accelerations COMAK imposes.
// The cost (seed Eq. 2c, JAM's volume and weights):
//
//     J = Σ_m W_m V̂_m (a_m − d_m)² + β Σ_{m with EMG} (a_m − e_m)² + ω Σ_k c_k² + γ U_contact(q_s)
//
// V̂ = Fmax·l0 / max over the muscles; W_m, d_m, bounds per muscle (time functions, COMAK's
// COMAKCostFunctionParameter); e_m the trial's EMG (β = 0: the static-optimisation variant).
// F_m per activation: Fmax (JAM's overrideActuation) or the rigid-tendon active force
// Fmax·fL·fV·cos α (the seed's variant; its passive force optional, a constant term).
//
// Each frame is solved by sequential quadratic programming: at the iterate, R is linearised in
// Δq_s = q_s − q_s,k with ∂R/∂q_s from the analytic contact stiffness and forward differences of
// the rest (speeds moved by 1/Δt: damping included); the muscle and reserve columns are exact
// (R is linear in a and c). The QP (solve/qp.h, warm-started)
//
//     min ½ zᵀ H z + gᵀ z,  z = (a, c, Δq_s)
//     s.t. A_m a + O c + ∂R/∂q_s Δq_s = A_m a_k − r_k,   bounds on a, c and |Δq_s| ≤ max_change
//
// has H = diag(2 W V̂ + 2β[EMG], 2ω, 2μ) (μ, a small proximal weight on Δq_s, keeps H positive
// definite where U is linearised) and g = (−2 W V̂ d − 2β e, 0, γ ∂U/∂q_s). The step is taken with
// a backtracking line search on the ℓ1 merit J + ρ Σ|R| (ρ above the QP's multipliers), which
// converges where COMAK's full steps cycle; a frame that has not converged is solved again from
// the same start with another proximal weight μ (retryProximalFactors). A frame has converged when the acceleration error
// ü_error = M_ff⁻¹ R (f: primary and secondary; the accelerations COMAK checks) is below
// udotTolerance on every row and the last step moved no secondary coordinate by more than
// stepTolerance. Every frame is reported (status, iterations, worst errors); nothing unconverged
// is passed off as converged.
//
// With activation dynamics (ComakActivationDynamics::enabled) the muscle unknowns are excitations
// u, and the activation that produces force at the frame is CEINMS's (muscle/activation.h): the
// Lloyd–Besier filter stepped once from the previous frames' neural activations,
// n = α·u + h, h = −β1·n(t−1) − β2·n(t−2), then the exponential shape a = (e^{A·n} − 1)/(e^{A} − 1).
// n is linear in u; the shape is linearised at each SQP iterate, so the muscle columns of the QP
// become r_m·F_m·da/du. The cost, the bounds, the desired values and the EMG tracking then apply to
// u (the seed's Eq. 2c is on excitations). The first frame starts the filter at rest (n = u, as
// the EMG-assisted solution does); each frame's solution becomes the next frame's history. The
// filter is per sample, so C1 and C2 are tied to the frame interval (0.01 s on dm-bouncy).
#pragma once

#include "myoknee/mechanics/equilibrium_residual.h"
#include "myoknee/mechanics/knee_equilibrium.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/model/function.h"
#include "myoknee/model/ids.h"
#include "myoknee/model/knee_side.h"
#include "myoknee/solve/qp.h"
#include "myoknee/solve/solve_status.h"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace myoknee::solve {

/// Muscle force per unit activation.
enum class ComakMuscleForce {
  MaxIsometric,  ///< F = a·Fmax (OpenSim JAM)
  RigidTendon,   ///< F = a·Fmax·fL·fV·cos α, rigid tendon (the seed's "muscle physiology"); passive force optional
};

/// Per-muscle cost and bounds (COMAKCostFunctionParameter), functions of time; null: the defaults.
struct ComakMuscleParameters {
  std::string muscle;
  std::shared_ptr<const model::Function1D> weight, desiredActivation, lowerBound, upperBound;
};

struct ComakSecondaryCoordinate {
  std::string name;
  double maxChange = 0.05;  ///< trust region of Δq per iteration [rad or m] (COMAK's max_change)
};

/// One muscle's activation dynamics, replacing the common values (e.g. a calibrated subject's).
struct ComakMuscleActivation {
  std::string muscle;
  double c1 = -0.5, c2 = -0.5, shapeFactor = -1;
};

/// Activation dynamics between the excitations (the unknowns) and the activations (the force).
struct ComakActivationDynamics {
  bool enabled = false;
  double c1 = -0.5, c2 = -0.5;  ///< filter coefficients, −1 < C1, C2 < 1 (CEINMS's initial guess)
  double shapeFactor = -1;      ///< A of the exponential shape (CEINMS range (−3, 0)); 0: a = n
  std::vector<ComakMuscleActivation> muscles;  ///< per-muscle values by name (the others: the common ones)
};

struct ComakSettings {
  /// The knee whose names the defaults take (none: the model's 12-DoF knee, model/knee_side.h).
  std::optional<model::KneeSide> side;
  std::vector<std::string> primary;                  ///< names; empty: hip_flex/add/rot, knee_flex, ankle_flex of `side`
  std::vector<ComakSecondaryCoordinate> secondary;   ///< empty: the knee_<s> / pf_<s> coordinates but knee_flex_<s>, COMAK's max_change
  ComakMuscleForce muscleForce = ComakMuscleForce::MaxIsometric;
  bool passiveMuscleForce = false;                   ///< RigidTendon only: add Fmax·fPE·cos α
  std::vector<ComakMuscleParameters> muscleParameters;
  double defaultLowerBound = 0.01, defaultUpperBound = 1.0;  ///< activation bounds (COMAK's defaults)
  bool volumeWeighted = true;      ///< V̂ = Fmax·l0 / max (JAM); false: V̂ = 1
  double reserveWeight = 1000;     ///< ω (non_muscle_actuator_weight)
  double reserveBound = 1000;      ///< |c| ≤ this, within each actuator's own controls
  double contactEnergyWeight = 0;  ///< γ (contact_energy_weight)
  double emgWeight = 0;            ///< β; > 0 tracks the trial's EMG (EMG-assisted COMAK)
  double proximalWeight = 1;       ///< μ of ½·2μ·Δq² [1/rad², 1/m²]
  /// A frame that has not converged is solved again from the same start with μ multiplied by each
  /// factor in turn, until an attempt converges. μ weighs the step, not the solution (Δq_s → 0 at
  /// convergence), so each attempt solves the same problem along another path; where all fail, the
  /// attempt with the smallest ü error is kept and reported. Empty: one attempt.
  std::vector<double> retryProximalFactors{10, 0.1};
  int maxIterations = 25;
  double udotTolerance = 1.0;      ///< [rad/s² or m/s²] (COMAK's udot_tolerance)
  double stepTolerance = 1e-4;     ///< [rad or m] largest secondary change of the last step at convergence
  bool lineSearch = true;          ///< false: full steps, as COMAK takes them
  int maxBacktracks = 10;
  double initialActivation = 0.02;  ///< first frame's start (COMAK); an excitation with activation dynamics
  ComakActivationDynamics activationDynamics;
  /// Settle the secondary coordinates at the first frame (static equilibrium with muscle forces
  /// settleActivation·Fmax, no external loads, speeds zero), as COMAK's settle simulation.
  bool settle = true;
  double settleActivation = 0.02;
  double fdStep = 1e-6;            ///< finite-difference step of ∂R/∂q_s [rad or m]
  /// Which model forces take part (contact, ligaments, …). Contact rays are cast afresh at every
  /// evaluation (no temporal coherence): a cached hit is accepted even where a nearer surface
  /// exists (the femoral component's edges), which makes the residual depend on the path taken and
  /// defeats the line search; the BVH query costs little more.
  mechanics::ResidualOptions forces = [] {
    mechanics::ResidualOptions o;
    o.temporalCoherence = false;
    return o;
  }();
};

struct ComakFrameReport {
  double time = 0;
  SolveStatus status = SolveStatus::IterationLimit;
  int iterations = 0;                ///< SQP iterations, over every attempt
  double maxPrimaryUdotError = 0;    ///< [rad/s² or m/s²] at the end
  double maxSecondaryUdotError = 0;  ///< [rad/s² or m/s²]
  double maxResidualForce = 0, maxResidualMoment = 0;  ///< |R| on translational [N] / rotational [N·m] rows
  double lastStep = 0;               ///< max |Δq_s| of the last step
  int worstRow = -1;                 ///< index into ComakResult::rows of the largest ü error
  int residualEvaluations = 0, jacobianEvaluations = 0, qpIterations = 0;  ///< over every attempt
  int attempts = 1;                  ///< 1 + the retries made (ComakSettings::retryProximalFactors)
  double objective = 0;
  bool converged() const { return status == SolveStatus::Converged; }
};

struct ComakResult {
  std::vector<model::CoordinateId> primary, secondary, rows;  ///< rows: primary then secondary
  std::vector<model::MuscleId> muscles;     ///< optimised muscles
  std::vector<model::ActuatorId> reserves;  ///< optimised CoordinateActuators
  std::vector<double> time;
  Eigen::MatrixXd q, qdot;     ///< frames × model coordinates: the trial's, secondary replaced by the solution
  Eigen::MatrixXd activation;  ///< frames × (muscles, reserves): a, then c
  Eigen::MatrixXd force;       ///< frames × (muscles, reserves): tension [N], o·c [N·m or N]
  Eigen::MatrixXd excitation;  ///< frames × muscles: u, with activation dynamics (else empty)
  std::vector<ComakFrameReport> frames;
  mechanics::EquilibriumReport settle;  ///< the settle at the first frame (when asked)
  std::vector<std::string> warnings;
  int unconverged() const;
};

/// Observer called after each frame (progress on long runs).
using ComakProgress = std::function<void(const ComakFrameReport&, int frame, int frames)>;

/// Runs COMAK over every frame of `trial` (its q, q̇, q̈; inverse dynamics and paths are not needed).
/// Throws InputError for unknown or misclassified coordinates (a secondary or primary coordinate that
/// is locked, coupler-dependent or listed twice), a muscle parameter naming no muscle, a model
/// without the default secondary coordinates when none are given, EMG weight without EMG, or
/// activation filter coefficients outside (−1, 1), or a per-muscle activation naming no optimised muscle.
ComakResult solveComak(const model::Model& model, const mechanics::Trial& trial, const ComakSettings& settings,
                       const ComakProgress& progress = {});

/// The coordinates COMAK solves for when none are given: those of knee_<s> and pf_<s> but
/// knee_flex_<s> that `model` has, on `side` (none: the model's 12-DoF knee; names; empty for a
/// model without a 12-DoF knee).
std::vector<std::string> comakDefaultSecondary(const model::Model& model, std::optional<model::KneeSide> side = std::nullopt);

// The output tables (_convergence, _activation, _force, _values): solve/comak_tables.h.

}  // namespace myoknee::solve
