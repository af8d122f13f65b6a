// One EMG-assisted frame on a synthetic two-joint, six-muscle problem: the muscle chain
// (activation, elastic-tendon equilibrium), the objective, and the Gauss–Newton SQP solver
// against simulated annealing and against a problem whose answer is known.
#include "myoknee/calibrate/simulated_annealing.h"
#include "myoknee/solve/emg_assisted_frame.h"
#include "figures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace myoknee;
using namespace myoknee::solve;

namespace {

struct Synthetic {
  muscle::CeinmsCurves curves = muscle::CeinmsCurves::defaults();
  std::vector<EmgAssistedMuscle> muscles;
  EmgAssistedFrameInput in{6, 2};

  Synthetic() {
    const double f0[] = {1200, 800, 1500, 600, 900, 2000};
    const double r[2][6] = {{0.04, -0.03, 0.05, 0.0, -0.02, 0.03}, {0.0, 0.02, -0.04, 0.03, 0.05, -0.02}};
    for (int j = 0; j < 6; ++j) {
      EmgAssistedMuscle m;
      m.name = "m" + std::to_string(j);
      m.mtu.optimalFibreLength = 0.08 + 0.01 * j;
      m.mtu.tendonSlackLength = 0.20 + 0.02 * j;
      m.mtu.pennationAngleAtOptimal = 0.05 * j;
      m.mtu.maxIsometricForce = f0[j];
      m.filter = muscle::makeActivationFilter(-0.5, -0.5);
      m.shapeFactor = -1;
      muscles.push_back(m);
      in.lmt[j] = m.mtu.tendonSlackLength * 1.01 + m.mtu.optimalFibreLength * (0.95 + 0.02 * j);
      in.previousFibreLength[j] = m.mtu.optimalFibreLength;
      for (int k = 0; k < 2; ++k) in.momentArm(k, j) = r[k][j];
    }
    in.tauId << 30, -12;
    // EMG on muscles 0, 2, 4; a filter history of one accepted frame at e = 0.2.
    for (int j : {0, 2, 4}) in.emg[j] = 0.1 + 0.1 * j, in.tracked[j] = 1;
    for (auto& s : in.neural) s = {0.2, 0.2, 0.2, 0.2, 3};
    in.dt = 1.0 / 120;
  }
};

double saObjective(const Synthetic& p, const EmgAssistedWeights& w, const std::vector<int>& freeIdx, const Eigen::VectorXd& base,
                   const Eigen::VectorXd& x, EmgAssistedEvaluation& ev) {
  Eigen::VectorXd e = base;
  for (size_t k = 0; k < freeIdx.size(); ++k) e[freeIdx[k]] = x[static_cast<Eigen::Index>(k)];
  return calcEmgAssistedObjective(p.curves, p.muscles, p.in, w, e, ev);
}

}  // namespace

TEST(EmgAssistedFrame, MuscleChainIsInEquilibriumAndForceGrowsWithExcitation) {
  Synthetic p;
  double previous = -1;
  for (double e : {0.0, 0.1, 0.3, 0.6, 1.0}) {
    const EmgAssistedMuscleState s = calcEmgAssistedMuscle(p.curves, p.muscles[2], p.in, 2, e);
    // Activation dynamics from the history: u = α e − β1 u1 − β2 u2 with u1 = u2 = 0.2.
    const auto& f = p.muscles[2].filter;
    EXPECT_NEAR(s.neural, f.alpha * e - f.beta1 * 0.2 - f.beta2 * 0.2, 1e-12);
    EXPECT_NEAR(s.activation, muscle::exponentialActivation(s.neural, -1), 1e-12);
    // Tendon force equals fibre force along the tendon at the returned fibre length.
    const double vm = (s.fibreLength - p.in.previousFibreLength[2]) / p.in.dt;
    const double fibre = muscle::ceinmsFibreForce(p.curves, p.muscles[2].mtu, s.activation, s.fibreLength, vm).force;
    EXPECT_TRUE(s.bracketed);
    EXPECT_NEAR(s.force, fibre, 1e-6);
    EXPECT_GT(s.force, previous);
    previous = s.force;
  }
  // Steady start: the filter at rest, u = e.
  p.in.steadyStart = true;
  EXPECT_NEAR(calcEmgAssistedMuscle(p.curves, p.muscles[2], p.in, 2, 0.4).neural, 0.4, 1e-15);
}

