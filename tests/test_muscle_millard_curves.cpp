// Millard2012 curves: anchors, C¹ joins, monotonicity, derivatives, and the curve parameters of
// the shared models.
#include "myoknee/muscle/millard_curves.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "myoknee/error.h"

using namespace myoknee;
using namespace myoknee::muscle;

namespace {

const MillardCurves& defaults() {
  static const MillardCurves c = buildMillardCurves({});
  return c;
}

// Largest jump of value and slope across the joins of the Bezier segments.
void joinJumps(const BezierCurve& k, double& dv, double& ds) {
  dv = ds = 0;
  for (int i = 0; i + 1 < k.segments(); ++i) {
    const double x = k.controlX(i, 5), h = 1e-9;
    const auto l = k.evaluate(x - h), r = k.evaluate(x + h);
    dv = std::max(dv, std::abs(l.value - r.value));
    ds = std::max(ds, std::abs(l.derivative - r.derivative));
  }
}

double maxDerivativeError(const BezierCurve& k, double a, double b) {
  double worst = 0;
  for (int i = 0; i <= 400; ++i) {
    const double x = a + (b - a) * i / 400.0, h = 1e-6;
    const double fd = (k.value(x + h) - k.value(x - h)) / (2 * h);
    worst = std::max(worst, std::abs(fd - k.derivative(x)) / std::max(1.0, std::abs(fd)));
  }
  return worst;
}

}  // namespace

TEST(MillardCurves, DefaultAnchors) {
  const auto& c = defaults();
  const double eT = 0.049;
  std::printf("Millard anchors: fL(1) = %.15g, fL(0.47) = %.15g, fL(1.8) = %.15g, fV(0) = %.15g, fV(-1) = %.15g, fV(1) = %.15g, "
              "fPE(1) = %.3g, fPE(1.7) = %.15g, fT(1) = %.3g, fT(1.049) = %.15g\n",
              c.activeForceLength.value(1), c.activeForceLength.value(0.47), c.activeForceLength.value(1.8),
              c.forceVelocity.value(0), c.forceVelocity.value(-1), c.forceVelocity.value(1), c.fibreForceLength.value(1),
              c.fibreForceLength.value(1.7), c.tendonForceLength.value(1), c.tendonForceLength.value(1 + eT));
  EXPECT_NEAR(c.activeForceLength.value(1), 1, 1e-12);
  EXPECT_NEAR(c.activeForceLength.derivative(1), 0, 1e-10);
  EXPECT_NEAR(c.activeForceLength.value(0.47), 0.1, 1e-12);
  EXPECT_NEAR(c.activeForceLength.value(1.8), 0.1, 1e-12);
  EXPECT_NEAR(c.activeForceLength.value(0.2), 0.1, 1e-15);  // held at minimum_value outside
  EXPECT_NEAR(c.forceVelocity.value(0), 1, 1e-12);
  EXPECT_NEAR(c.forceVelocity.derivative(0), 5, 1e-9);
  EXPECT_NEAR(c.forceVelocity.value(-1), 0, 1e-12);
  EXPECT_NEAR(c.forceVelocity.value(1), 1.4, 1e-12);
  EXPECT_NEAR(c.forceVelocity.value(-1.5), 0, 1e-15);
  EXPECT_NEAR(c.fibreForceLength.value(1), 0, 1e-15);
  EXPECT_NEAR(c.fibreForceLength.value(1.7), 1, 1e-12);
  EXPECT_NEAR(c.fibreForceLength.derivative(1.7), 2 / 0.7, 1e-9);
  EXPECT_NEAR(c.tendonForceLength.value(1), 0, 1e-15);
  EXPECT_NEAR(c.tendonForceLength.value(1 + eT), 1, 1e-12);
  EXPECT_NEAR(c.tendonForceLength.derivative(1 + eT), 1.375 / eT, 1e-8);
  // Beyond the Bezier range the curves continue linearly with the end slopes.
  EXPECT_NEAR(c.fibreForceLength.value(1.8), 1 + 0.1 * 2 / 0.7, 1e-12);
  EXPECT_NEAR(c.tendonForceLength.value(1.06), 1 + 0.011 * 1.375 / eT, 1e-10);
}

TEST(MillardCurves, SegmentJoinsAreC1) {
  const auto& c = defaults();
  const BezierCurve* curves[] = {&c.activeForceLength, &c.forceVelocity, &c.fibreForceLength, &c.tendonForceLength};
  double worstV = 0, worstS = 0;
  for (const auto* k : curves) {
    double dv, ds;
    joinJumps(*k, dv, ds);
    worstV = std::max(worstV, dv);
    worstS = std::max(worstS, ds);
  }
  std::printf("Millard curves: largest jump across segment joins: value %.3g, slope %.3g\n", worstV, worstS);
  EXPECT_LT(worstV, 1e-7);
  EXPECT_LT(worstS, 1e-5);
}

TEST(MillardCurves, MonotoneWhereTheyShouldBe) {
  const auto& c = defaults();
  auto nondecreasing = [](const BezierCurve& k, double a, double b) {
    double prev = k.value(a);
    for (int i = 1; i <= 2000; ++i) {
      const double y = k.value(a + (b - a) * i / 2000.0);
      if (y < prev - 1e-14) return false;
      prev = y;
    }
    return true;
  };
  EXPECT_TRUE(nondecreasing(c.forceVelocity, -1.2, 1.2));
  EXPECT_TRUE(nondecreasing(c.fibreForceLength, 0.9, 1.9));
  EXPECT_TRUE(nondecreasing(c.tendonForceLength, 0.99, 1.08));
  EXPECT_TRUE(nondecreasing(c.activeForceLength, 0.4, 1.0));
  EXPECT_FALSE(nondecreasing(c.activeForceLength, 1.0, 1.9));
}

TEST(MillardCurves, DerivativesMatchFiniteDifferences) {
  const auto& c = defaults();
  const double e = std::max({maxDerivativeError(c.activeForceLength, 0.3, 1.9), maxDerivativeError(c.forceVelocity, -1.1, 1.1),
                             maxDerivativeError(c.fibreForceLength, 0.95, 1.8),
                             maxDerivativeError(c.tendonForceLength, 0.995, 1.06)});
  std::printf("Millard curves: max relative derivative error vs central differences: %.3g\n", e);
  EXPECT_LT(e, 1e-5);  // h·f'' at the second-derivative jumps where the curves meet their linear extensions
}

TEST(MillardCurves, ModelParametersAreUsed) {
  // GC5's ActiveForceLengthCurve (ps/models/GC5.osim): 0.25, 0.77, 1.9, slope 0.75, minimum 0.
  MillardCurveParameters gc5;
  gc5.activeForceLength = {0.25, 0.77, 1.9, 0.75, 0.0};
  const MillardCurves c = buildMillardCurves(gc5);
  EXPECT_NEAR(c.activeForceLength.value(0.25), 0, 1e-15);
  EXPECT_NEAR(c.activeForceLength.value(1.9), 0, 1e-15);
  EXPECT_NEAR(c.activeForceLength.value(1), 1, 1e-12);
  EXPECT_GT(c.activeForceLength.value(0.3), 0);
  MillardCurveParameters oneOptional;
  oneOptional.fibreForceLength.curviness = 0.5;  // only one of the three optionals set
  EXPECT_THROW(buildMillardCurves(oneOptional), InputError);
  MillardCurveParameters slowEccentric;
  slowEccentric.forceVelocity.maxEccentricVelocityForceMultiplier = 0.9;
  EXPECT_THROW(buildMillardCurves(slowEccentric, "vasmed_r"), InputError);
}
