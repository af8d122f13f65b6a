#include "myoknee/solve/low_rank_box_qp.h"

#include <algorithm>
#include <cmath>

namespace myoknee::solve {

LowRankBoxQPProblem::LowRankBoxQPProblem(int n, int m)
    : M(Eigen::MatrixXd::Zero(m, n)),
      c(Eigen::VectorXd::Zero(m)),
      D(Eigen::VectorXd::Ones(n)),
      g(Eigen::VectorXd::Zero(n)),
      lower(Eigen::VectorXd::Zero(n)),
      upper(Eigen::VectorXd::Ones(n)),
      target(Eigen::VectorXd::Zero(n)),
      gamma(Eigen::VectorXd::Zero(n)) {}

LowRankBoxQP::LowRankBoxQP(int n, int m)
    : n_(n),
      m_(m),
      lambda_(Eigen::VectorXd::Zero(m)),
      previousLambda_(Eigen::VectorXd::Zero(m)),
      s_(Eigen::VectorXd::Zero(n)),
      gradient_(Eigen::VectorXd::Zero(m)),
      step_(Eigen::VectorXd::Zero(m)),
      d_(Eigen::VectorXd::Zero(n)),
      hessian_(Eigen::MatrixXd::Zero(m, m)),
      llt_(m),
      smooth_(static_cast<std::size_t>(n), 0) {}

namespace {

/// The minimiser of ½d·x² + b·x + γ|x − t| on [l, u]: right of the kink, left of it, or at it,
/// then projected (exact for a convex function of one variable). `smooth`: x moves with b.
inline double minimiser(double b, double d, double gamma, double t, double l, double u, bool& smooth) {
  double v;
  smooth = true;
  if (gamma > 0) {
    const double right = -(b + gamma) / d, left = -(b - gamma) / d;
    if (right > t) v = right;
    else if (left < t) v = left;
    else v = t, smooth = false;
  } else {
    v = -b / d;
  }
  if (v <= l) v = l, smooth = false;
  else if (v >= u) v = u, smooth = false;
  return v;
}

}  // namespace

double LowRankBoxQP::evaluate(const LowRankBoxQPProblem& p, const Eigen::VectorXd& lambda, Eigen::VectorXd& x) {
  s_.noalias() = p.M.transpose() * lambda;
  double q = -lambda.dot(p.c) - lambda.squaredNorm() / (4 * p.alpha);
  for (int k = 0; k < n_; ++k) {
    const double b = p.g[k] + s_[k], d = p.D[k], gk = p.gamma[k], t = p.target[k];
    bool smooth = true;
    const double v = minimiser(b, d, gk, t, p.lower[k], p.upper[k], smooth);
    x[k] = v;
    smooth_[static_cast<std::size_t>(k)] = smooth ? 1 : 0;
    q += 0.5 * d * v * v + b * v + gk * std::abs(v - t);
  }
  return q;
}

double LowRankBoxQP::slopeAlong(const LowRankBoxQPProblem& p, double t) const {
  // d/dt q(λ + tΔ) = Δᵀ(M·x(λ + tΔ) − c − (λ + tΔ)/(2α)), with MᵀΔ = d_: nonincreasing in t.
  double v = constantSlope_ - t * step_.squaredNorm() / (2 * p.alpha);
  bool smooth = true;
  for (int k = 0; k < n_; ++k)
    v += d_[k] * minimiser(p.g[k] + s_[k] + t * d_[k], p.D[k], p.gamma[k], p.target[k], p.lower[k], p.upper[k], smooth);
  return v;
}

const LowRankBoxQPResult& LowRankBoxQP::solve(const LowRankBoxQPProblem& p, Eigen::VectorXd& x, double tolerance, int maxIterations) {
  result_ = {};
  double previousResidual = 0;
  evaluate(p, lambda_, x);
  for (int it = 0; it <= maxIterations; ++it) {
    result_.iterations = it;
    gradient_.noalias() = p.M * x;
    gradient_ -= p.c + lambda_ / (2 * p.alpha);
    result_.residual = m_ > 0 ? gradient_.cwiseAbs().maxCoeff() : 0.0;
    // The size of what the residual sums, so that the test is relative to its round-off.
    double scale = 1 + p.c.cwiseAbs().maxCoeff() + lambda_.cwiseAbs().maxCoeff() / (2 * p.alpha);
    for (int i = 0; i < m_; ++i) {
      double row = 0;
      for (int k = 0; k < n_; ++k) row += std::abs(p.M(i, k) * x[k]);
      scale = std::max(scale, row);
    }
    result_.scale = scale;
    if (result_.residual <= tolerance * scale) {
      result_.converged = true;
      break;
    }
    // The noise floor: the residual that round-off leaves, about κ·ε·scale for the dual Hessian's
    // condition κ, can lie above the tolerance; there Newton stops gaining. Converged when the
    // residual is small and no longer halves (the better of the last two iterates is kept).
    if (it > 0 && result_.residual <= noiseTolerance_ * scale && result_.residual > 0.5 * previousResidual) {
      if (result_.residual > previousResidual) {
        lambda_ = previousLambda_;
        evaluate(p, lambda_, x);
        result_.residual = previousResidual;
      }
      result_.converged = true;
      break;
    }
    previousResidual = result_.residual;
    previousLambda_ = lambda_;
    if (it == maxIterations) break;
    // Newton's direction: (I/(2α) + Σ_smooth M_k M_kᵀ/D_k)·Δλ = ∇q (an ascent direction).
    hessian_.setIdentity();
    hessian_ /= 2 * p.alpha;
    for (int k = 0; k < n_; ++k)
      if (smooth_[static_cast<std::size_t>(k)]) hessian_.noalias() += p.M.col(k) * (p.M.col(k).transpose() / p.D[k]);
    llt_.compute(hessian_);
    step_ = llt_.solve(gradient_);
    // Exact line search: q along the direction is concave and piecewise quadratic, so its slope is
    // nonincreasing and piecewise linear; bracket its zero, then false position (Illinois), which
    // is exact once both ends lie on the same linear piece.
    d_.noalias() = p.M.transpose() * step_;
    constantSlope_ = -step_.dot(p.c) - step_.dot(lambda_) / (2 * p.alpha);
    double lo = 0, flo = gradient_.dot(step_), hi = 1, fhi = slopeAlong(p, hi);
    for (int grow = 0; fhi > 0 && grow < 60; ++grow) lo = hi, flo = fhi, hi *= 2, fhi = slopeAlong(p, hi);
    double t = hi;
    if (fhi < 0 && flo > 0) {
      int side = 0;
      for (int ls = 0; ls < 200; ++ls) {
        t = (lo * fhi - hi * flo) / (fhi - flo);
        const double ft = slopeAlong(p, t);
        if (ft == 0 || hi - lo <= 1e-15 * hi) break;
        if (ft > 0) {
          lo = t, flo = ft;
          if (side == 1) fhi *= 0.5;
          side = 1;
        } else {
          hi = t, fhi = ft;
          if (side == -1) flo *= 0.5;
          side = -1;
        }
      }
    } else if (fhi == 0) {
      t = hi;
    } else {
      t = lo;
    }
    lambda_ += t * step_;
    evaluate(p, lambda_, x);
  }
  double f = 0;
  for (int k = 0; k < n_; ++k) f += 0.5 * p.D[k] * x[k] * x[k] + p.g[k] * x[k] + p.gamma[k] * std::abs(x[k] - p.target[k]);
  gradient_.noalias() = p.M * x;
  f += p.alpha * (p.c - gradient_).squaredNorm();
  result_.objective = f;
  return result_;
}

}  // namespace myoknee::solve
