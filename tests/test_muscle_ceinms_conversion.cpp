// OpenSim muscle → CEINMS MTU parameters, and the continuation bracket of the elastic tendon.
#include "myoknee/muscle/ceinms_conversion.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace myoknee;

TEST(CeinmsConversion, CopiesTheHillParametersAndUsesCeinmsDefaults) {
  model::Muscle m;
  m.parameters.maxIsometricForce = 1500;
  m.parameters.optimalFibreLength = 0.09;
  m.parameters.tendonSlackLength = 0.25;
  m.parameters.pennationAngleAtOptimal = 0.2;
  m.parameters.maxContractionVelocity = 8;
  const muscle::CeinmsMtuParameters p = muscle::ceinmsParametersFromOsim(m);
  EXPECT_EQ(p.maxIsometricForce, 1500);
  EXPECT_EQ(p.optimalFibreLength, 0.09);
  EXPECT_EQ(p.tendonSlackLength, 0.25);
  EXPECT_EQ(p.pennationAngleAtOptimal, 0.2);
  EXPECT_EQ(p.maxContractionVelocity, 8);
  EXPECT_EQ(p.strengthCoefficient, 1);
  EXPECT_EQ(p.damping, 0.1);
  EXPECT_EQ(p.percentageChange, 0.15);
  // Stiff tendon at lmt = lts + l0·cos φ0: the fibre is at l0, so the isometric force at a = 1
  // is F0·fa(1)·cos φ0 (passive 0 at l0).
  const auto c = muscle::CeinmsCurves::defaults();
  const double lmt = p.tendonSlackLength + p.optimalFibreLength * std::cos(p.pennationAngleAtOptimal);
  const double lm = muscle::ceinmsStiffFibreLength(p, lmt);
  EXPECT_NEAR(lm, p.optimalFibreLength, 1e-12);
  const auto f = muscle::ceinmsFibreForce(c, p, 1.0, lm, 0.0);
  EXPECT_NEAR(f.force, 1500 * c.activeForceLength.value(1.0) * std::cos(0.2), 1e-9);
}

TEST(CeinmsConversion, ContinuationBracketFindsTheSameEquilibrium) {
  model::Muscle m;
  m.parameters.maxIsometricForce = 1000;
  m.parameters.optimalFibreLength = 0.1;
  m.parameters.tendonSlackLength = 0.2;
  m.parameters.pennationAngleAtOptimal = 0.1;
  const muscle::CeinmsMtuParameters p = muscle::ceinmsParametersFromOsim(m);
  const auto c = muscle::CeinmsCurves::defaults();
  for (double a : {0.05, 0.4, 0.9}) {
    const double lmt = 0.205 + 0.1;
    const auto global = muscle::ceinmsElasticFibreLength(c, p, a, lmt, 0.0, 0.0);
    const auto near = muscle::ceinmsElasticFibreLength(c, p, a, lmt, 0.0, 0.0, 1e-9, muscle::CeinmsForceVariant::spec,
                                                       global.fibreLength * 1.02);
    ASSERT_TRUE(global.bracketed && near.bracketed);
    EXPECT_NEAR(near.fibreLength, global.fibreLength, 1e-9) << a;
    EXPECT_LT(std::abs(near.residual), 1e-8);
  }
}
