#include "myoknee/solve/comak_frame_solver.h"

#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/tree_dynamics.h"
#include "myoknee/muscle/path.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace myoknee::solve::detail {

namespace {

double valueAt(const std::shared_ptr<const model::Function1D>& f, double t, double fallback) {
  return f ? f->calc(t, 0) : fallback;
}

}  // namespace

ComakFrameSolver::ComakFrameSolver(const model::Model& model, const ComakProblem& p, const ComakSettings& s)
    : model_(model), p_(p), s_(s), ws_(model, p.secondary, p.rows), qp_(p.variables(), static_cast<int>(p.rows.size())) {
  const Eigen::Index nrow = static_cast<Eigen::Index>(p.rows.size());
  const int n = p.variables();
  r_ = R_ = rTrial_ = RTrial_ = udot_ = Eigen::VectorXd::Zero(nrow);
  J_ = Eigen::MatrixXd::Zero(nrow, p.ns());
  Am_ = Eigen::MatrixXd::Zero(nrow, p.nm());
  armAll_ = Eigen::VectorXd::Zero(model.numCoordinates());
  perActivation_ = passive_ = Eigen::VectorXd::Zero(p.nm());
  qp_p_.H = Eigen::MatrixXd::Zero(n, n);
  qp_p_.g = Eigen::VectorXd::Zero(n);
  qp_p_.A = Eigen::MatrixXd::Zero(nrow, n);
  qp_p_.b = Eigen::VectorXd::Zero(nrow);
  qp_p_.lower = qp_p_.upper = Eigen::VectorXd::Zero(n);
  z_ = zTrial_ = step_ = Eigen::VectorXd::Zero(n);
  xBase_ = xEval_ = Eigen::VectorXd::Zero(p.ns());
  lower_ = upper_ = weight_ = desired_ = emg_ = Eigen::VectorXd::Zero(p.nm());
  dynamics_ = s.activationDynamics.enabled;
  proximal_ = s.proximalWeight;
  if (dynamics_) neural_.assign(static_cast<size_t>(p.nm()), muscle::NeuralState{});
  history_ = activation_ = gain_ = Eigen::VectorXd::Zero(p.nm());
  if (s.muscleForce == ComakMuscleForce::RigidTendon) {
    loads_.activation = Eigen::VectorXd::Zero(model.numMuscles());
    loads_.passiveMuscleForce = s.passiveMuscleForce;
  } else {
    loads_.tension = Eigen::VectorXd::Zero(model.numMuscles());
  }
  loads_.external.reserve(8);
  options_ = s.forces;
  options_.fdStep = s.fdStep;
  Mff_ = Eigen::MatrixXd::Zero(nrow, nrow);
  hessQ_ = Eigen::MatrixXd::Zero(p.ns(), p.ns());
  psd_ = PsdProjection(p.ns());
  lu_ = Eigen::PartialPivLU<Eigen::MatrixXd>(static_cast<Eigen::Index>(nrow));
}

void ComakFrameSolver::setFrameCost(const mechanics::Trial& trial, int f) {
  const double t = trial.time[static_cast<size_t>(f)];
  for (int j = 0; j < p_.nm(); ++j) {
    const ComakMuscleParameters* mp = p_.parameters[static_cast<size_t>(j)];
    weight_[j] = mp ? valueAt(mp->weight, t, 1.0) : 1.0;
    desired_[j] = mp ? valueAt(mp->desiredActivation, t, 0.0) : 0.0;
    lower_[j] = mp ? valueAt(mp->lowerBound, t, s_.defaultLowerBound) : s_.defaultLowerBound;
    upper_[j] = mp ? valueAt(mp->upperBound, t, s_.defaultUpperBound) : s_.defaultUpperBound;
    const int mj = p_.muscle(j).value;  // the trial's EMG columns are the model's muscles
    emg_[j] = (s_.emgWeight > 0 && trial.hasEmg[static_cast<size_t>(mj)]) ? trial.emg(f, mj) : std::nan("");
  }
}

