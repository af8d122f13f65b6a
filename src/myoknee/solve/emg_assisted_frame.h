// One frame of CEINMS's EMG-assisted neural solution (../shared/specs/ceinms.md §6; Pizzolato et
// al. 2015 J Biomech 48:3929–3936; Sartori et al. 2014 for the hybrid mode):
//
//   excitations e_j (dimensionless, [0, 1]) at the frame
//     → neural activation u_j = α_f·e_j − β1·u_j(t−1) − β2·u_j(t−2)   (Lloyd & Besier 2003,
//       muscle/activation.h; the history comes from the frames already accepted)
//     → muscle activation a_j = (e^{A·u} − 1)/(e^{A} − 1)             (exponential shape)
//     → MTU force F_j(a_j) [N] of the CEINMS muscle with an equilibrium-elastic tendon and
//       passive fibre force (muscle/ceinms_muscle.h), fibre velocity by the backward difference
//       (lm − lm(t−1))/dt of the accepted fibre lengths; or of the seed's muscle, rigid tendon
//       without passive force, F_j = a_j·Fmax·fL·fV·cos α (EmgAssistedMuscleForce::RigidTendon);
//       without activation dynamics a_j = e_j
//     → joint moments τ_k = Σ_j r_kj·F_j [N·m]
//   objective f(e) = α·Σ_k (τ_ID,k − τ_k)² + β·Σ_j e_j² + γ·Σ_{tracked j} |e_j − ẽ_j|
//
// ẽ_j is the (delayed) EMG excitation of muscle j. Each F_j depends on e_j alone, so ∂τ/∂e is
// R·diag(dF_j/de_j). The gradient solver (EmgAssistedFrameSolver) is an SQP: the forces are
// linearised in e (Gauss–Newton) plus the diagonal second-order term of the torque error (Newton,
// clipped so the Hessian stays ≥ β·I); the resulting convex local model, a low-rank coupling (the
// DoFs) plus separable terms with the |·| kinks, is solved through its dual in the DoFs'
// multipliers (solve/low_rank_box_qp.h), or, where that does not converge, as the dense QP with
// the |·| terms split into positive and negative parts (e − ẽ = p − n, p, n ≥ 0; solve::QPSolver);
// a backtracking line search on the true f makes every accepted step decrease f. Nothing here
// allocates after construction.
#pragma once

#include "myoknee/muscle/activation.h"
#include "myoknee/muscle/ceinms_muscle.h"
#include "myoknee/solve/low_rank_box_qp.h"
#include "myoknee/solve/qp.h"
#include "myoknee/solve/solve_status.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace myoknee::solve {

/// Weights of the objective. Defaults: the EMG-assisted values of the CEINMS 0.21 tutorial
/// (α = 1 per (N·m)², β = 5, γ = 10; ceinms.md §6), torque errors not normalised, as CEINMS.
struct EmgAssistedWeights {
  double alpha = 1, beta = 5, gamma = 10;
};

/// One muscle of the neural solution: its CEINMS parameters and activation dynamics.
struct EmgAssistedMuscle {
  std::string name;
  muscle::CeinmsMtuParameters mtu;
  muscle::ActivationFilter filter;
  double shapeFactor = -1;  ///< A of the exponential shape
};

/// The muscle–tendon model that turns activations into MTU forces.
enum class EmgAssistedMuscleForce {
  /// CEINMS's (muscle/ceinms_muscle.h): equilibrium-elastic tendon (or stiff, `stiffTendon`),
  /// passive fibre force, damping, activation-dependent optimal fibre length, CEINMS's curves.
  Ceinms,
  /// The seed's (muscle/rigid_tendon.h, seedMuscleForce): rigid tendon, Millard's active
  /// force–length and force–velocity, no parallel elastic element:
  /// F = a·Fmax·fL·fV·cos α = a·forcePerActivation, the factor given per frame by the caller.
  RigidTendon,
};

