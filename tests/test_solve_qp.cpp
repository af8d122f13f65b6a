// The active-set QP solver against IPOPT and against analytic solutions; KKT conditions.
#include "myoknee/solve/ipopt_qp.h"
#include "myoknee/solve/qp.h"
#include "figures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace myoknee::solve;

namespace {

/// A random feasible QP of n variables and m equalities: H = diagonal (as static optimisation)
/// or dense SPD; bounds [lo, hi]; b = A x* for an x* inside the bounds so the problem is feasible.
QPProblem randomQP(std::mt19937& rng, int n, int m, bool diagonal) {
  std::uniform_real_distribution<double> u(-1, 1), pos(0.1, 2.0);
  QPProblem p;
  if (diagonal) {
    p.H = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) p.H(i, i) = pos(rng);
  } else {
    Eigen::MatrixXd B(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) B(i, j) = u(rng);
    p.H = B * B.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
  }
  p.g.resize(n);
  for (int i = 0; i < n; ++i) p.g[i] = 2 * u(rng);
  p.A.resize(m, n);
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) p.A(j, i) = u(rng);
  p.lower = Eigen::VectorXd::Constant(n, 0.01);  // like activations: [a_min, 1]
  p.upper = Eigen::VectorXd::Constant(n, 1.0);
  Eigen::VectorXd xStar(n);
  for (int i = 0; i < n; ++i) xStar[i] = 0.01 + 0.99 * (0.5 + 0.5 * u(rng));
  p.b = p.A * xStar;
  return p;
}

}  // namespace

TEST(QP, MatchesIpoptOnRandomFeasibleProblems) {
  std::mt19937 rng(42);
  double worstX = 0, worstObjective = 0, worstKkt = 0;
  int maxIterations = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 10 + trial % 5 * 15;  // 10 … 70 variables
    const int m = std::min(2 + trial % 4 * 4, n / 2);  // 2 … 14 equalities (fewer than variables, as in SO)
    const QPProblem p = randomQP(rng, n, m, trial % 2 == 0);
    QPSolver solver(n, m);
    const QPResult ours = solver.solve(p);
    const QPResult ipopt = solveQPWithIpopt(p, 1e-12);
    ASSERT_EQ(ours.status, QPStatus::Optimal) << "trial " << trial << ": " << toString(ours.status);
    ASSERT_EQ(ipopt.status, QPStatus::Optimal) << "trial " << trial;
    worstX = std::max(worstX, (ours.x - ipopt.x).cwiseAbs().maxCoeff());
    worstObjective = std::max(worstObjective, std::abs(ours.objective - ipopt.objective) / (1 + std::abs(ipopt.objective)));
    worstKkt = std::max(worstKkt, ours.kktResidual);
    maxIterations = std::max(maxIterations, ours.iterations);
    // Bounds hold exactly and the multipliers have the sign of their bound.
    for (int i = 0; i < n; ++i) {
      EXPECT_GE(ours.x[i], p.lower[i] - 1e-12);
      EXPECT_LE(ours.x[i], p.upper[i] + 1e-12);
      if (ours.boundMultiplier[i] > 0) EXPECT_NEAR(ours.x[i], p.lower[i], 1e-10);
      if (ours.boundMultiplier[i] < 0) EXPECT_NEAR(ours.x[i], p.upper[i], 1e-10);
    }
  }
  std::printf("40 random QPs: max |x - x_ipopt| %.2e, max rel objective diff %.2e, max KKT residual %.2e, max %d active-set changes\n",
              worstX, worstObjective, worstKkt, maxIterations);
  // Achieved 3.6e-10, 4.7e-12, 8.4e-14 (Ipopt's own tolerance bounds the first two).
  EXPECT_LT(worstX, 2e-9);
  EXPECT_LT(worstObjective, 5e-11);
  EXPECT_LT(worstKkt, 5e-13);
}

