#include "myoknee/solve/emg_assisted_frame.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace myoknee::solve {

EmgAssistedFrameInput::EmgAssistedFrameInput(int nm, int nd)
    : tauId(Eigen::VectorXd::Zero(nd)),
      momentArm(Eigen::MatrixXd::Zero(nd, nm)),
      lmt(Eigen::VectorXd::Zero(nm)),
      emg(Eigen::VectorXd::Constant(nm, std::nan(""))),
      free(static_cast<size_t>(nm), 1),
      fixed(Eigen::VectorXd::Zero(nm)),
      tracked(static_cast<size_t>(nm), 0),
      neural(static_cast<size_t>(nm)),
      previousFibreLength(Eigen::VectorXd::Zero(nm)),
      fibreVelocity(Eigen::VectorXd::Zero(nm)),
      forcePerActivation(Eigen::VectorXd::Zero(nm)),
      rigidFibreLength(Eigen::VectorXd::Zero(nm)) {}

EmgAssistedEvaluation::EmgAssistedEvaluation(int nm, int nd)
    : muscle(static_cast<size_t>(nm)), force(Eigen::VectorXd::Zero(nm)), tau(Eigen::VectorXd::Zero(nd)) {}

EmgAssistedMuscleState calcEmgAssistedMuscle(const muscle::CeinmsCurves& curves, const EmgAssistedMuscle& m,
                                             const EmgAssistedFrameInput& in, int j, double e) {
  EmgAssistedMuscleState s;
  s.excitation = std::clamp(e, 0.0, 1.0);
  if (in.activationDynamics) {
    s.neural = in.steadyStart ? s.excitation : muscle::neuralActivation(m.filter, in.neural[static_cast<size_t>(j)], s.excitation);
    s.activation = muscle::exponentialActivation(s.neural, m.shapeFactor);
  } else {
    s.neural = s.activation = s.excitation;
  }
  if (in.muscleForce == EmgAssistedMuscleForce::RigidTendon) {
    s.fibreLength = in.rigidFibreLength[j];
    s.fibreVelocity = in.fibreVelocity[j];
    s.force = s.activation * in.forcePerActivation[j];
    return s;
  }
  if (in.stiffTendon) {
    s.fibreLength = muscle::ceinmsStiffFibreLength(m.mtu, in.lmt[j]);
    s.fibreVelocity = in.fibreVelocity[j];
    s.force = muscle::ceinmsFibreForce(curves, m.mtu, s.activation, s.fibreLength, s.fibreVelocity).force;
    return s;
  }
  const muscle::CeinmsElasticResult r = muscle::ceinmsElasticFibreLength(
      curves, m.mtu, s.activation, in.lmt[j], in.previousFibreLength[j], in.steadyStart ? 0.0 : in.dt, 1e-9,
      muscle::CeinmsForceVariant::spec, in.steadyStart ? 0.0 : in.previousFibreLength[j]);
  s.fibreLength = r.fibreLength;
  s.bracketed = r.bracketed;
  // The MTU force is the tendon force at equilibrium (= the fibre force along the tendon); on the
  // stiff fallback the fibre force is the one that defines it.
  s.fibreVelocity = (!in.steadyStart && in.dt > 0) ? (r.fibreLength - in.previousFibreLength[j]) / in.dt : 0.0;
  s.force = r.bracketed ? muscle::ceinmsTendonForce(curves, m.mtu, in.lmt[j], r.fibreLength)
                        : muscle::ceinmsFibreForce(curves, m.mtu, s.activation, r.fibreLength, s.fibreVelocity).force;
  return s;
}

double calcEmgAssistedObjective(const muscle::CeinmsCurves& curves, const std::vector<EmgAssistedMuscle>& muscles,
                                const EmgAssistedFrameInput& in, const EmgAssistedWeights& w, const Eigen::VectorXd& e,
                                EmgAssistedEvaluation& out) {
  const int nm = static_cast<int>(muscles.size());
  out.excitationTerm = out.trackingTerm = 0;
  for (int j = 0; j < nm; ++j) {
    const double ej = in.free[static_cast<size_t>(j)] ? e[j] : in.fixed[j];
    out.muscle[static_cast<size_t>(j)] = calcEmgAssistedMuscle(curves, muscles[static_cast<size_t>(j)], in, j, ej);
    out.force[j] = out.muscle[static_cast<size_t>(j)].force;
    const double ec = out.muscle[static_cast<size_t>(j)].excitation;
    out.excitationTerm += ec * ec;
    if (in.tracked[static_cast<size_t>(j)]) out.trackingTerm += std::abs(ec - in.emg[j]);
  }
  out.tau.noalias() = in.momentArm * out.force;
  out.torqueTerm = (in.tauId - out.tau).squaredNorm();
  out.objective = w.alpha * out.torqueTerm + w.beta * out.excitationTerm + w.gamma * out.trackingTerm;
  return out.objective;
}