TEST(EmgAssistedFrame, RecoversConsistentEmgExactly) {
  // τ_ID produced by known excitations; all muscles tracked, β = 0: the optimum is e = ẽ, f = 0.
  Synthetic p;
  Eigen::VectorXd eTrue(6);
  eTrue << 0.3, 0.15, 0.5, 0.25, 0.4, 0.2;
  EmgAssistedEvaluation ev(6, 2);
  for (int j = 0; j < 6; ++j) p.in.tracked[j] = 1, p.in.emg[j] = eTrue[j];
  EmgAssistedWeights w{1, 0, 10};
  calcEmgAssistedObjective(p.curves, p.muscles, p.in, w, eTrue, ev);
  p.in.tauId = ev.tau;
  EmgAssistedFrameSolver solver(p.curves, p.muscles, 2, 6, 6);
  Eigen::VectorXd e = Eigen::VectorXd::Constant(6, 0.5);
  const EmgAssistedFrameReport rep = solver.solve(p.in, w, EmgAssistedSolverSettings{}, e);
  std::printf("consistent EMG: %s in %d iterations, f = %.3g, max |e − ẽ| = %.2e\n", toString(rep.status),
              rep.iterations, rep.objective, (e - eTrue).cwiseAbs().maxCoeff());
  MYOKNEE_FIGURE("max_difference", (e - eTrue).cwiseAbs().maxCoeff());
  EXPECT_EQ(rep.status, SolveStatus::Converged);
  EXPECT_LT((e - eTrue).cwiseAbs().maxCoeff(), 1e-9);  // 1.8e-10
  EXPECT_LT(rep.maxTorqueError, 1e-3);
}

TEST(EmgAssistedFrame, GradientSolverReachesTheSimulatedAnnealingObjective) {
  Synthetic p;
  const EmgAssistedWeights w;  // α 1, β 5, γ 10
  for (const bool hybrid : {false, true}) {
    // Hybrid: EMG muscles fixed at their EMG, not tracked.
    std::vector<int> freeIdx;
    int nTracked = 0;
    for (int j = 0; j < 6; ++j) {
      const bool emg = !std::isnan(p.in.emg[j]);
      p.in.free[j] = (!hybrid || !emg) ? 1 : 0;
      p.in.tracked[j] = (!hybrid && emg) ? 1 : 0;
      p.in.fixed[j] = emg ? p.in.emg[j] : 0.0;
      if (p.in.free[j]) freeIdx.push_back(j);
      nTracked += p.in.tracked[j];
    }
    EmgAssistedFrameSolver solver(p.curves, p.muscles, 2, static_cast<int>(freeIdx.size()), nTracked);
    Eigen::VectorXd e = Eigen::VectorXd::Constant(6, 0.1);
    const EmgAssistedFrameReport rep = solver.solve(p.in, w, EmgAssistedSolverSettings{}, e);
    ASSERT_EQ(rep.status, SolveStatus::Converged);

    // First-order optimality by probing: no feasible coordinate step lowers f.
    EmgAssistedEvaluation ev(6, 2);
    for (int j : freeIdx)
      for (double h : {1e-4, -1e-4}) {
        Eigen::VectorXd q = e;
        q[j] = std::clamp(q[j] + h, 0.0, 1.0);
        EXPECT_GE(calcEmgAssistedObjective(p.curves, p.muscles, p.in, w, q, ev), rep.objective - 1e-7) << j;
      }

    calibrate::SimulatedAnnealingSettings sa;  // CEINMS per-frame settings, tighter ε
    sa.epsilon = 1e-6;
    sa.T = 20;
    const Eigen::Index n = static_cast<Eigen::Index>(freeIdx.size());
    const auto r = calibrate::simulatedAnnealing(
        [&](const Eigen::VectorXd& x) { return saObjective(p, w, freeIdx, e, x, ev); }, Eigen::VectorXd::Constant(n, 0.1),
        Eigen::VectorXd::Zero(n), Eigen::VectorXd::Ones(n), sa);
    std::printf("%s: gradient f = %.6f (%d iterations, torque error %.3g N·m); SA f = %.6f (%ld evaluations)\n",
                hybrid ? "hybrid" : "assisted", rep.objective, rep.iterations, rep.maxTorqueError, r.f, r.evaluations);
    const std::string key = hybrid ? "hybrid" : "assisted";
    MYOKNEE_FIGURE(key + "_gradient_f", rep.objective);
    MYOKNEE_FIGURE(key + "_gradient_iterations", rep.iterations);
    MYOKNEE_FIGURE(key + "_sa_f", r.f);
    MYOKNEE_FIGURE(key + "_sa_evaluations", r.evaluations);
    EXPECT_LE(rep.objective, r.f + 1e-6 * (1 + r.f));
    EXPECT_NEAR(rep.objective, r.f, 1e-6 * (1 + r.f));  // the same to the 6 decimals printed
  }
}