TEST(QP, TwoMuscleStaticOptimisationHasTheAnalyticSolution) {
  // min a1² + a2² s.t. r1 F1 a1 + r2 F2 a2 = τ: a_i = τ c_i / (c1² + c2²), c_i = r_i F_i.
  const double c1 = 0.05 * 3000, c2 = 0.03 * 1500, tau = 60;
  QPProblem p;
  p.H = 2 * Eigen::MatrixXd::Identity(2, 2);
  p.g = Eigen::VectorXd::Zero(2);
  p.A.resize(1, 2);
  p.A << c1, c2;
  p.b = Eigen::VectorXd::Constant(1, tau);
  p.lower = Eigen::VectorXd::Zero(2);
  p.upper = Eigen::VectorXd::Ones(2);
  QPSolver solver(2, 1);
  const QPResult r = solver.solve(p);
  ASSERT_EQ(r.status, QPStatus::Optimal);
  const double s = c1 * c1 + c2 * c2;
  EXPECT_NEAR(r.x[0], tau * c1 / s, 1e-12);
  EXPECT_NEAR(r.x[1], tau * c2 / s, 1e-12);
  // A moment for which the stronger muscle saturates: a1 = 1 at its bound, a2 carries the rest.
  p.b[0] = 180;  // unconstrained a1 = 180 c1 / s = 1.10
  const QPResult sat = solver.solve(p);
  ASSERT_EQ(sat.status, QPStatus::Optimal);
  EXPECT_NEAR(sat.x[0], 1.0, 1e-12);
  EXPECT_NEAR(sat.x[1], (180 - c1) / c2, 1e-12);
  EXPECT_EQ(sat.boundMultiplier[1], 0.0);    // a2 is between its bounds
  EXPECT_LT(sat.boundMultiplier[0], 0.0);  // active upper bound
}

TEST(QP, AMomentTheMusclesCannotProduceIsInfeasible) {
  QPProblem p;
  p.H = Eigen::MatrixXd::Identity(2, 2);
  p.g = Eigen::VectorXd::Zero(2);
  p.A.resize(1, 2);
  p.A << 10, 20;
  p.b = Eigen::VectorXd::Constant(1, 100);  // needs a > 1
  p.lower = Eigen::VectorXd::Zero(2);
  p.upper = Eigen::VectorXd::Ones(2);
  QPSolver solver(2, 1);
  const QPResult r = solver.solve(p);
  EXPECT_EQ(r.status, QPStatus::Infeasible);
}

TEST(QP, NonPositiveDefiniteHessianIsReported) {
  QPProblem p;
  p.H = Eigen::MatrixXd::Identity(2, 2);
  p.H(1, 1) = -1;
  p.g = Eigen::VectorXd::Zero(2);
  p.A.resize(0, 2);
  p.b.resize(0);
  p.lower = Eigen::VectorXd::Zero(2);
  p.upper = Eigen::VectorXd::Ones(2);
  QPSolver solver(2, 0);
  EXPECT_EQ(solver.solve(p).status, QPStatus::NotPositiveDefinite);
}

TEST(QP, WarmStartFromThePreviousActiveSetGivesTheColdSolution) {
  // A sequence of slowly changing problems, as frames of a trial: b moves a little each frame.
  std::mt19937 rng(11);
  const int n = 40, m = 6;
  QPProblem p = randomQP(rng, n, m, true);
  p.lower.setConstant(0.01);
  const Eigen::VectorXd b0 = p.b;
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::VectorXd drift(m);
  for (int j = 0; j < m; ++j) drift[j] = 0.5 * u(rng);
  QPSolver cold(n, m), warm(n, m);
  int coldIterations = 0, warmIterations = 0;
  double worst = 0;
  for (int frame = 0; frame < 50; ++frame) {
    p.b = b0 + std::sin(0.1 * frame) * drift;
    const QPResult c = cold.solve(p);
    const QPResult w = warm.solve(p, 500, QPStart::Warm);
    ASSERT_EQ(c.status, QPStatus::Optimal) << frame;
    ASSERT_EQ(w.status, QPStatus::Optimal) << frame;
    worst = std::max(worst, (c.x - w.x).cwiseAbs().maxCoeff());
    EXPECT_LT(w.kktResidual, 1e-8);
    coldIterations += c.iterations;
    warmIterations += w.iterations;
  }
  std::printf("50 drifting QPs (n %d, m %d): active-set changes cold %d, warm %d; max |x_warm - x_cold| %.2e\n", n, m,
              coldIterations, warmIterations, worst);
  MYOKNEE_FIGURE("cold_changes", coldIterations);
  MYOKNEE_FIGURE("warm_changes", warmIterations);
  MYOKNEE_FIGURE("max_difference", worst);
  EXPECT_LT(worst, 1e-13);  // 1.1e-14
  EXPECT_LT(10 * warmIterations, coldIterations);  // the previous working set is reused, not rebuilt step by step (39 vs 1487)
}
