// The dual solver of the EMG-assisted frame's local model (solve/low_rank_box_qp.h): on random
// problems of the frames' sizes (up to 40 muscles, 1–6 DoFs, tracked and untracked muscles,
// weights over six decades) its solution meets the first-order conditions of the primal (the
// subdifferential of the |·| terms included), its objective is at or below the dense QP's (QPSolver
// on the split form e − t = p − n, where that answer lies in the box), and its distance from the
// QP's answer is what strong convexity allows for the objective gap.
#include "myoknee/solve/low_rank_box_qp.h"
#include "myoknee/solve/qp.h"
#include "figures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

using namespace myoknee;

namespace {

double primal(const solve::LowRankBoxQPProblem& p, const Eigen::VectorXd& x) {
  double f = p.alpha * (p.c - p.M * x).squaredNorm();
  for (Eigen::Index k = 0; k < x.size(); ++k)
    f += 0.5 * p.D[k] * x[k] * x[k] + p.g[k] * x[k] + p.gamma[k] * std::abs(x[k] - p.target[k]);
  return f;
}

/// The largest distance of 0 from the projected subdifferential at x (0 at the minimiser).
double stationarity(const solve::LowRankBoxQPProblem& p, const Eigen::VectorXd& x) {
  const Eigen::VectorXd smooth = 2 * p.alpha * p.M.transpose() * (p.M * x - p.c) + p.D.cwiseProduct(x) + p.g;
  double worst = 0;
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    // The subdifferential of the kink term: γ·sign(x − t), or [−γ, γ] at the kink.
    double lo = smooth[k], hi = smooth[k];
    const double d = x[k] - p.target[k];
    if (p.gamma[k] > 0) {
      if (std::abs(d) <= 1e-12) lo -= p.gamma[k], hi += p.gamma[k];
      else lo = hi = smooth[k] + (d > 0 ? p.gamma[k] : -p.gamma[k]);
    }
    // At a bound the normal cone adds (−∞, 0] (lower) or [0, ∞) (upper).
    if (x[k] <= p.lower[k] + 1e-15) lo = -1e300;
    if (x[k] >= p.upper[k] - 1e-15) hi = 1e300;
    const double distance = (lo > 0) ? lo : (hi < 0 ? -hi : 0.0);
    worst = std::max(worst, distance);
  }
  return worst;
}

}  // namespace

TEST(LowRankBoxQP, MeetsTheFirstOrderConditionsAndEqualsTheDenseQP) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> normal;
  double worstStationarity = 0, worstObjective = 0, worstX = 0;
  int maxIterations = 0, failed = 0, qpOutside = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 40, m = 1 + trial % 6, tracked = trial % 3 == 0 ? 0 : n * 3 / 4;
    solve::LowRankBoxQPProblem p(n, m);
    p.alpha = std::pow(10.0, trial % 7 - 3);
    const double force = 100 * std::pow(10.0, trial % 3);  // moment arm × dF/de [N·m per unit excitation]
    for (int i = 0; i < m; ++i)
      for (int k = 0; k < n; ++k) p.M(i, k) = 0.05 * force * normal(rng);
    for (int i = 0; i < m; ++i) p.c[i] = 0.05 * force * n * 0.3 * normal(rng);
    for (int k = 0; k < n; ++k) {
      p.D[k] = std::pow(10.0, 2 * unit(rng) - 1);
      p.g[k] = normal(rng);
      p.gamma[k] = k < tracked ? std::pow(10.0, 2 * unit(rng) - 1) : 0.0;
      p.target[k] = k < tracked ? unit(rng) : 0.0;
    }
    solve::LowRankBoxQP dual(n, m);
    Eigen::VectorXd x(n);
    const auto& r = dual.solve(p, x);
    failed += r.converged ? 0 : 1;
    if (!r.converged) continue;  // the frame solver then solves the dense QP instead
    maxIterations = std::max(maxIterations, r.iterations);
    const double scale = 1 + std::abs(primal(p, x));
    worstStationarity = std::max(worstStationarity, stationarity(p, x) / (1 + p.c.cwiseAbs().maxCoeff() * p.M.cwiseAbs().maxCoeff() * p.alpha));
    EXPECT_NEAR(r.objective, primal(p, x), 1e-10 * scale);

    // The dense QP of the split form, as the frame solver built it before: x = [e; p; n].
    const int nt = tracked, nq = n + 2 * nt;
    solve::QPProblem q;
    q.H = Eigen::MatrixXd::Zero(nq, nq);
    q.H.topLeftCorner(n, n) = 2 * p.alpha * p.M.transpose() * p.M;
    for (int k = 0; k < n; ++k) q.H(k, k) += p.D[k];
    const double eps = 1e-9;
    for (int k = n; k < nq; ++k) q.H(k, k) = eps;
    q.g = Eigen::VectorXd::Zero(nq);
    q.g.head(n) = -2 * p.alpha * p.M.transpose() * p.c + p.g;
    q.A = Eigen::MatrixXd::Zero(nt, nq);
    q.b = Eigen::VectorXd::Zero(nt);
    for (int k = 0; k < nt; ++k) {
      q.g[n + k] = q.g[n + nt + k] = p.gamma[k];
      q.A(k, k) = 1, q.A(k, n + k) = -1, q.A(k, n + nt + k) = 1;
      q.b[k] = p.target[k];
    }
    q.lower = Eigen::VectorXd::Zero(nq);
    q.upper = Eigen::VectorXd::Ones(nq);
    solve::QPSolver dense(nq, nt);
    const auto& qr = dense.solve(q);
    ASSERT_EQ(qr.status, solve::QPStatus::Optimal) << "trial " << trial;
    const Eigen::VectorXd xq = qr.x.head(n);
    // The dual solves the exact problem; the QP a regularised one: the dual's value is at or below.
    // Where the dense QP's answer leaves the box (by round-off, on the ill-conditioned problems
    // with α·‖M‖² up to 2.5e8) it is no reference.
    if ((xq - q.lower.head(n)).minCoeff() < -1e-9 || (q.upper.head(n) - xq).minCoeff() < -1e-9) {
      ++qpOutside;
      continue;
    }
    worstObjective = std::max(worstObjective, (r.objective - primal(p, xq)) / scale);
    worstX = std::max(worstX, (x - xq).cwiseAbs().maxCoeff());
    // Strong convexity (modulus min D) bounds the distance from the minimiser by the objective gap.
    EXPECT_LE(0.5 * p.D.minCoeff() * (x - xq).squaredNorm(), std::max(primal(p, xq) - r.objective, 0.0) + 1e-9 * scale) << "trial " << trial;
  }
  std::printf("300 problems: %d not converged (the frame solver then solves the dense QP), at most %d Newton iterations; "
              "stationarity %.2e (relative); against the dense QP where its answer is in the box (%d are not): objective − "
              "the QP's %.2e (relative), largest |x − x_QP| %.2e\n",
              failed, maxIterations, worstStationarity, qpOutside, worstObjective, worstX);
  MYOKNEE_FIGURE("not_converged", failed);
  MYOKNEE_FIGURE("dense_qp_outside_the_box", qpOutside);
  MYOKNEE_FIGURE("max_newton_iterations", maxIterations);
  MYOKNEE_FIGURE("stationarity", worstStationarity);
  MYOKNEE_FIGURE("objective_above_dense_qp", worstObjective);
  MYOKNEE_FIGURE("max_x_difference", worstX);
  EXPECT_LE(failed, 1);
  EXPECT_LE(worstStationarity, 3e-7);
  EXPECT_LE(worstObjective, 1e-12);
}