/// What a frame needs, filled by the caller (sizes fixed at construction).
struct EmgAssistedFrameInput {
  EmgAssistedFrameInput(int muscles, int dofs);
  Eigen::VectorXd tauId;       ///< dofs: inverse-dynamics moments to reproduce [N·m or N]
  Eigen::MatrixXd momentArm;   ///< dofs × muscles [m]
  Eigen::VectorXd lmt;         ///< muscles: MTU lengths [m]
  Eigen::VectorXd emg;         ///< muscles: target excitation ẽ (NaN: no EMG)
  std::vector<char> free;      ///< muscles whose excitation is optimised (others fixed at `fixed`)
  Eigen::VectorXd fixed;       ///< muscles: excitation of the non-free ones
  std::vector<char> tracked;   ///< muscles whose |e − ẽ| is penalised (γ term)
  // History: accepted states of the previous frames.
  std::vector<muscle::NeuralState> neural;
  Eigen::VectorXd previousFibreLength;  ///< [m]
  double dt = 0;               ///< time since the previous frame [s]; ≤ 0: none (zero fibre velocity)
  bool steadyStart = false;    ///< first frame: u = e (the filter at rest at this excitation)
  /// CEINMS's stiff tendon (<stiff/>): lm = √((l0·sin φ0)² + (lmt − lts)²), the MTU force is the
  /// fibre force at the given `fibreVelocity` (with a stiff tendon neither depends on e). Otherwise
  /// the equilibrium-elastic tendon with the backward-difference velocity.
  bool stiffTendon = false;
  Eigen::VectorXd fibreVelocity;  ///< muscles [m/s]: the stiff (or rigid) tendon's fibre velocity
  /// RigidTendon: F_j = a_j·forcePerActivation[j] [N], with the fibre length `rigidFibreLength` [m]
  /// and velocity `fibreVelocity` of the frame (none depends on e).
  EmgAssistedMuscleForce muscleForce = EmgAssistedMuscleForce::Ceinms;
  Eigen::VectorXd forcePerActivation, rigidFibreLength;
  /// false: no activation dynamics, a = e (no filter, no shape; the seed's Fig. S16 comparison).
  bool activationDynamics = true;
};

/// Per-muscle result of one evaluation.
struct EmgAssistedMuscleState {
  double excitation = 0, neural = 0, activation = 0, fibreLength = 0, force = 0;
  double fibreVelocity = 0;  ///< [m/s] the velocity the force used
  bool bracketed = true;  ///< false: no elastic equilibrium, stiff-tendon length used
};

/// u, a, fibre length and MTU force of muscle j at excitation e (no state change).
EmgAssistedMuscleState calcEmgAssistedMuscle(const muscle::CeinmsCurves& curves, const EmgAssistedMuscle& m,
                                             const EmgAssistedFrameInput& in, int j, double e);

/// Evaluation of the objective with its parts.
struct EmgAssistedEvaluation {
  explicit EmgAssistedEvaluation(int muscles = 0, int dofs = 0);
  std::vector<EmgAssistedMuscleState> muscle;
  Eigen::VectorXd force;   ///< muscles [N]
  Eigen::VectorXd tau;     ///< dofs [N·m]
  double objective = 0, torqueTerm = 0, excitationTerm = 0, trackingTerm = 0;
};

/// f(e) for the full excitation vector e (muscles); fills `out`. No allocation.
double calcEmgAssistedObjective(const muscle::CeinmsCurves& curves, const std::vector<EmgAssistedMuscle>& muscles,
                                const EmgAssistedFrameInput& in, const EmgAssistedWeights& w, const Eigen::VectorXd& e,
                                EmgAssistedEvaluation& out);


