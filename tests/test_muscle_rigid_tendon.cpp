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

// The seed's muscle (rigid tendon, Millard FLV, no parallel elastic element): F = a·Fmax·fL·fV·cos α.
TEST(SeedMuscle, ForceIsTheActiveFibreForceAlongTheTendonWithoutPassiveForce) {
  const MillardCurves c = buildMillardCurves({});
  RigidTendonMuscle m;
  m.maxIsometricForce = 900, m.optimalFibreLength = 0.09, m.tendonSlackLength = 0.22, m.pennationAngleAtOptimal = 0.25;
  // Stretched to 1.3 lopt (passive force present in the fibre state) and lengthening.
  const double h = 0.09 * std::sin(0.25), along = std::sqrt(std::pow(1.3 * 0.09, 2) - h * h);
  const double lmt = 0.22 + along, vmt = 0.15;
  const SeedMuscleForce f = seedMuscleForce(c, m, 0.4, lmt, vmt);
  const double cosA = along / (1.3 * 0.09);
  const double vm = vmt * cosA;
  const double expected = 0.4 * 900 * c.activeForceLength.value(1.3) * c.forceVelocity.value(vm / (0.09 * 10)) * cosA;
  EXPECT_NEAR(f.force, expected, 1e-9);
  EXPECT_NEAR(f.perActivation, expected / 0.4, 1e-9);
  EXPECT_GT(f.state.passiveForce, 10);  // the fibre is stretched, and the seed's force leaves that out
  EXPECT_NEAR(f.force, rigidTendonForce(f.state, 0.4, false), 1e-12);
  EXPECT_GT(c.forceVelocity.value(vm / 0.9), 1);  // lengthening: fV > 1
}

TEST(SeedMuscle, DerivativesMatchFiniteDifferences) {
  const MillardCurves c = buildMillardCurves({});
  RigidTendonMuscle m;
  m.maxIsometricForce = 1500, m.optimalFibreLength = 0.07, m.tendonSlackLength = 0.3, m.pennationAngleAtOptimal = 0.35;
  struct State {
    double a, lmt, vmt;
  };
  // Short, near optimal and long fibres; shortening, isometric and lengthening.
  const State states[] = {{0.3, 0.3 + 0.045, -0.2}, {0.7, 0.3 + 0.066, 0.0}, {1.0, 0.3 + 0.085, 0.25}, {0.5, 0.3 + 0.06, -0.6}};
  for (const State& s : states) {
    const SeedMuscleForce f = seedMuscleForce(c, m, s.a, s.lmt, s.vmt);
    const double ha = 1e-6, hl = 1e-7, hv = 1e-6;
    const double fa = (seedMuscleForce(c, m, s.a + ha, s.lmt, s.vmt).force - seedMuscleForce(c, m, s.a - ha, s.lmt, s.vmt).force) / (2 * ha);
    const double fl = (seedMuscleForce(c, m, s.a, s.lmt + hl, s.vmt).force - seedMuscleForce(c, m, s.a, s.lmt - hl, s.vmt).force) / (2 * hl);
    const double fv = (seedMuscleForce(c, m, s.a, s.lmt, s.vmt + hv).force - seedMuscleForce(c, m, s.a, s.lmt, s.vmt - hv).force) / (2 * hv);
    EXPECT_NEAR(f.perActivation, fa, 1e-6 * std::max(1.0, std::abs(fa)));
    EXPECT_NEAR(f.dForceDLength, fl, 2e-5 * std::max(1.0, std::abs(fl))) << "lmt " << s.lmt << " vmt " << s.vmt;
    EXPECT_NEAR(f.dForceDSpeed, fv, 1e-5 * std::max(1.0, std::abs(fv))) << "lmt " << s.lmt << " vmt " << s.vmt;
  }
}

TEST(SeedMuscle, FibreHeldAtItsMinimumLengthDoesNotMove) {
  const MillardCurves c = buildMillardCurves({});
  RigidTendonMuscle m;
  m.maxIsometricForce = 500, m.optimalFibreLength = 0.1, m.tendonSlackLength = 0.2, m.pennationAngleAtOptimal = 0.2;
  const SeedMuscleForce f = seedMuscleForce(c, m, 0.8, 0.19, 0.3);  // MTU shorter than its tendon
  EXPECT_EQ(f.dForceDLength, 0);
  EXPECT_EQ(f.dForceDSpeed, 0);
  EXPECT_NEAR(f.force, 0.8 * f.perActivation, 1e-12);
}