double ComakFrameSolver::cost(const Eigen::VectorXd& z) const {
  double J = 0;
  for (int j = 0; j < p_.nm(); ++j) {
    const double d = z[j] - desired_[j];
    J += weight_[j] * p_.volume[j] * d * d;
    if (!std::isnan(emg_[j])) J += s_.emgWeight * (z[j] - emg_[j]) * (z[j] - emg_[j]);
  }
  for (int k = 0; k < p_.nr(); ++k) J += s_.reserveWeight * z[p_.nm() + k] * z[p_.nm() + k];
  return J;
}

double ComakFrameSolver::merit(const Eigen::VectorXd& z, const Eigen::VectorXd& R, double U) const {
  return cost(z) + s_.contactEnergyWeight * U + rho_ * R.cwiseAbs().sum();
}

void ComakFrameSolver::evaluate(model::Data& data, const Eigen::VectorXd& z, Eigen::VectorXd& r, Eigen::VectorXd& R, double& energy,
                                ComakFrameReport& rep) {
  // Secondary coordinates, their speeds from the previous frame, zero accelerations.
  const int off = p_.nm() + p_.nr();
  for (int i = 0; i < p_.ns(); ++i) {
    const int c = p_.secondary[static_cast<size_t>(i)].value;
    xEval_[i] = xBase_[i] + z[off + i];
    data.q[c] = xEval_[i];
    data.qdot[c] = (xEval_[i] - (*xPrevious_)[i]) / dt_;
    data.qddot[c] = 0;
  }
  // The external loads at these poses (points fixed in their own frames, e.g. ground).
  loads_.external.clear();
  if (trial_->loads) {
    mechanics::calcPositionKinematics(model_, data);
    trial_->loads->calcLoads(model_, data, trial_->time[static_cast<size_t>(frame_)], loads_.external);
  }
  for (int j = 0; j < p_.nm(); ++j) {
    const model::MuscleId mj = p_.muscle(j);
    const double a = dynamics_ ? activationOf(j, z[j]) : z[j];
    if (s_.muscleForce == ComakMuscleForce::MaxIsometric)
      loads_.tension[mj.value] = a * model_.muscle(mj).parameters.maxIsometricForce;
    else
      loads_.activation[mj.value] = a;
  }
  mechanics::calcEquilibriumResidual(model_, data, loads_, options_, ws_, r, true);
  R = r;
  for (int k = 0; k < p_.nr(); ++k) R[p_.reserveRow[static_cast<size_t>(k)]] += model_.actuator(p_.reserve(k)).optimalForce * z[p_.nm() + k];
  energy = 0;
  for (const auto& c : data.contacts) energy += c.total.energy;
  ++rep.residualEvaluations;
}

void ComakFrameSolver::calcMuscleColumns(model::Data& data) {
  // At the state of the last evaluation (realized to Velocity): r_m·F_m on every row.
  for (int j = 0; j < p_.nm(); ++j) {
    const model::MuscleId mj = p_.muscle(j);
    const model::Muscle& mu = model_.muscle(mj);
    muscle::calcPathState(model_, data, mu.path, true, data.pathState);
    if (s_.muscleForce == ComakMuscleForce::MaxIsometric) {
      perActivation_[j] = mu.parameters.maxIsometricForce;
      passive_[j] = 0;
    } else {
      const muscle::RigidTendonState st = muscle::rigidTendonState(ws_.curves[static_cast<size_t>(mj.value)],
                                                                   ws_.muscleParams[static_cast<size_t>(mj.value)],
                                                                   data.pathState.length, data.pathState.lengtheningSpeed);
      perActivation_[j] = st.activeForcePerActivation;
      passive_[j] = s_.passiveMuscleForce ? st.passiveForce : 0.0;
    }
    muscle::calcMomentArms(model_, data, mu.path, data.pathState, armAll_);
    for (size_t i = 0; i < p_.rows.size(); ++i)
      Am_(static_cast<Eigen::Index>(i), j) = armAll_[p_.rows[i].value] * perActivation_[j];
  }
}