TEST(EmgAssistedFrame, RigidTendonForceIsActivationTimesTheFramesForcePerActivation) {
  // The seed's muscle: F = a·forcePerActivation, whatever the MTU length and fibre history.
  Synthetic p;
  p.in.muscleForce = EmgAssistedMuscleForce::RigidTendon;
  for (int j = 0; j < 6; ++j) p.in.forcePerActivation[j] = 300.0 * (j + 1), p.in.rigidFibreLength[j] = 0.05 + 0.01 * j, p.in.fibreVelocity[j] = -0.1 * j;
  const auto& f = p.muscles[3].filter;
  for (double e : {0.0, 0.2, 0.7, 1.0}) {
    const EmgAssistedMuscleState s = calcEmgAssistedMuscle(p.curves, p.muscles[3], p.in, 3, e);
    EXPECT_NEAR(s.neural, f.alpha * e - f.beta1 * 0.2 - f.beta2 * 0.2, 1e-12);
    EXPECT_NEAR(s.activation, muscle::exponentialActivation(s.neural, -1), 1e-12);
    EXPECT_NEAR(s.force, s.activation * 1200.0, 1e-9);
    EXPECT_EQ(s.fibreLength, 0.08);
    EXPECT_NEAR(s.fibreVelocity, -0.3, 1e-15);
  }
  // Without activation dynamics a = u = e.
  p.in.activationDynamics = false;
  const EmgAssistedMuscleState s = calcEmgAssistedMuscle(p.curves, p.muscles[3], p.in, 3, 0.35);
  EXPECT_EQ(s.neural, 0.35);
  EXPECT_EQ(s.activation, 0.35);
  EXPECT_NEAR(s.force, 0.35 * 1200.0, 1e-12);
}

TEST(EmgAssistedFrame, RigidTendonWithoutActivationDynamicsIsTheConvexQP) {
  // F = e·F̂ makes f(e) = α‖τ − R·diag(F̂)·e‖² + β‖e‖² a convex QP on [0, 1]⁶ (γ = 0): the SQP must
  // land on the dense QP's minimiser.
  Synthetic p;
  p.in.muscleForce = EmgAssistedMuscleForce::RigidTendon;
  p.in.activationDynamics = false;
  for (int j = 0; j < 6; ++j) p.in.forcePerActivation[j] = 400.0 + 150.0 * j, p.in.tracked[j] = 0;
  p.in.tauId << 45, -20;
  const EmgAssistedWeights w{1, 5, 0};
  Eigen::MatrixXd M = p.in.momentArm;
  for (int j = 0; j < 6; ++j) M.col(j) *= p.in.forcePerActivation[j];
  QPProblem qp;
  qp.H = 2 * w.alpha * M.transpose() * M + 2 * w.beta * Eigen::MatrixXd::Identity(6, 6);
  qp.g = -2 * w.alpha * M.transpose() * p.in.tauId;
  qp.A.resize(0, 6);
  qp.b.resize(0);
  qp.lower = Eigen::VectorXd::Zero(6);
  qp.upper = Eigen::VectorXd::Ones(6);
  QPSolver dense(6, 0);
  const QPResult& ref = dense.solve(qp);
  ASSERT_EQ(ref.status, QPStatus::Optimal);
  EmgAssistedFrameSolver solver(p.curves, p.muscles, 2, 6, 0);
  Eigen::VectorXd e = Eigen::VectorXd::Constant(6, 0.5);
  const EmgAssistedFrameReport rep = solver.solve(p.in, w, EmgAssistedSolverSettings{}, e);
  std::printf("rigid tendon, a = e: %s in %d iterations, max |e − e_QP| = %.2e\n", toString(rep.status), rep.iterations,
              (e - ref.x).cwiseAbs().maxCoeff());
  EXPECT_EQ(rep.status, SolveStatus::Converged);
  EXPECT_LT((e - ref.x).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(rep.objective, ref.objective + w.alpha * p.in.tauId.squaredNorm(), 1e-6 * (1 + rep.objective));
}
