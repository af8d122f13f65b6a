// CEINMS's open-loop simulation of one MTU (muscle/open_loop.h) without a model: the fibre
// velocities are the derivatives of the FMM spline (exact on a cubic; the online one causal), the
// fibre-length penalty, and a constant excitation's force equal to the fibre force kernel's at the
// filter's rest state, per unit strength coefficient. The simulation against CEINMS's own outputs
// is in test_calibrate_calibration.cpp and test_solve_ceinms_execution.cpp.
#include "myoknee/muscle/open_loop.h"

#include "myoknee/muscle/activation.h"
#include "myoknee/muscle/rigid_tendon.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <tuple>
#include <vector>

using namespace myoknee;

namespace {

double cubic(double t) { return 0.12 + 0.03 * t - 0.2 * t * t + 0.5 * t * t * t; }
double cubicSlope(double t) { return 0.03 - 0.4 * t + 1.5 * t * t; }

}  // namespace

// The FMM spline reproduces a cubic (its end conditions are the third divided differences), so
// both velocities are the cubic's slope: offline at every point, online from the fourth point on
// (a window of at least four points), on unevenly spaced times.
TEST(OpenLoop, FibreVelocitiesAreTheSplinesSlopeAndTheOnlineOneIsCausal) {
  std::vector<double> t, lm;
  for (int k = 0; k < 40; ++k) t.push_back(0.01 * k + 0.002 * std::sin(1.7 * k));
  for (double x : t) lm.push_back(cubic(x));
  const long n = static_cast<long>(t.size());
  muscle::OpenLoopWorkspace ws;
  std::vector<double> offline(t.size()), online(t.size());
  muscle::ceinmsFibreVelocities(t.data(), lm.data(), n, false, ws, offline.data());
  muscle::ceinmsFibreVelocities(t.data(), lm.data(), n, true, ws, online.data());
  for (long k = 0; k < n; ++k) {
    EXPECT_NEAR(offline[static_cast<size_t>(k)], cubicSlope(t[static_cast<size_t>(k)]), 1e-9) << k;
    if (k >= 3) EXPECT_NEAR(online[static_cast<size_t>(k)], cubicSlope(t[static_cast<size_t>(k)]), 1e-9) << k;
  }
  EXPECT_EQ(online[0], 0.0);
  // Online: a change after point k leaves the velocity at k as it was; offline it does not.
  std::vector<double> changed = lm;
  changed[30] += 0.01;
  std::vector<double> onlineChanged(t.size()), offlineChanged(t.size());
  muscle::ceinmsFibreVelocities(t.data(), changed.data(), n, true, ws, onlineChanged.data());
  muscle::ceinmsFibreVelocities(t.data(), changed.data(), n, false, ws, offlineChanged.data());
  for (long k = 0; k < 30; ++k) EXPECT_EQ(onlineChanged[static_cast<size_t>(k)], online[static_cast<size_t>(k)]) << k;
  EXPECT_NE(offlineChanged[29], offline[29]);
}

TEST(OpenLoop, FibreLengthPenaltyOutsideHalfTheOptimalLength) {
  EXPECT_EQ(muscle::fibreLengthPenalty(1.0), 0.0);
  EXPECT_EQ(muscle::fibreLengthPenalty(1.5), 0.0);
  EXPECT_EQ(muscle::fibreLengthPenalty(0.5), 0.0);
  EXPECT_NEAR(muscle::fibreLengthPenalty(1.6), 100 * 0.36, 1e-12);
  EXPECT_NEAR(muscle::fibreLengthPenalty(0.3), 100 * 0.49, 1e-12);
}