void ComakFrameSolver::buildQP(const Eigen::Ref<const Eigen::VectorXd>& act) {
  const int nm = p_.nm(), nr = p_.nr(), ns = p_.ns();
  // Cost: ½ zᵀHz + gᵀz.
  qp_p_.H.setZero();
  qp_p_.g.setZero();
  for (int j = 0; j < nm; ++j) {
    qp_p_.H(j, j) = 2 * weight_[j] * p_.volume[j];
    qp_p_.g[j] = -2 * weight_[j] * p_.volume[j] * desired_[j];
    if (!std::isnan(emg_[j])) {
      qp_p_.H(j, j) += 2 * s_.emgWeight;
      qp_p_.g[j] -= 2 * s_.emgWeight * emg_[j];
    }
  }
  for (int k = 0; k < nr; ++k) qp_p_.H(nm + k, nm + k) = 2 * s_.reserveWeight;
  // Δq: the contact energy's curvature γ·∇²U = −γ·(contact stiffness), its symmetric positive part
  // (the QP needs H > 0; the linearised U of COMAK has none), plus the proximal 2μ.
  if (s_.contactEnergyWeight > 0) {
    hessQ_ = -0.5 * (ws_.contactStiffness + ws_.contactStiffness.transpose());
    psd_.project(hessQ_);  // V·max(Λ, 0)·Vᵀ
    qp_p_.H.bottomRightCorner(ns, ns) = s_.contactEnergyWeight * hessQ_;
  }
  for (int i = 0; i < ns; ++i) {
    qp_p_.H(nm + nr + i, nm + nr + i) += 2 * proximal_;
    // ∂U/∂q_s = −(contact generalized force).
    const int u = static_cast<int>(model_.coordinate(p_.secondary[static_cast<size_t>(i)]).q);
    qp_p_.g[nm + nr + i] = -s_.contactEnergyWeight * ws_.contactGeneralizedForce[u];
  }
  // Constraints: A_m a + O c + J Δq = A_m a_k − r_k.
  // With activation dynamics the unknowns are u: A_u = A_m·diag(da/du) at u_k, and
  // R ≈ r_k + A_u (u − u_k) + O c + J Δq.
  if (dynamics_) {
    for (int j = 0; j < nm; ++j) qp_p_.A.col(j) = Am_.col(j) * activationSlope(j, act[j]);
  } else {
    qp_p_.A.leftCols(nm) = Am_;
  }
  qp_p_.A.middleCols(nm, nr).setZero();
  for (int k = 0; k < nr; ++k) qp_p_.A(p_.reserveRow[static_cast<size_t>(k)], nm + k) = model_.actuator(p_.reserve(k)).optimalForce;
  qp_p_.A.rightCols(ns) = J_;
  if (dynamics_) qp_p_.b.noalias() = qp_p_.A.leftCols(nm) * act.head(nm);
  else qp_p_.b.noalias() = Am_ * act.head(nm);
  qp_p_.b -= r_;
  // Bounds: activations, reserve controls (COMAK's ±1000 within the actuator's own), Δq in the
  // trust region and the coordinate range.
  for (int j = 0; j < nm; ++j) qp_p_.lower[j] = lower_[j], qp_p_.upper[j] = upper_[j];
  for (int k = 0; k < nr; ++k) {
    const model::CoordinateActuator& a = model_.actuator(p_.reserve(k));
    qp_p_.lower[nm + k] = std::max(a.minControl, -s_.reserveBound);
    qp_p_.upper[nm + k] = std::min(a.maxControl, s_.reserveBound);
  }
  for (int i = 0; i < ns; ++i) {
    qp_p_.lower[nm + nr + i] = std::max(-p_.maxChange[i], p_.lowerQ[i] - xBase_[i]);
    qp_p_.upper[nm + nr + i] = std::min(p_.maxChange[i], p_.upperQ[i] - xBase_[i]);
  }
}

void ComakFrameSolver::calcUdotError(model::Data& data, const Eigen::VectorXd& R, ComakFrameReport& rep) {
  // The acceleration error of the free (primary, secondary) coordinates with the prescribed ones
  // held: M_ff ü = R.
  model::calcMassMatrixBlock(model_.matter(), data.state, p_.rowU, data.tree, Mff_);
  const Eigen::Index n = static_cast<Eigen::Index>(p_.rows.size());
  lu_.compute(Mff_);
  udot_ = lu_.solve(R);
  rep.maxPrimaryUdotError = rep.maxSecondaryUdotError = rep.maxResidualForce = rep.maxResidualMoment = 0;
  double worst = -1;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double e = std::abs(udot_[i]);
    double& m = i < static_cast<Eigen::Index>(p_.primary.size()) ? rep.maxPrimaryUdotError : rep.maxSecondaryUdotError;
    m = std::max(m, e);
    double& f = p_.translationalRow[static_cast<size_t>(i)] ? rep.maxResidualForce : rep.maxResidualMoment;
    f = std::max(f, std::abs(R[i]));
    if (e > worst) worst = e, rep.worstRow = static_cast<int>(i);
  }
}

