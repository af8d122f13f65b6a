#include "myoknee/solve/qp.h"

#include <algorithm>
#include <cmath>

namespace myoknee::solve {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

std::string toString(QPStatus s) {
  switch (s) {
    case QPStatus::Optimal: return "optimal";
    case QPStatus::Infeasible: return "infeasible";
    case QPStatus::NotPositiveDefinite: return "hessian not positive definite";
    case QPStatus::IterationLimit: return "iteration limit";
  }
  return "unknown";
}

QPSolver::QPSolver(int n, int m) : n_(n), m_(m) {
  J_.resize(n, n);
  R_.setZero(n, n);
  d_.resize(n);
  z_.resize(n);
  r_.resize(n);
  u_.resize(n + 1);
  s_.resize(n);
  work_.resize(n);
  active_.reserve(n);
  warmBounds_.reserve(n);
  eqSign_.resize(m);
  rowWork_.resize(m);
  result_.x.resize(n);
  result_.lambda.resize(m);
  result_.boundMultiplier.resize(n);
}

void QPSolver::normal(const QPProblem& p, int id, Eigen::Ref<Eigen::VectorXd> out) const {
  if (id < m_) {
    out = eqSign_[id] * p.A.row(id).transpose();
  } else if (id < m_ + n_) {
    out.setZero();
    out[id - m_] = 1.0;
  } else {
    out.setZero();
    out[id - m_ - n_] = -1.0;
  }
}

double QPSolver::slack(const QPProblem& p, int id, const Eigen::VectorXd& x) const {
  if (id < m_) return eqSign_[id] * (p.A.row(id).dot(x) - p.b[id]);
  if (id < m_ + n_) return x[id - m_] - p.lower[id - m_];
  return p.upper[id - m_ - n_] - x[id - m_ - n_];
}

// Adding constraint with d = Jᵀ n: Givens rotations zero d below position q, applied to the
// columns of J, and [d₁; ‖d₂‖] becomes column q of R.
void QPSolver::addToFactorisation() {
  const int q = static_cast<int>(active_.size());
  for (int i = n_ - 1; i > q; --i) {
    const double a = d_[i - 1], b = d_[i];
    if (b == 0) continue;
    const double h = std::hypot(a, b), c = a / h, s = b / h;
    d_[i - 1] = h;
    d_[i] = 0;
    for (int row = 0; row < n_; ++row) {
      const double x = J_(row, i - 1), y = J_(row, i);
      J_(row, i - 1) = c * x + s * y;
      J_(row, i) = -s * x + c * y;
    }
  }
  for (int i = 0; i <= q; ++i) R_(i, q) = d_[i];
}

// Dropping active constraint k: remove column k of R, then restore its upper-triangular form
// with Givens rotations on rows j, j+1, applied to the same columns of J.
void QPSolver::dropFromFactorisation(int k) {
  const int q = static_cast<int>(active_.size());
  for (int col = k; col + 1 < q; ++col) R_.col(col).head(q) = R_.col(col + 1).head(q);
  R_.col(q - 1).setZero();
  for (int j = k; j + 1 < q; ++j) {
    const double a = R_(j, j), b = R_(j + 1, j);
    if (b == 0) continue;
    const double h = std::hypot(a, b), c = a / h, s = b / h;
    for (int col = j; col + 1 < q; ++col) {
      const double x = R_(j, col), y = R_(j + 1, col);
      R_(j, col) = c * x + s * y;
      R_(j + 1, col) = -s * x + c * y;
    }
    R_(j + 1, j) = 0;
    for (int row = 0; row < n_; ++row) {
      const double x = J_(row, j), y = J_(row, j + 1);
      J_(row, j) = c * x + s * y;
      J_(row, j + 1) = -s * x + c * y;
    }
  }
  active_.erase(active_.begin() + k);
  for (int i = k; i + 1 < q; ++i) u_[i] = u_[i + 1];
}

double QPSolver::kkt(const QPProblem& p) {
  const Eigen::VectorXd& x = result_.x;
  // Stationarity: H x + g = Σ u_k n_k over the active set.
  work_.noalias() = p.H * x;  // into the buffers sized once: no temporaries in the per-frame loop
  work_ += p.g;
  double res = 0;
  for (size_t k = 0; k < active_.size(); ++k) {
    normal(p, active_[k], d_);
    work_ -= u_[k] * d_;
    if (active_[k] >= m_) res = std::max(res, -u_[k]);  // inequality multipliers must be ≥ 0
  }
  res = std::max(res, work_.cwiseAbs().maxCoeff());
  if (m_ > 0) {
    rowWork_.noalias() = p.A * x;
    rowWork_ -= p.b;
    res = std::max(res, rowWork_.cwiseAbs().maxCoeff());
  }
  for (int i = 0; i < n_; ++i) res = std::max({res, p.lower[i] - x[i], x[i] - p.upper[i]});
  return res;
}

// Warm start: factorise the working set {equalities, previous active bounds} in one pass, solve
// for its multipliers u (RᵀR u = −slack at x₀) and iterate x = x₀ + J₁ R u; drop the bound with
// the most negative multiplier until none is negative. On return active_, u_, x, J_, R_ describe
// a dual-feasible start. Returns false (and leaves the cold start state) if an equality is
// dependent on the ones before it.
bool QPSolver::installWarmStart(const QPProblem& p, double tol) {
  QPResult& out = result_;
  const Eigen::VectorXd& x0 = out.x;  // the unconstrained minimum on entry
  auto add = [&](int id) {
    const int q = static_cast<int>(active_.size());
    if (q >= n_) return false;
    normal(p, id, s_);
    d_.noalias() = J_.transpose() * s_;
    if (d_.tail(n_ - q).norm() <= 1e-10 * (1.0 + d_.norm())) return false;  // dependent on the set
    addToFactorisation();
    active_.push_back(id);
    return true;
  };
  for (int j = 0; j < m_; ++j) {
    if (add(j)) continue;
    active_.clear();
    J_.setIdentity();
    llt_.matrixU().solveInPlace(J_);
    R_.setZero();
    return false;
  }
  for (int id : warmBounds_) add(id);  // a dependent bound is left out
  // z_ keeps x₀ while the working set shrinks.
  z_ = x0;
  for (;;) {
    const int q = static_cast<int>(active_.size());
    for (int k = 0; k < q; ++k) r_[k] = -slack(p, active_[k], z_);
    const auto Rq = R_.topLeftCorner(q, q).triangularView<Eigen::Upper>();
    Rq.transpose().solveInPlace(r_.head(q));
    Rq.solveInPlace(r_.head(q));
    int worst = -1;
    double most = -tol;
    for (int k = m_; k < q; ++k)
      if (r_[k] < most) most = r_[k], worst = k;
    if (worst < 0) {
      u_.head(q) = r_.head(q);
      work_.head(q).noalias() = Rq * r_.head(q);
      out.x = z_;
      out.x.noalias() += J_.leftCols(q) * work_.head(q);
      out.warmBounds = q - m_;
      return true;
    }
    dropFromFactorisation(worst);
    ++out.iterations;
  }
}

const QPResult& QPSolver::solve(const QPProblem& p, int maxIterations, QPStart start) {
  QPResult& out = result_;
  out.iterations = 0;
  active_.clear();
  for (int j = 0; j < m_; ++j) eqSign_[j] = 1.0;

  // Unconstrained minimum, and J = L⁻ᵀ with H = L Lᵀ.
  llt_.compute(p.H);
  if (llt_.info() != Eigen::Success) {
    out.status = QPStatus::NotPositiveDefinite;
    out.x.setZero();
    out.kktResidual = kInf;
    return out;
  }
  J_.setIdentity();
  llt_.matrixU().solveInPlace(J_);  // J = U⁻¹ = L⁻ᵀ
  R_.setZero();
  out.x = llt_.solve(-p.g);
  const double tol = 1e-11 * (1.0 + p.g.cwiseAbs().maxCoeff() + p.H.cwiseAbs().maxCoeff());

  int nextEquality = 0;
  out.warmBounds = 0;
  if (start == QPStart::Warm && !warmBounds_.empty() && installWarmStart(p, tol)) nextEquality = m_;
  for (;;) {
    // Step 1: the next constraint to satisfy: equalities first, then the most violated bound.
    int pId = -1;
    if (nextEquality < m_) {
      pId = nextEquality++;
      if (p.A.row(pId).dot(out.x) - p.b[pId] > 0) eqSign_[pId] = -1.0;
    } else {
      double worst = -tol;
      for (int i = 0; i < n_; ++i) {
        const double sl = out.x[i] - p.lower[i], su = p.upper[i] - out.x[i];
        if (sl < worst) { worst = sl; pId = m_ + i; }
        if (su < worst) { worst = su; pId = m_ + n_ + i; }
      }
      if (pId < 0) break;  // every constraint holds: optimal
    }
    double uNew = 0;

    // Step 2: move toward satisfying p, dropping active bounds whose multiplier reaches 0.
    for (;;) {
      if (++out.iterations > maxIterations) {
        out.status = QPStatus::IterationLimit;
        out.kktResidual = kkt(p);
        return out;
      }
      const int q = static_cast<int>(active_.size());
      normal(p, pId, s_);
      d_.noalias() = J_.transpose() * s_;
      z_.noalias() = J_.rightCols(n_ - q) * d_.tail(n_ - q);
      if (q > 0) {
        r_.head(q) = d_.head(q);
        R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(r_.head(q));
      }
      // Partial step: the first active inequality whose multiplier would reach zero.
      double t1 = kInf;
      int k = -1;
      for (int j = 0; j < q; ++j) {
        if (active_[j] < m_ || r_[j] <= 1e-14) continue;
        const double ratio = u_[j] / r_[j];
        if (ratio < t1) { t1 = ratio; k = j; }
      }
      // Full step: satisfies constraint p exactly.
      const double zn = z_.dot(s_);
      const double sp = slack(p, pId, out.x);
      const double t2 = std::abs(zn) > 1e-14 ? -sp / zn : kInf;
      const double t = std::min(t1, t2);
      if (t == kInf && pId < m_ && std::abs(sp) <= tol) break;  // a redundant, satisfied equality
      if (t == kInf) {
        out.status = QPStatus::Infeasible;
        out.kktResidual = kkt(p);
        return out;
      }
      for (int j = 0; j < q; ++j) u_[j] -= t * r_[j];
      uNew += t;
      if (t2 == kInf) {  // no primal step possible: only the multipliers move
        dropFromFactorisation(k);
        continue;
      }
      out.x += t * z_;
      if (t == t2) {  // p is satisfied: it joins the active set
        addToFactorisation();
        active_.push_back(pId);
        u_[q] = uNew;
        break;
      }
      dropFromFactorisation(k);
    }
  }

  out.status = QPStatus::Optimal;
  warmBounds_.clear();
  for (int id : active_)
    if (id >= m_) warmBounds_.push_back(id);
  work_.noalias() = p.H * out.x;
  out.objective = 0.5 * out.x.dot(work_) + p.g.dot(out.x);
  out.lambda.setZero();
  out.boundMultiplier.setZero();
  for (size_t k = 0; k < active_.size(); ++k) {
    const int id = active_[k];
    if (id < m_) out.lambda[id] = eqSign_[id] * u_[k];
    else if (id < m_ + n_) out.boundMultiplier[id - m_] = u_[k];
    else out.boundMultiplier[id - m_ - n_] = -u_[k];
  }
  out.kktResidual = kkt(p);
  return out;
}

}  // namespace myoknee::solve
