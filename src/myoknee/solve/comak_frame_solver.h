// Internal to solve/comak*: one COMAK frame by sequential quadratic programming (the scheme
// solve/comak.h states): evaluation of the residual R at an iterate, the QP of its linearisation,
// the backtracking line search on the ℓ1 merit with a second-order correction, the acceleration
// errors that decide convergence, and the activation dynamics carried from frame to frame.
#pragma once

#include "myoknee/mechanics/equilibrium_residual.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/model/data.h"
#include "myoknee/model/model.h"
#include "myoknee/muscle/activation.h"
#include "myoknee/solve/comak.h"
#include "myoknee/solve/comak_problem.h"
#include "myoknee/solve/psd_projection.h"
#include "myoknee/solve/qp.h"

#include <Eigen/Core>
#include <Eigen/LU>

#include <vector>

namespace myoknee::solve::detail {

/// One frame's optimisation (buffers sized once; a frame allocates nothing). Variables
/// z = (a, c, Δq_s), Δq_s relative to the iterate xBase. Keeps references to `model`, `problem`
/// and `settings`, which must outlive it.
class ComakFrameSolver {
 public:
  ComakFrameSolver(const model::Model& model, const ComakProblem& problem, const ComakSettings& settings);

  /// Solves frame `f`: data.q, data.qdot, data.qddot hold the trial's row on entry. x: the secondary
  /// coordinates (in: start; out: solution); xPrevious: those of the previous frame (their speed
  /// is (x − xPrevious)/Δt); act: activations and controls (in: warm start; out: solution).
  ComakFrameReport solve(model::Data& data, const mechanics::Trial& trial, int f, double dt, const Eigen::VectorXd& xPrevious,
                         Eigen::VectorXd& x, Eigen::VectorXd& act);
  /// Ends frame `f` at its solution (x, act) after the last solve: with `reevaluate` (the solution
  /// kept is not the last solve's), the forces per activation are evaluated at it again; the
  /// activations are set and, with dynamics, the neural activations become the filter's history.
  void finishFrame(model::Data& data, int f, const Eigen::VectorXd& x, const Eigen::VectorXd& act, bool reevaluate);
  /// μ of the next solves (ComakSettings::proximalWeight, times a retry's factor).
  void setProximalWeight(double mu) { proximal_ = mu; }

  /// Per optimised muscle at the last evaluation: force per unit activation and passive force [N].
  const Eigen::VectorXd& perActivation() const { return perActivation_; }
  const Eigen::VectorXd& passive() const { return passive_; }
  /// Per optimised muscle: the activation of the last frame's solution (its excitation through the
  /// activation dynamics, or the unknown itself without them).
  const Eigen::VectorXd& activation() const { return activation_; }

 private:
  // The frame's set-up: its cost and bounds at the frame's time, the warm start clamped to them,
  // the activation filter's step.
  void startFrame(const mechanics::Trial& trial, int f, double dt, const Eigen::VectorXd& xPrevious, Eigen::VectorXd& act,
                  ComakFrameReport& rep);
  void setFrameCost(const mechanics::Trial& trial, int f);
  /// Activation of optimised muscle j for excitation u at this frame, and da/du (dynamics only).
  double activationOf(int j, double u) const {
    return muscle::exponentialActivation(gain_[j] * u + history_[j], p_.shapeFactor[j]);
  }
  double activationSlope(int j, double u) const {
    return gain_[j] * muscle::exponentialActivationSlope(gain_[j] * u + history_[j], p_.shapeFactor[j]);
  }
  // One SQP iteration's parts: the linearisation and its QP (step_ and rho_; false: the QP failed),
  // the line search along step_ (false: no step accepted), the accepted point as the new iterate.
  bool solveStepQP(model::Data& data, ComakFrameReport& rep);
  bool lineSearch(model::Data& data, ComakFrameReport& rep);
  bool secondOrderCorrection(model::Data& data, double merit0, double slope, ComakFrameReport& rep);
  void acceptTrialPoint();
  // The pieces they use.
  void evaluate(model::Data& data, const Eigen::VectorXd& z, Eigen::VectorXd& r, Eigen::VectorXd& R, double& energy,
                ComakFrameReport& rep);
  void calcMuscleColumns(model::Data& data);
  void buildQP(const Eigen::Ref<const Eigen::VectorXd>& act);
  double cost(const Eigen::VectorXd& z) const;
  /// The ℓ1 merit J + γU + ρ‖R‖₁ of the point z with residual R and contact energy U.
  double merit(const Eigen::VectorXd& z, const Eigen::VectorXd& R, double U) const;
  void calcUdotError(model::Data& data, const Eigen::VectorXd& R, ComakFrameReport& rep);

  const model::Model& model_;
  const ComakProblem& p_;
  const ComakSettings& s_;
  mechanics::ResidualWorkspace ws_;
  mechanics::EquilibriumLoads loads_;
  mechanics::ResidualOptions options_;
  const mechanics::Trial* trial_ = nullptr;
  int frame_ = 0;
  double dt_ = 0.01;
  const Eigen::VectorXd* xPrevious_ = nullptr;
  double proximal_ = 1;
  // The frame's iterate: ρ of the merit (raised above the QP's multipliers), the contact energy at
  // the iterate and at the trial point.
  double rho_ = 0, energy_ = 0, energyTrial_ = 0;
  QPSolver qp_;
  QPProblem qp_p_;
  Eigen::VectorXd r_, R_, rTrial_, RTrial_, udot_, armAll_, perActivation_, passive_, z_, zTrial_, step_, xBase_, xEval_;
  Eigen::VectorXd lower_, upper_, weight_, desired_, emg_;
  Eigen::MatrixXd J_, Am_, Mff_, hessQ_;
  // Activation dynamics (each muscle's filter and shape in the problem): each muscle's state
  // (previous frames' n and u), this frame's history term h and gain (α, or 1 at the first frame:
  // the filter at rest).
  bool dynamics_ = false;
  std::vector<muscle::NeuralState> neural_;
  Eigen::VectorXd history_, activation_, gain_;
  PsdProjection psd_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
};

}  // namespace myoknee::solve::detail