void ComakFrameSolver::startFrame(const mechanics::Trial& trial, int f, double dt, const Eigen::VectorXd& xPrevious,
                                  Eigen::VectorXd& act, ComakFrameReport& rep) {
  rep.time = trial.time[static_cast<size_t>(f)];
  trial_ = &trial;
  frame_ = f;
  dt_ = dt;
  xPrevious_ = &xPrevious;
  options_.speedPerPosition = 1 / dt;  // q̇_s = (q_s − q_s,previous)/Δt
  setFrameCost(trial, f);
  const int nm = p_.nm();
  for (int j = 0; j < nm; ++j) act[j] = std::clamp(act[j], lower_[j], upper_[j]);
  // This frame's filter step: n = gain·u + h, gain = α and h = −β1·n(t−1) − β2·n(t−2) (the kernel
  // at zero excitation); the first frame starts at rest, n = u.
  if (dynamics_) {
    for (int j = 0; j < nm; ++j) {
      const muscle::ActivationFilter& filter = p_.filters[static_cast<size_t>(j)];
      gain_[j] = f == 0 ? 1.0 : filter.alpha;
      history_[j] = f == 0 ? 0.0 : muscle::neuralActivation(filter, neural_[static_cast<size_t>(j)], 0.0);
    }
  }
}

bool ComakFrameSolver::solveStepQP(model::Data& data, ComakFrameReport& rep) {
  // Linearisation at the iterate: ∂R/∂q_s (contact stiffness + differences) and the muscle columns.
  const int off = p_.nm() + p_.nr(), ns = p_.ns();
  mechanics::calcEquilibriumJacobian(model_, data, loads_, options_, ws_, r_, J_, true);
  ++rep.jacobianEvaluations;
  calcMuscleColumns(data);
  buildQP(z_.head(off));
  const QPResult& res = qp_.solve(qp_p_, 500, QPStart::Warm);
  rep.qpIterations += res.iterations;
  if (res.status != QPStatus::Optimal) return false;
  // The step, and ρ of the ℓ1 merit above the multipliers.
  step_.head(off) = res.x.head(off) - z_.head(off);
  step_.tail(ns) = res.x.tail(ns);
  rho_ = std::max(rho_, 1.5 * res.lambda.cwiseAbs().maxCoeff() + 1e-8);
  return true;
}

bool ComakFrameSolver::lineSearch(model::Data& data, ComakFrameReport& rep) {
  // Armijo backtracking on the merit from the iterate, along the step's directional derivative.
  const int off = p_.nm() + p_.nr(), ns = p_.ns();
  const double merit0 = merit(z_, R_, energy_);
  double slope = 0;
  for (int j = 0; j < off; ++j) slope += (qp_p_.H(j, j) * z_[j] + qp_p_.g[j]) * step_[j];
  for (int i = 0; i < ns; ++i) slope += qp_p_.g[off + i] * step_[off + i];
  slope -= rho_ * R_.cwiseAbs().sum();
  double alpha = 1;
  for (int b = 0; b <= s_.maxBacktracks; ++b) {
    zTrial_ = z_ + alpha * step_;
    evaluate(data, zTrial_, rTrial_, RTrial_, energyTrial_, rep);
    if (!s_.lineSearch || merit(zTrial_, RTrial_, energyTrial_) <= merit0 + 1e-4 * alpha * std::min(slope, 0.0)) return true;
    if (b == 0 && s_.lineSearch && secondOrderCorrection(data, merit0, slope, rep)) return true;
    alpha *= 0.5;
  }
  return false;
}

