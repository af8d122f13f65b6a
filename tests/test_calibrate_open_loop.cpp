// The open-loop MTU simulation of the calibration (calibrate/open_loop.h) with the seed's muscle
// (OpenLoopTrial::seedCurves): the force is a·Fmax·fL·fV·cos α of the rigid tendon with the
// model's Millard curves and no passive force, at the MTU speed of the lmt trace.
#include "myoknee/calibrate/open_loop.h"
#include "myoknee/muscle/activation.h"
#include "myoknee/muscle/rigid_tendon.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace myoknee {
namespace {

TEST(OpenLoop, SeedMuscleIsTheRigidTendonForceWithoutPassiveForce) {
  // One MTU over 1 s at 100 Hz: lmt = 0.30 + 0.03 sin(2π t) m (the fibre from 0.6 to 1.6 optimal
  // lengths: the passive curve is well above zero at the top), constant excitation 0.4.
  calibrate::OpenLoopTrial t;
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
  calibrate::OpenLoopMtuParameters p;
  p.mtu.maxIsometricForce = 1000;
  p.mtu.optimalFibreLength = 0.05;
  p.mtu.tendonSlackLength = 0.25;
  p.mtu.pennationAngleAtOptimal = 0.2;
  p.mtu.maxContractionVelocity = 10;
  p.mtu.strengthCoefficient = 1.7;  // ignored: forces are per unit strength
  calibrate::OpenLoopWorkspace ws;
  std::vector<double> a(n), f(n);
  calibrate::simulateOpenLoopMtu(muscle::CeinmsCurves{}, p, t, 0, ws, {a.data(), nullptr, nullptr, f.data()});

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

}  // namespace
}  // namespace myoknee