EmgAssistedFrameSolver::EmgAssistedFrameSolver(const muscle::CeinmsCurves& curves, const std::vector<EmgAssistedMuscle>& muscles,
                                               int nd, int nf, int nt)
    : curves_(curves),
      muscles_(muscles),
      nm_(static_cast<int>(muscles.size())),
      nd_(nd),
      nf_(nf),
      nt_(nt),
      freeIndex_(static_cast<size_t>(nf)),
      trackedSlot_(static_cast<size_t>(nf), -1),
      solver_(nf + 2 * nt, nt),
      best_(nm_, nd),
      trial_(nm_, nd),
      slope_(Eigen::VectorXd::Zero(nf)),
      curvature_(Eigen::VectorXd::Zero(nf)),
      candidate_(Eigen::VectorXd::Zero(nm_)),
      c_(Eigen::VectorXd::Zero(nd)),
      M_(Eigen::MatrixXd::Zero(nd, nf)),
      xq_(Eigen::VectorXd::Zero(nf)),
      lr_(nf, nd),
      lrSolver_(nf, nd) {
  const int n = nf + 2 * nt;
  qp_.H = Eigen::MatrixXd::Zero(n, n);
  qp_.g = Eigen::VectorXd::Zero(n);
  qp_.A = Eigen::MatrixXd::Zero(nt, n);
  qp_.b = Eigen::VectorXd::Zero(nt);
  qp_.lower = Eigen::VectorXd::Zero(n);
  qp_.upper = Eigen::VectorXd::Ones(n);
}

void EmgAssistedFrameSolver::layOut(const EmgAssistedFrameInput& in) {
  // Variable layout of the QP: x = [e_free (nf); p (nt); n (nt)], e_j − p_t + n_t = ẽ_j.
  int f = 0, t = 0;
  for (int j = 0; j < nm_; ++j) {
    if (!in.free[static_cast<size_t>(j)]) continue;
    assert(f < nf_);
    freeIndex_[static_cast<size_t>(f)] = j;
    trackedSlot_[static_cast<size_t>(f)] = in.tracked[static_cast<size_t>(j)] ? t++ : -1;
    ++f;
  }
  assert(f == nf_ && t == nt_);
  qp_.A.setZero();
  for (int k = 0; k < nf_; ++k) {
    const int slot = trackedSlot_[static_cast<size_t>(k)];
    if (slot < 0) continue;
    qp_.A(slot, k) = 1;
    qp_.A(slot, nf_ + slot) = -1;
    qp_.A(slot, nf_ + nt_ + slot) = 1;
    qp_.b[slot] = in.emg[freeIndex_[static_cast<size_t>(k)]];
  }
}