// A constant excitation from a steady start: the filter stays at rest (u = e), so every frame has
// the activation of the exponential shape at e and the force of the fibre-force kernel at the stiff
// fibre length and the offline velocity, per unit strength coefficient (s only scales it).
TEST(OpenLoop, ConstantExcitationGivesTheKernelsForcePerUnitStrength) {
  const muscle::CeinmsCurves curves = muscle::CeinmsCurves::defaults();
  muscle::OpenLoopMtuParameters p;
  static_cast<model::MuscleParameters&>(p.mtu) = {1200, 0.09, 0.25, 0.2, 10};  // F0, l0, lts, φ0, vmax
  p.mtu.strengthCoefficient = 1.7;
  std::tie(p.c1, p.c2, p.shapeFactor) = std::make_tuple(-0.4, -0.3, -1.5);
  muscle::OpenLoopTrial trial;
  const int nf = 30;
  trial.lmt.resize(nf, 1);
  trial.excitation.resize(nf, 1);
  for (int f = 0; f < nf; ++f) {
    trial.frameTime.push_back(0.01 * f);
    trial.frameSample.push_back(f);
    trial.lmt(f, 0) = 0.34 + 0.01 * std::sin(0.3 * f);
    trial.excitation(f, 0) = 0.4;
  }
  trial.steadyStart = true;
  muscle::OpenLoopWorkspace ws;
  std::vector<double> a(nf), lm(nf), v(nf), unit(nf);
  const double penalty = muscle::simulateOpenLoopMtu(curves, p, trial, 0, ws, {a.data(), lm.data(), v.data(), unit.data()});
  EXPECT_EQ(penalty, 0.0);  // l̃ stays near 1
  std::vector<double> expectedLm(nf), expectedV(nf);
  for (int f = 0; f < nf; ++f) expectedLm[static_cast<size_t>(f)] = muscle::ceinmsStiffFibreLength(p.mtu, trial.lmt(f, 0));
  muscle::ceinmsFibreVelocities(trial.frameTime.data(), expectedLm.data(), nf, false, ws, expectedV.data());
  muscle::CeinmsMtuParameters unitStrength = p.mtu;
  unitStrength.strengthCoefficient = 1;
  const double expectedA = muscle::exponentialActivation(0.4, p.shapeFactor);
  for (int f = 0; f < nf; ++f) {
    const auto k = static_cast<size_t>(f);
    EXPECT_NEAR(a[k], expectedA, 1e-12) << f;
    EXPECT_EQ(lm[k], expectedLm[k]);
    EXPECT_EQ(v[k], expectedV[k]);
    EXPECT_NEAR(unit[k], muscle::ceinmsFibreForce(curves, unitStrength, a[k], lm[k], v[k]).force, 1e-9) << f;
  }
  p.c1 = 1.2;  // an unstable filter
  test::expectInputError([&] { muscle::simulateOpenLoopMtu(curves, p, trial, 0, ws, {nullptr, nullptr, nullptr, unit.data()}); },
                         {"activation"});
}

TEST(OpenLoop, SeedMuscleIsTheRigidTendonForceWithoutPassiveForce) {
  // One MTU over 1 s at 100 Hz: lmt = 0.30 + 0.03 sin(2π t) m (the fibre from 0.6 to 1.6 optimal
  // lengths: the passive curve is well above zero at the top), constant excitation 0.4.
  muscle::OpenLoopTrial t;
  const long n = 101;
  t.lmt.resize(n, 1);
  t.excitation = Eigen::MatrixXd::Constant(n, 1, 0.4);
  for (long k = 0; k < n; ++k) {
    t.frameTime.push_back(0.01 * static_cast<double>(k));
    t.frameSample.push_back(k);
    t.lmt(k, 0) = 0.30 + 0.03 * std::sin(2 * M_PI * t.frameTime.back());
  }
  t.hasExcitation = {1};
  t.steadyStart = true;
  const model::MillardCurveParameters curveParameters;
  t.seedCurves = {muscle::buildMillardCurves(curveParameters, "m")};
  muscle::OpenLoopMtuParameters p;
  p.mtu.maxIsometricForce = 1000;
  p.mtu.optimalFibreLength = 0.05;
  p.mtu.tendonSlackLength = 0.25;
  p.mtu.pennationAngleAtOptimal = 0.2;
  p.mtu.maxContractionVelocity = 10;
  p.mtu.strengthCoefficient = 1.7;  // ignored: forces are per unit strength
  muscle::OpenLoopWorkspace ws;
  std::vector<double> a(n), f(n);
  muscle::simulateOpenLoopMtu(muscle::CeinmsCurves{}, p, t, 0, ws, {a.data(), nullptr, nullptr, f.data()});

  // Against the kernel at the analytic MTU speed (the spline's derivative is within ~1e-4 of it
  // away from the ends) and the activation simulateOpenLoopMtu reports.
  const muscle::RigidTendonMuscle m{static_cast<const model::MuscleParameters&>(p.mtu)};
  double worst = 0, largest = 0, passiveAtTop = 0;
  for (long k = 5; k < n - 5; ++k) {
    const double tk = t.frameTime[static_cast<size_t>(k)], vmt = 0.03 * 2 * M_PI * std::cos(2 * M_PI * tk);
    const muscle::SeedMuscleForce expected = muscle::seedMuscleForce(t.seedCurves[0], m, a[static_cast<size_t>(k)], t.lmt(k, 0), vmt);
    worst = std::max(worst, std::abs(f[static_cast<size_t>(k)] - expected.force));
    largest = std::max(largest, expected.force);
    passiveAtTop = std::max(passiveAtTop, expected.state.passiveForce);
  }
  std::printf("seed open-loop force against seedMuscleForce at the analytic speed: worst %.3g N of %.1f N; passive force left out up to %.0f N\n",
              worst, largest, passiveAtTop);
  EXPECT_GT(largest, 50);
  EXPECT_GT(passiveAtTop, 100);   // what CEINMS's muscle would add here
  EXPECT_LT(worst, 1e-3 * largest);
  for (long k = 0; k < n; ++k) EXPECT_NEAR(a[static_cast<size_t>(k)], a[0], 1e-12);  // steady start at a constant excitation
}

