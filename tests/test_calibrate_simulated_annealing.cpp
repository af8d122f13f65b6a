// Simulated annealing on functions with known minima: a shifted quadratic, Rastrigin's
// multimodal function (global minimum 0 at the origin among ~120 local minima in the box) and a
// minimum on a bound; reproducibility for a fixed seed.
#include "myoknee/calibrate/simulated_annealing.h"
#include "figures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace myoknee::calibrate;

TEST(SimulatedAnnealing, FindsTheMinimumOfAShiftedQuadratic) {
  Eigen::VectorXd c(5);
  c << 0.3, -1.2, 2.0, 0.0, -0.7;
  long calls = 0;
  const Objective f = [&](const Eigen::VectorXd& x) {
    ++calls;
    return (x - c).squaredNorm();
  };
  SimulatedAnnealingSettings s;
  s.T = 10;
  s.epsilon = 1e-8;
  const auto r = simulatedAnnealing(f, Eigen::VectorXd::Zero(5), Eigen::VectorXd::Constant(5, -3),
                                    Eigen::VectorXd::Constant(5, 3), s);
  std::printf("quadratic 5-D: f = %.3g, |x − c|∞ = %.3g after %ld evaluations, %d stages\n", r.f,
              (r.x - c).cwiseAbs().maxCoeff(), r.evaluations, r.stages);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.evaluations, calls);
  MYOKNEE_FIGURE("f", r.f);
  MYOKNEE_FIGURE("max_error", (r.x - c).cwiseAbs().maxCoeff());
  MYOKNEE_FIGURE("evaluations", r.evaluations);
  EXPECT_LT((r.x - c).cwiseAbs().maxCoeff(), 1e-5);  // 2.5e-6
  EXPECT_LT(r.f, 1e-10);                             // 1.1e-11
}

TEST(SimulatedAnnealing, EscapesTheLocalMinimaOfRastrigin) {
  const double pi = 3.14159265358979323846;
  const Objective f = [&](const Eigen::VectorXd& x) {
    double v = 10.0 * static_cast<double>(x.size());
    for (Eigen::Index i = 0; i < x.size(); ++i) v += x[i] * x[i] - 10 * std::cos(2 * pi * x[i]);
    return v;
  };
  SimulatedAnnealingSettings s;
  s.T = 100;
  s.rt = 0.5;
  s.NS = 20;
  s.NT = 10;
  s.epsilon = 1e-6;
  Eigen::VectorXd x0(2);
  x0 << 4.5, -3.5;  // next to a local minimum with f ≈ 32
  const auto r = simulatedAnnealing(f, x0, Eigen::VectorXd::Constant(2, -5.12), Eigen::VectorXd::Constant(2, 5.12), s);
  std::printf("Rastrigin 2-D from (4.5, -3.5): f = %.3g at (%.4f, %.4f) after %ld evaluations\n", r.f, r.x[0], r.x[1],
              r.evaluations);
  MYOKNEE_FIGURE("f", r.f);
  EXPECT_LT(r.f, 2e-9);                        // 2.1e-10
  EXPECT_LT(r.x.cwiseAbs().maxCoeff(), 1e-5);
}

TEST(SimulatedAnnealing, RespectsBoundsAndIsReproducible) {
  // Minimum of (x + 2)² on [0, 1] is at the bound x = 0.
  const Objective f = [](const Eigen::VectorXd& x) {
    for (Eigen::Index i = 0; i < x.size(); ++i) EXPECT_TRUE(x[i] >= 0 && x[i] <= 1) << x[i];
    return (x.array() + 2).square().sum();
  };
  SimulatedAnnealingSettings s;
  s.epsilon = 1e-10;
  const Eigen::VectorXd lo = Eigen::VectorXd::Zero(3), hi = Eigen::VectorXd::Ones(3);
  const auto a = simulatedAnnealing(f, Eigen::VectorXd::Constant(3, 0.5), lo, hi, s);
  const auto b = simulatedAnnealing(f, Eigen::VectorXd::Constant(3, 0.5), lo, hi, s);
  EXPECT_LT(a.x.maxCoeff(), 1e-4);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.x, b.x);
  s.seed = 7;
  const auto c = simulatedAnnealing(f, Eigen::VectorXd::Constant(3, 0.5), lo, hi, s);
  EXPECT_LT(c.x.maxCoeff(), 1e-4);
}

// An exact budget is never exceeded (issue 29: --max-evaluations 300 ran 11,026 evaluations, a whole
// temperature stage of NT·NS·n = 5·15·147 plus the first, because it was checked between stages
// only, CEINMS's rule, which stays that of a CEINMS calibration XML's maxNoEval); a budget that
// ends a stage early leaves the run unconverged, with the best point so far.
TEST(SimulatedAnnealing, StopsWhenTheBudgetIsSpentWithinAStage) {
  long calls = 0;
  const Objective f = [&](const Eigen::VectorXd& x) {
    ++calls;
    return x.squaredNorm();
  };
  SimulatedAnnealingSettings s;  // NS 15, NT 5: a stage of 75·147 = 11,025 evaluations
  s.budget = SimulatedAnnealingSettings::Budget::exact;
  const Eigen::Index n = 147;
  for (long budget : {1L, 2L, 300L, 11026L, 11027L}) {
    calls = 0;
    s.maxNoEval = budget;
    const auto r = simulatedAnnealing(f, Eigen::VectorXd::Constant(n, 0.5), Eigen::VectorXd::Constant(n, -1), Eigen::VectorXd::Constant(n, 1), s);
    EXPECT_EQ(r.evaluations, budget);
    EXPECT_EQ(calls, budget);
    EXPECT_FALSE(r.converged);
    EXPECT_LE(r.f, 147 * 0.25);
    EXPECT_EQ(r.stages, budget <= 1 ? 0 : budget <= 11026 ? 1 : 2);
  }
}

// CEINMS's rule (a calibration XML's maxNoEval, the default): checked at the end of a stage.
TEST(SimulatedAnnealing, CeinmsBudgetIsCheckedAtTheEndOfAStage) {
  const Objective f = [](const Eigen::VectorXd& x) { return x.squaredNorm(); };
  SimulatedAnnealingSettings s;
  s.maxNoEval = 300;
  const auto r = simulatedAnnealing(f, Eigen::VectorXd::Constant(147, 0.5), Eigen::VectorXd::Constant(147, -1), Eigen::VectorXd::Constant(147, 1), s);
  EXPECT_EQ(r.evaluations, 11026);
  EXPECT_EQ(r.stages, 1);
}