void EmgAssistedFrameSolver::linearise(const EmgAssistedFrameInput& in, const EmgAssistedWeights& w,
                                       const EmgAssistedSolverSettings& s, const Eigen::VectorXd& e, bool retry) {
  // dF_j/de_j and d²F_j/de_j² by central differences (one-sided at a bound, curvature 0 there):
  // each force depends on its own excitation only, so the Jacobian is M = R·diag(F′) and the
  // second-order part of the torque term's Hessian is diagonal, −2α·(r_jᵀ(τ_ID − τ))·F″_j.
  c_ = in.tauId - best_.tau;
  for (int k = 0; k < nf_; ++k) {
    const int j = freeIndex_[static_cast<size_t>(k)];
    // After a failed line search: one-sided differences with a small step in the direction of
    // the failed step (the directional derivative where the force has a kink).
    const double h = retry ? 1e-7 : s.forceStep;
    const double dir = candidate_[j] - e[j];
    // e[j] is in [0, 1] (every accepted step is projected); at a bound the difference is one-sided.
    double up = std::min(e[j] + h, 1.0), down = std::max(e[j] - h, 0.0);
    if (retry) (dir < 0 ? up : down) = e[j];
    if (up - down <= 0) up = std::min(e[j] + h, 1.0), down = std::max(e[j] - h, 0.0);
    const double fUp = up > e[j] ? calcEmgAssistedMuscle(curves_, muscles_[static_cast<size_t>(j)], in, j, up).force : best_.force[j];
    const double fDown =
        down < e[j] ? calcEmgAssistedMuscle(curves_, muscles_[static_cast<size_t>(j)], in, j, down).force : best_.force[j];
    slope_[k] = (fUp - fDown) / (up - down);
    const double hu = up - e[j], hd = e[j] - down;
    const bool central = hu > 0.5 * h && hd > 0.5 * h;
    curvature_[k] = central ? 2 * ((fUp - best_.force[j]) / hu - (best_.force[j] - fDown) / hd) / (hu + hd) : 0.0;
    M_.col(k) = in.momentArm.col(j) * slope_[k];
    // Newton's diagonal correction, kept ≥ −β so that the QP Hessian stays ≥ β·I.
    curvature_[k] = std::max(-std::max(w.beta, 1e-9), -2 * w.alpha * in.momentArm.col(j).dot(c_) * curvature_[k]);
  }
  // Linearised torque residual τ_ID − τ(e) ≈ c − M·e_free with c = τ_ID − τ(e⁰) + M·e⁰_free.
  for (int k = 0; k < nf_; ++k) c_.noalias() += M_.col(k) * e[freeIndex_[static_cast<size_t>(k)]];
}

bool EmgAssistedFrameSolver::solveLocalModel(const EmgAssistedFrameInput& in, const EmgAssistedWeights& w,
                                             const EmgAssistedSolverSettings& s, const Eigen::VectorXd& e,
                                             EmgAssistedFrameReport& rep, double& modelValue) {
  // The local model: α‖c − M·e‖² + Σ_k ½D_k·e_k² + g_k·e_k (+ γ|e_k − ẽ_k| if tracked), D_k the
  // diagonal of β and the Newton correction, g_k the correction's linear part so that the model's
  // gradient at e⁰ is f's. Solved through its dual in the nd multipliers of τ (low_rank_box_qp.h);
  // when that does not converge, as the dense QP with |e − ẽ| split into p − n (QPSolver).
  if (w.alpha > 0) {
    lr_.M = M_;
    lr_.c = c_;
    lr_.alpha = w.alpha;
    for (int k = 0; k < nf_; ++k) {
      const int j = freeIndex_[static_cast<size_t>(k)];
      lr_.D[k] = 2 * std::max(w.beta, 1e-9) + curvature_[k];
      lr_.g[k] = -curvature_[k] * e[j];
      const int slot = trackedSlot_[static_cast<size_t>(k)];
      lr_.gamma[k] = slot >= 0 ? w.gamma : 0.0;
      lr_.target[k] = slot >= 0 ? in.emg[j] : 0.0;
    }
    const LowRankBoxQPResult& d = lrSolver_.solve(lr_, xq_);
    if (d.converged) {
      modelValue = d.objective;
      return true;
    }
    ++rep.denseQpSolves;
  }
  const double eps = s.splitRegularisation * std::max(w.gamma, 1.0);
  qp_.H.setZero();
  qp_.H.topLeftCorner(nf_, nf_).noalias() = 2 * w.alpha * M_.transpose() * M_;
  for (int k = 0; k < nf_; ++k) qp_.H(k, k) += 2 * std::max(w.beta, 1e-9) + curvature_[k];
  for (int k = nf_; k < nf_ + 2 * nt_; ++k) qp_.H(k, k) = eps;
  qp_.g.head(nf_).noalias() = -2 * w.alpha * M_.transpose() * c_;
  for (int k = 0; k < nf_; ++k) qp_.g[k] -= curvature_[k] * e[freeIndex_[static_cast<size_t>(k)]];
  qp_.g.tail(2 * nt_).setConstant(w.gamma);
  const QPResult& q = solver_.solve(qp_);
  if (q.status != QPStatus::Optimal) return false;
  xq_ = q.x.head(nf_);
  modelValue = q.objective + w.alpha * c_.squaredNorm();
  return true;
}

