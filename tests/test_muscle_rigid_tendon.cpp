// Rigid-tendon Millard force: fixed-width pennation geometry, fibre velocity, force terms.
#include "myoknee/muscle/rigid_tendon.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace myoknee::muscle;

TEST(RigidTendon, IsometricAtOptimalLength) {
  const MillardCurves c = buildMillardCurves({});
  RigidTendonMuscle m;
  m.maxIsometricForce = 1000, m.optimalFibreLength = 0.1, m.tendonSlackLength = 0.2, m.pennationAngleAtOptimal = 0.3;
  // MTU length that puts the fibre at lopt: lopt·cos α0 + lTs.
  const double lmt = 0.1 * std::cos(0.3) + 0.2;
  const RigidTendonState s = rigidTendonState(c, m, lmt, 0);
  EXPECT_NEAR(s.fibreLength, 0.1, 1e-15);
  EXPECT_NEAR(s.pennationAngle, 0.3, 1e-12);
  EXPECT_NEAR(s.activeForcePerActivation, 1000 * std::cos(0.3), 1e-9);
  EXPECT_NEAR(s.passiveForce, 0, 1e-12);
  EXPECT_NEAR(rigidTendonForce(s, 0.5, true), 500 * std::cos(0.3), 1e-9);
}

TEST(RigidTendon, FibreVelocityIsTheTimeDerivativeOfFibreLength) {
  const MillardCurves c = buildMillardCurves({});
  RigidTendonMuscle m;
  m.maxIsometricForce = 800, m.optimalFibreLength = 0.08, m.tendonSlackLength = 0.25, m.pennationAngleAtOptimal = 0.4;
  const double lmt = 0.33, vmt = -0.12, dt = 1e-6;
  const RigidTendonState s = rigidTendonState(c, m, lmt, vmt);
  const double fd = (rigidTendonState(c, m, lmt + vmt * dt, 0).fibreLength - rigidTendonState(c, m, lmt - vmt * dt, 0).fibreLength) / (2 * dt);
  EXPECT_NEAR(s.fibreVelocity, fd, 1e-8);
  EXPECT_NEAR(s.normFibreVelocity, s.fibreVelocity / (0.08 * 10), 1e-15);
  EXPECT_LT(s.forceVelocity, 1);  // shortening
  // constant thickness
  EXPECT_NEAR(s.fibreLength * std::sin(s.pennationAngle), 0.08 * std::sin(0.4), 1e-14);
}

TEST(RigidTendon, PassiveForceWhenStretched) {
  const MillardCurves c = buildMillardCurves({});
  RigidTendonMuscle m;
  m.maxIsometricForce = 500, m.optimalFibreLength = 0.1, m.tendonSlackLength = 0.2;
  const RigidTendonState s = rigidTendonState(c, m, 0.2 + 0.17, 0);
  EXPECT_NEAR(s.normFibreLength, 1.7, 1e-12);
  EXPECT_NEAR(s.passiveForce, 500, 1e-9);
}

TEST(RigidTendon, SlackMtuHoldsTheMinimumFibreLength) {
  const MillardCurves c = buildMillardCurves({});
  RigidTendonMuscle m;
  m.maxIsometricForce = 500, m.optimalFibreLength = 0.1, m.tendonSlackLength = 0.2, m.pennationAngleAtOptimal = 0.2;
  const RigidTendonState s = rigidTendonState(c, m, 0.19, 0.3);
  EXPECT_NEAR(s.fibreLength, 0.1 * std::sin(0.2) / std::sin(m.maximumPennationAngle), 1e-15);
  EXPECT_EQ(s.fibreVelocity, 0);
  EXPECT_TRUE(std::isfinite(s.activeForcePerActivation));
}