/// After a rejected full step to the QP's solution z⁺ (RTrial_ holds R there): the second-order
/// correction re-solves the QP with the constraints shifted by that residual, A z = b − R(z⁺), which
/// cancels the curvature of R the linearisation missed (the Maratos effect: near the solution the
/// ℓ1 merit otherwise rejects full steps and the iterates crawl). z⁺ itself is not needed: it met
/// the equalities, A z⁺ = b, so the shifted right-hand side A z⁺ − R(z⁺) is b − R(z⁺). Accepts the
/// corrected point when it meets the Armijo condition of the full step; leaves zTrial_, rTrial_,
/// RTrial_ and data at it. False: the line search goes on along the original step.
bool ComakFrameSolver::secondOrderCorrection(model::Data& data, double merit0, double slope, ComakFrameReport& rep) {
  qp_p_.b -= RTrial_;
  const QPResult& soc = qp_.solve(qp_p_, 500, QPStart::Warm);
  qp_p_.b += RTrial_;
  rep.qpIterations += soc.iterations;
  if (soc.status != QPStatus::Optimal) return false;
  zTrial_ = soc.x;
  evaluate(data, zTrial_, rTrial_, RTrial_, energyTrial_, rep);
  return merit(zTrial_, RTrial_, energyTrial_) <= merit0 + 1e-4 * std::min(slope, 0.0);
}

void ComakFrameSolver::acceptTrialPoint() {
  // The trial point becomes the iterate, about its own base.
  const int off = p_.nm() + p_.nr(), ns = p_.ns();
  xBase_ = xEval_;
  z_.head(off) = zTrial_.head(off);
  z_.tail(ns).setZero();
  std::swap(r_, rTrial_);
  std::swap(R_, RTrial_);
  energy_ = energyTrial_;
}

ComakFrameReport ComakFrameSolver::solve(model::Data& data, const mechanics::Trial& trial, int f, double dt,
                                         const Eigen::VectorXd& xPrevious, Eigen::VectorXd& x, Eigen::VectorXd& act) {
  ComakFrameReport rep;
  startFrame(trial, f, dt, xPrevious, act, rep);
  // The iterate: z = (a, c, 0) about xBase = x.
  const int off = p_.nm() + p_.nr(), ns = p_.ns();
  xBase_ = x;
  z_.head(off) = act;
  z_.tail(ns).setZero();
  energy_ = energyTrial_ = rho_ = 0;
  evaluate(data, z_, r_, R_, energy_, rep);
  rep.status = SolveStatus::IterationLimit;
  for (int it = 0; it < s_.maxIterations; ++it) {
    rep.iterations = it + 1;
    if (!solveStepQP(data, rep)) {
      rep.status = SolveStatus::QPFailed;
      break;
    }
    if (!lineSearch(data, rep)) {
      // Back to the iterate (its evaluation is needed by the next Jacobian).
      evaluate(data, z_, r_, R_, energy_, rep);
      rep.status = SolveStatus::LineSearchFailed;
      break;
    }
    rep.lastStep = zTrial_.tail(ns).cwiseAbs().maxCoeff();
    acceptTrialPoint();
    calcUdotError(data, R_, rep);
    if (std::max(rep.maxPrimaryUdotError, rep.maxSecondaryUdotError) < s_.udotTolerance && rep.lastStep < s_.stepTolerance) {
      rep.status = SolveStatus::Converged;
      break;
    }
  }
  if (rep.status != SolveStatus::Converged) calcUdotError(data, R_, rep);
  rep.objective = cost(z_) + s_.contactEnergyWeight * energy_;
  x = xBase_;
  act = z_.head(off);
  return rep;
}

void ComakFrameSolver::finishFrame(model::Data& data, int f, const Eigen::VectorXd& x, const Eigen::VectorXd& act, bool reevaluate) {
  const int nm = p_.nm(), off = nm + p_.nr(), ns = p_.ns();
  if (reevaluate) {
    ComakFrameReport ignored;
    double energy = 0;
    xBase_ = x;
    z_.head(off) = act;
    z_.tail(ns).setZero();
    evaluate(data, z_, r_, R_, energy, ignored);
  }
  // The solution's activations; with dynamics, its neural activations become the history.
  for (int j = 0; j < nm; ++j) {
    if (!dynamics_) {
      activation_[j] = act[j];
      continue;
    }
    const double n = gain_[j] * act[j] + history_[j];
    activation_[j] = muscle::exponentialActivation(n, p_.shapeFactor[j]);
    muscle::NeuralState& st = neural_[static_cast<size_t>(j)];
    if (f == 0) st = {n, n, act[j], act[j], 3};
    else muscle::pushNeural(st, n, act[j]);
  }
}

}  // namespace myoknee::solve::detail
