// Kernel tests of the Blankevoort ligament: regions, continuity, energy consistent with force.
#include "myoknee/tissue/blankevoort_ligament.h"
#include "figures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace myoknee::tissue;

namespace {
const BlankevoortParameters kP{820.0, 0.032, 0.06, 0.003};
}

TEST(Blankevoort, SlackBundleCarriesNoForce) {
  EXPECT_EQ(calcBlankevoortForce(kP, 0.031, 0.1).total, 0.0);
  EXPECT_EQ(calcBlankevoortForce(kP, 0.032, 0.0).total, 0.0);
  EXPECT_EQ(calcBlankevoortEnergy(kP, 0.030), 0.0);
}

TEST(Blankevoort, ToeAndLinearRegionsMeetWithEqualValueAndSlope) {
  const double lt = kP.slackLength * (1 + kP.transitionStrain);
  const double h = 1e-9;
  const double below = calcBlankevoortForce(kP, lt - h, 0).spring, above = calcBlankevoortForce(kP, lt + h, 0).spring;
  EXPECT_NEAR(below, above, 3 * h * kP.linearStiffness / kP.slackLength);  // continuous: the jump is only the slope × 2h
  const double slopeBelow = (calcBlankevoortForce(kP, lt - h, 0).spring - calcBlankevoortForce(kP, lt - 2 * h, 0).spring) / h;
  const double slopeAbove = (calcBlankevoortForce(kP, lt + 2 * h, 0).spring - calcBlankevoortForce(kP, lt + h, 0).spring) / h;
  EXPECT_NEAR(slopeBelow / (kP.linearStiffness / kP.slackLength), 1.0, 1e-3);
  EXPECT_NEAR(slopeAbove / (kP.linearStiffness / kP.slackLength), 1.0, 1e-3);
  // Linear region: F = k (ε − ε_t/2).
  EXPECT_NEAR(calcBlankevoortForce(kP, 0.032 * 1.10, 0).spring, 820.0 * (0.10 - 0.03), 1e-9);
}

TEST(Blankevoort, EnergyDerivativeIsTheSpringForce) {
  for (double l : {0.0321, 0.0330, 0.0339, 0.0340, 0.0345, 0.036}) {
    const double h = 1e-8;
    const double dE = (calcBlankevoortEnergy(kP, l + h) - calcBlankevoortEnergy(kP, l - h)) / (2 * h);
    EXPECT_NEAR(dE, calcBlankevoortForce(kP, l, 0).spring, 1e-5 * (1 + dE)) << "l = " << l;
  }
}

TEST(Blankevoort, DampingOnlyWhenStretchedAndLengthening) {
  EXPECT_EQ(calcBlankevoortForce(kP, 0.034, -0.5).damping, 0.0);
  EXPECT_EQ(calcBlankevoortForce(kP, 0.031, 0.5).damping, 0.0);
  const auto f = calcBlankevoortForce(kP, 0.034, 0.5);  // ε = 0.0625 > 0.01: full damping
  EXPECT_NEAR(f.damping, 0.003 * 0.5 / 0.032, 1e-12);
  EXPECT_NEAR(f.total, f.spring + f.damping, 1e-12);
}

TEST(Blankevoort, SlackLengthFromReferenceStrainAndForceReproducesThem) {
  const double lref = 0.035;
  double strainError = 0, forceError = 0;
  for (double strain : {-0.02, 0.0, 0.03, 0.06, 0.1}) {
    const double l0 = slackLengthFromReferenceStrain(lref, strain);
    strainError = std::max(strainError, std::abs(lref / l0 - 1 - strain));
  }
  for (double force : {0.0, 5.0, 0.5 * kP.linearStiffness * kP.transitionStrain, 40.0, 120.0}) {
    BlankevoortParameters p = kP;
    p.slackLength = slackLengthFromReferenceForce(kP, lref, force);
    forceError = std::max(forceError, std::abs(calcBlankevoortForce(p, lref, 0).spring - force) / (1 + force));
  }
  std::printf("slack length from a reference strain: strain reproduced to %.3g; from a force: force to %.3g (relative)\n",
              strainError, forceError);
  MYOKNEE_FIGURE("strain_error", strainError);
  MYOKNEE_FIGURE("force_error", forceError);
  EXPECT_LT(strainError, 1e-15);  // 8.3e-17
  EXPECT_LT(forceError, 2e-14);   // 2.5e-15
}