struct EmgAssistedSolverSettings {
  int maxIterations = 100;        ///< Gauss–Newton iterations per frame
  double stepTolerance = 1e-7;    ///< converged when max |Δe| of a full step falls below this
  double objectiveTolerance = 1e-10;  ///< … or the relative decrease of f (or the model's predicted one) does
  double forceStep = 1e-4;        ///< finite-difference step of dF/de and d²F/de²
  double splitRegularisation = 1e-6;  ///< Hessian entry of the p, n parts (the QP needs H > 0) [× γ]
};

struct EmgAssistedFrameReport {
  SolveStatus status = SolveStatus::IterationLimit;
  int iterations = 0;
  double objective = 0;
  double torqueRms = 0, maxTorqueError = 0;  ///< of τ_ID − τ at the solution
  int unbracketed = 0;  ///< muscles without elastic equilibrium (stiff-tendon fallback)
  double predictedDecrease = 0;  ///< of the last local model (≈ 0 at a first-order point)
  int denseQpSolves = 0;  ///< iterations whose local model the dual solver left to the dense QP
};

/// Workspace of the gradient solver for a fixed set of muscles and dofs.
class EmgAssistedFrameSolver {
 public:
  EmgAssistedFrameSolver(const muscle::CeinmsCurves& curves, const std::vector<EmgAssistedMuscle>& muscles, int dofs,
                         int freeCount, int trackedCount);
  /// Minimises f from the start `e` (muscles; clamped to [0, 1]) and leaves the solution in `e`
  /// and its evaluation in evaluation(). The free/tracked counts of `in` must equal those given
  /// at construction (asserted).
  EmgAssistedFrameReport solve(const EmgAssistedFrameInput& in, const EmgAssistedWeights& w,
                               const EmgAssistedSolverSettings& s, Eigen::VectorXd& e);
  const EmgAssistedEvaluation& evaluation() const { return best_; }
  const muscle::CeinmsCurves& curves() const { return curves_; }
  const std::vector<EmgAssistedMuscle>& muscles() const { return muscles_; }

 private:
  /// The steps of solve(), each on the members below (no allocation).
  void layOut(const EmgAssistedFrameInput& in);  ///< freeIndex_, trackedSlot_, the QP's split rows
  /// The local model at e: slope_, curvature_ (the Newton correction), M_ and c_; `retry` takes
  /// one-sided differences in the direction of the failed step held in candidate_.
  void linearise(const EmgAssistedFrameInput& in, const EmgAssistedWeights& w, const EmgAssistedSolverSettings& s,
                 const Eigen::VectorXd& e, bool retry);
  /// Minimises the local model into xq_ (dual low-rank solver, the dense QP when that fails);
  /// its minimum less the correction's constant in `modelValue`; false when the dense QP fails.
  bool solveLocalModel(const EmgAssistedFrameInput& in, const EmgAssistedWeights& w, const EmgAssistedSolverSettings& s,
                       const Eigen::VectorXd& e, EmgAssistedFrameReport& rep, double& modelValue);
  enum class StepOutcome { Decreased, Converged, NoDecrease };
  /// Backtracking on the true objective along the step to xq_: accepts into e, best_ and fx.
  StepOutcome lineSearch(const EmgAssistedFrameInput& in, const EmgAssistedWeights& w, const EmgAssistedSolverSettings& s,
                         Eigen::VectorXd& e, double& fx, double& stepMax);

  const muscle::CeinmsCurves& curves_;
  const std::vector<EmgAssistedMuscle>& muscles_;
  int nm_, nd_, nf_, nt_;
  std::vector<int> freeIndex_, trackedSlot_;
  QPProblem qp_;
  QPSolver solver_;
  EmgAssistedEvaluation best_, trial_;
  Eigen::VectorXd slope_, curvature_, candidate_, c_;
  Eigen::MatrixXd M_;
  Eigen::VectorXd xq_;  ///< the local model's minimiser (free muscles)
  LowRankBoxQPProblem lr_;
  LowRankBoxQP lrSolver_;
};

}  // namespace myoknee::solve
