// One COMAK frame (solve/comak_frame_solver.h) on the demo leg's 12-DoF knee, made in code (no data
// files), checked against what does not come from the solver: the equations of motion evaluated
// afresh at its solution (mechanics/equilibrium_residual.h, with Simbody's own mass matrix), the
// bounds, and the report's own account of them.
#include "myoknee/demo/demo_knee.h"
#include "myoknee/demo/demo_model.h"
#include "myoknee/mechanics/equilibrium_residual.h"
#include "myoknee/mechanics/external_loads.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/model/data.h"
#include "myoknee/model/model.h"
#include "myoknee/solve/comak.h"
#include "myoknee/solve/comak_frame_solver.h"
#include "myoknee/solve/comak_problem.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>

using namespace myoknee;

TEST(ComakFrameSolver, ASolvedFrameBalancesTheEquationsOfMotionEvaluatedAfresh) {
  model::ModelSpec legSpec = demo::makeDemoLegSpec();
  demo::addDemoMuscles(legSpec);
  const auto leg = model::compile(legSpec);
  const demo::DemoTrial walk = demo::makeDemoTrial(*leg, 1.0, 100.0);
  const auto knee = model::compile(demo::makeDemoKneeLegSpec());
  const model::Model& m = *knee;
  const mechanics::ExternalLoadSet loads(m, walk.loads);
  // Loaded stance of the demo's walk (0.20–0.22 s), the true kinematics at 6 Hz.
  mechanics::TrialSettings ts;
  ts.lowpassCutoff = 6;
  ts.inverseDynamics = ts.musclePaths = false;
  ts.startTime = 0.20;
  ts.endTime = 0.22;
  const mechanics::Trial trial = mechanics::prepareTrial(m, demo::withSecondaryColumns(m, walk.coordinates), &loads, nullptr, ts);
  ASSERT_EQ(trial.frames(), 3);
  const solve::ComakSettings s = demo::demoKneeComakSettings(m);
  const solve::ComakResult whole = solve::solveComak(m, trial, s);
  ASSERT_EQ(whole.unconverged(), 0);

  // Frame 1 by the frame solver alone, its speeds from frame 0's solution, started at solveComak's
  // solution of frame 1 (from frame 0's, this flat-patella frame stops at the iteration limit with
  // ü 0.48 but a last step of 6e-4, as it does for solveComak's first attempt).
  const solve::detail::ComakProblem p = solve::detail::buildComakProblem(m, trial, s);
  solve::detail::ComakFrameSolver solver(m, p, s);
  const int nm = p.nm(), nr = p.nr(), ns = p.ns(), f = 1;
  const double dt = trial.time[1] - trial.time[0];
  Eigen::VectorXd xPrevious(ns), x(ns), act = whole.activation.row(f).transpose();
  for (int i = 0; i < ns; ++i) {
    xPrevious[i] = whole.q(0, p.secondary[static_cast<size_t>(i)].value);
    x[i] = whole.q(f, p.secondary[static_cast<size_t>(i)].value);
  }
  model::Data data(m);
  data.q = trial.q.row(f).transpose();
  data.qdot = trial.qdot.row(f).transpose();
  data.qddot = trial.qddot.row(f).transpose();
  const solve::ComakFrameReport rep = solver.solve(data, trial, f, dt, xPrevious, x, act);
  std::printf("frame %d alone: %s in %d iterations, ü %.3g, last step %.3g\n", f, solve::toString(rep.status),
              rep.iterations, std::max(rep.maxPrimaryUdotError, rep.maxSecondaryUdotError), rep.lastStep);
  ASSERT_TRUE(rep.converged()) << solve::toString(rep.status);
  EXPECT_GE(rep.residualEvaluations, rep.iterations + 1);
  EXPECT_EQ(rep.jacobianEvaluations, rep.iterations);
  solver.finishFrame(data, f, x, act, false);
  for (int j = 0; j < nm; ++j) {
    EXPECT_EQ(solver.activation()[j], act[j]);  // no activation dynamics: a is the unknown
    EXPECT_GE(act[j], s.defaultLowerBound - 1e-12);  // the QP's bounds hold to round-off
    EXPECT_LE(act[j], s.defaultUpperBound + 1e-12);
    EXPECT_EQ(solver.perActivation()[j], m.muscle(p.muscle(j)).parameters.maxIsometricForce);  // F = a·Fmax
  }

  // The equations of motion at the solution, evaluated here: tensions a·Fmax, reserves o·c, the
  // external loads at the solved pose, secondary speeds (x − x_previous)/Δt and zero accelerations.
  model::Data check(m);
  check.q = trial.q.row(f).transpose();
  check.qdot = trial.qdot.row(f).transpose();
  check.qddot = trial.qddot.row(f).transpose();
  for (int i = 0; i < ns; ++i) {
    const int c = p.secondary[static_cast<size_t>(i)].value;
    check.q[c] = x[i];
    check.qdot[c] = (x[i] - xPrevious[i]) / dt;
    check.qddot[c] = 0;
  }
  mechanics::EquilibriumLoads el;
  el.tension = Eigen::VectorXd::Zero(m.numMuscles());
  for (int j = 0; j < nm; ++j) el.tension[p.muscle(j).value] = act[j] * m.muscle(p.muscle(j)).parameters.maxIsometricForce;
  mechanics::calcPositionKinematics(m, check);
  loads.calcLoads(m, check, trial.time[static_cast<size_t>(f)], el.external);
  mechanics::ResidualWorkspace ws(m, p.secondary, p.rows);
  const Eigen::Index rows = static_cast<Eigen::Index>(p.rows.size());
  Eigen::VectorXd R(rows);
  mechanics::calcEquilibriumResidual(m, check, el, s.forces, ws, R);
  for (int k = 0; k < nr; ++k) {
    const model::CoordinateActuator& a = m.actuator(p.reserve(k));
    const auto row = std::find(p.rows.begin(), p.rows.end(), a.coordinate) - p.rows.begin();
    R[row] += a.optimalForce * act[nm + k];
  }
  SimTK::Matrix M;
  m.matter().calcM(check.state, M);
  Eigen::MatrixXd Mff(rows, rows);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index k = 0; k < rows; ++k)
      Mff(i, k) = M(static_cast<int>(m.coordinate(p.rows[static_cast<size_t>(i)]).q), static_cast<int>(m.coordinate(p.rows[static_cast<size_t>(k)]).q));
  const Eigen::VectorXd udot = Eigen::PartialPivLU<Eigen::MatrixXd>(Mff).solve(R);
  const double worst = udot.cwiseAbs().maxCoeff();
  const double reported = std::max(rep.maxPrimaryUdotError, rep.maxSecondaryUdotError);
  std::printf("frame %d: %d iterations, largest |M_ff⁻¹R| evaluated afresh %.6g (the report's %.6g, difference %.3g), tolerance %.3g\n",
              f, rep.iterations, worst, reported, worst - reported, s.udotTolerance);
  EXPECT_LT(worst, s.udotTolerance);
  EXPECT_LT(worst, 0.08);              // 0.061
  EXPECT_NEAR(worst, reported, 1e-12);  // 9e-17: the report's ü error is the solution's
}