EmgAssistedFrameSolver::StepOutcome EmgAssistedFrameSolver::lineSearch(const EmgAssistedFrameInput& in,
                                                                       const EmgAssistedWeights& w,
                                                                       const EmgAssistedSolverSettings& s,
                                                                       Eigen::VectorXd& e, double& fx, double& stepMax) {
  stepMax = 0;
  for (int k = 0; k < nf_; ++k) stepMax = std::max(stepMax, std::abs(xq_[k] - e[freeIndex_[static_cast<size_t>(k)]]));
  double lambda = 1;
  for (int ls = 0; ls < 30; ++ls, lambda *= 0.5) {
    candidate_ = e;
    for (int k = 0; k < nf_; ++k) {
      const int j = freeIndex_[static_cast<size_t>(k)];
      candidate_[j] = std::clamp(e[j] + lambda * (xq_[k] - e[j]), 0.0, 1.0);  // the QP's x may leave [0, 1] by round-off
    }
    const double ft = calcEmgAssistedObjective(curves_, muscles_, in, w, candidate_, trial_);
    if (ft <= fx) {
      const bool accepted = ft < fx || stepMax * lambda < s.stepTolerance;
      const double decrease = fx - ft;
      e = candidate_;
      std::swap(best_, trial_);
      fx = ft;
      if (stepMax * lambda < s.stepTolerance || (lambda == 1 && decrease <= s.objectiveTolerance * (1 + std::abs(fx))))
        return StepOutcome::Converged;
      return accepted ? StepOutcome::Decreased : StepOutcome::NoDecrease;
    }
  }
  return StepOutcome::NoDecrease;
}

EmgAssistedFrameReport EmgAssistedFrameSolver::solve(const EmgAssistedFrameInput& in, const EmgAssistedWeights& w,
                                                     const EmgAssistedSolverSettings& s, Eigen::VectorXd& e) {
  layOut(in);
  for (int j = 0; j < nm_; ++j) e[j] = std::clamp(in.free[static_cast<size_t>(j)] ? e[j] : in.fixed[j], 0.0, 1.0);
  double fx = calcEmgAssistedObjective(curves_, muscles_, in, w, e, best_);
  EmgAssistedFrameReport rep;
  rep.status = SolveStatus::IterationLimit;
  bool retry = false;
  candidate_ = e;
  for (int it = 1; it <= s.maxIterations; ++it) {
    rep.iterations = it;
    linearise(in, w, s, e, retry);
    double modelValue = 0;  // the local model's minimum, less the correction's constant
    if (!solveLocalModel(in, w, s, e, rep, modelValue)) {
      rep.status = SolveStatus::QPFailed;
      break;
    }
    // Decrease the local model predicts (its value at e⁰ is f(e⁰); α·cᵀc and the correction's
    // constant are what the QP leaves out). Below the tolerance, e⁰ satisfies the first-order conditions: converged.
    // The Newton correction ½·C_k·(e_k − e⁰_k)² also contributes the constant ½·C_k·e⁰_k².
    double correction = 0;
    for (int k = 0; k < nf_; ++k) {
      const double e0 = e[freeIndex_[static_cast<size_t>(k)]];
      correction += 0.5 * curvature_[k] * e0 * e0;
    }
    const double predicted = fx - (modelValue + correction);
    rep.predictedDecrease = predicted;
    if (predicted <= s.objectiveTolerance * (1 + std::abs(fx))) {
      rep.status = SolveStatus::Converged;
      break;
    }
    double stepMax = 0;
    const StepOutcome step = lineSearch(in, w, s, e, fx, stepMax);
    if (step == StepOutcome::Converged) {
      rep.status = SolveStatus::Converged;
      break;
    }
    if (step == StepOutcome::NoDecrease) {
      // No decrease along the step: converged if the step itself was negligible; otherwise retry
      // once with directional one-sided derivatives (candidate_ keeps the failed step's direction).
      if (stepMax < 1e3 * s.stepTolerance) {
        rep.status = SolveStatus::Converged;
        break;
      }
      if (retry) {
        rep.status = SolveStatus::LineSearchFailed;
        break;
      }
      for (int k = 0; k < nf_; ++k) candidate_[freeIndex_[static_cast<size_t>(k)]] = xq_[k];
      retry = true;
      continue;
    }
    retry = false;
  }
  rep.objective = fx;
  c_ = in.tauId - best_.tau;
  rep.torqueRms = nd_ > 0 ? std::sqrt(c_.squaredNorm() / nd_) : 0.0;
  rep.maxTorqueError = nd_ > 0 ? c_.cwiseAbs().maxCoeff() : 0.0;
  for (const auto& m : best_.muscle) rep.unbracketed += m.bracketed ? 0 : 1;
  return rep;
}

}  // namespace myoknee::solve
