// Activation dynamics: filter gain and stability, shape anchors, and the CEINMS reference
// activations of the shared test data (trial _Running1_, uncalibrated subject, 16→34 mapping).
#include "myoknee/muscle/activation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "myoknee/error.h"
#include "myoknee/io/ceinms.h"
#include "figures.h"
#include "shared_data.h"

using namespace myoknee;
using namespace myoknee::muscle;

TEST(Activation, CoefficientsFollowCeinms) {
  const ActivationFilter f = makeActivationFilter(-0.5, -0.3);
  EXPECT_DOUBLE_EQ(f.beta1, -0.8);
  EXPECT_DOUBLE_EQ(f.beta2, 0.15);
  EXPECT_DOUBLE_EQ(f.alpha, 1 + f.beta1 + f.beta2);
  EXPECT_THROW(makeActivationFilter(1.0, -0.5), InputError);
  EXPECT_THROW(makeActivationFilter(-0.5, -1.2), InputError);
}

TEST(Activation, SteadyStateGainIsOneAndFilterIsStableOverTheAllowedRange) {
  double worst = 0;
  for (double c1 = -0.95; c1 <= 0.951; c1 += 0.05)
    for (double c2 = -0.95; c2 <= 0.951; c2 += 0.05) {
      const ActivationFilter f = makeActivationFilter(c1, c2);
      NeuralState s;
      double u = 0, peak = 0;
      for (int i = 0; i < 4000; ++i) {
        u = stepNeural(f, s, 0.7);
        peak = std::max(peak, std::abs(u));
      }
      ASSERT_TRUE(std::isfinite(peak));
      worst = std::max(worst, std::abs(u - 0.7));
      // After the step the response to zero input decays (poles inside the unit circle).
      for (int i = 0; i < 4000; ++i) u = stepNeural(f, s, 0.0);
      EXPECT_LT(std::abs(u), 1e-6) << "C1 " << c1 << " C2 " << c2;
    }
  std::printf("activation filter: max |u - e| after 4000 samples of a 0.7 step over C1, C2 in [-0.95, 0.95]: %.3g\n", worst);
  EXPECT_LT(worst, 1e-9);
}

TEST(Activation, NegativePolesGiveNoOvershoot) {
  const ActivationFilter f = makeActivationFilter(-0.6, -0.4);
  NeuralState s;
  double peak = 0;
  for (int i = 0; i < 500; ++i) peak = std::max(peak, stepNeural(f, s, 1.0));
  EXPECT_LE(peak, 1 + 1e-12);
}

TEST(Activation, ExcitationIsClampedToTheUnitInterval) {
  const ActivationFilter f = makeActivationFilter(-0.5, -0.5);
  NeuralState a, b;
  for (int i = 0; i < 50; ++i) EXPECT_DOUBLE_EQ(stepNeural(f, a, 1.7), stepNeural(f, b, 1.0));
}

TEST(Activation, ExponentialShapeAnchors) {
  for (double A : {-2.999, -1.0, -0.001, 0.0, 0.1, 1.5}) {
    EXPECT_NEAR(exponentialActivation(0, A), 0, 1e-15);
    EXPECT_NEAR(exponentialActivation(1, A), 1, 1e-12);
  }
  EXPECT_GT(exponentialActivation(0.3, -2), 0.3);  // A < 0: concave, a ≥ u
  EXPECT_NEAR(exponentialActivation(0.3, 1e-9), 0.3, 1e-12);
}

TEST(Activation, ExponentialShapeSlopeIsItsDerivative) {
  // Against central differences of the shape itself (the slope COMAK linearises with).
  double worst = 0;
  for (double A : {-2.999, -1.0, -0.001, 0.0, 0.1, 1.5})
    for (double u : {0.0, 0.05, 0.3, 0.7, 1.0}) {
      const double h = 1e-6;
      const double fd = (exponentialActivation(u + h, A) - exponentialActivation(u - h, A)) / (2 * h);
      worst = std::max(worst, std::abs(exponentialActivationSlope(u, A) - fd));
    }
  EXPECT_LT(worst, 1e-8);
  EXPECT_EQ(exponentialActivationSlope(0.4, 1e-9), 1.0);
}

TEST(Activation, PiecewiseShapeAnchorsAndC1Join) {
  for (double A : {0.01, 0.05, 0.12}) {
    const PiecewiseShape s = makePiecewiseShape(A);
    EXPECT_NEAR(piecewiseActivation(s, 0), 0, 1e-15);
    EXPECT_NEAR(piecewiseActivation(s, 1), 1, 1e-12);
    // value and slope continuous at X0
    const double h = 1e-7;
    EXPECT_NEAR(piecewiseActivation(s, s.x0 - h), piecewiseActivation(s, s.x0 + h), 1e-6);
    EXPECT_NEAR(s.p * std::log(s.b * s.x0 + 1), s.y0, 1e-12);
    EXPECT_NEAR(s.p * s.b / (s.b * s.x0 + 1), s.m, 1e-9);
  }
  EXPECT_THROW(makePiecewiseShape(0.0), InputError);
}

TEST(Activation, DelayedExcitationInterpolates) {
  const double t[] = {0, 0.01, 0.02}, v[] = {0, 1, 3};
  EXPECT_DOUBLE_EQ(delayedExcitation(t, v, 3, 0.025, 0.01), 2.0);
  EXPECT_DOUBLE_EQ(delayedExcitation(t, v, 3, 0.0, 0.015), 0.0);
  EXPECT_DOUBLE_EQ(delayedExcitation(t, v, 3, 1.0, 0.0), 3.0);
}

TEST(Activation, ReproducesCeinmsReferenceActivations) {
  MYOKNEE_REQUIRE_DATA("ceinms/reference-output/activations.csv");
  const std::string dir = "ceinms/TestData/unix/";
  const auto subject = io::readCeinmsSubject(test::dataPath(dir + "uncalibratedSubject.xml"), true);
  const auto map = io::readCeinmsExcitationMap(test::dataPath("ceinms/TestCfg/emgGenerator/emgGenerator-16To34.xml"));
  const auto emg = io::readCeinmsTable(test::dataPath(dir + "_Running1_/emg.txt"));
  const auto ref = io::readCeinmsTable(test::dataPath("ceinms/reference-output/activations.csv"));
  ASSERT_EQ(map.outputs.size(), subject.mtus.size());
  ASSERT_EQ(ref.labels.size(), subject.mtus.size());
  std::vector<long> inputColumn;
  for (const auto& name : map.inputs) {
    inputColumn.push_back(emg.column(name));
    ASSERT_GE(inputColumn.back(), 0) << name;
  }
  const std::size_t n = subject.mtus.size();
  std::vector<ActivationFilter> filters;
  std::vector<NeuralState> states(n);
  std::vector<long> refColumn, mapRow;
  for (const auto& m : subject.mtus) {
    filters.push_back(makeActivationFilter(m.c1, m.c2, m.name.c_str()));
    filters.back().clampExcitation = false;  // CEINMS 479be7c did not clamp (semimem_r EMG peaks at 1.00033)
    refColumn.push_back(ref.column(m.name));
    mapRow.push_back(std::find(map.outputs.begin(), map.outputs.end(), m.name) - map.outputs.begin());
    ASSERT_GE(refColumn.back(), 0);
    ASSERT_LT(mapRow.back(), static_cast<long>(map.outputs.size()));
  }
  double maxErr = 0;
  std::size_t compared = 0, r = 0;
  for (std::size_t row = 0; row < emg.rows(); ++row) {
    const bool out = r < ref.rows() && std::abs(ref.time[r] - emg.time[row]) < 1e-6;
    for (std::size_t j = 0; j < n; ++j) {
      double e = 0;
      for (const auto& term : map.terms[mapRow[j]]) e += term.weight * emg.data(row, inputColumn[term.input]);
      const double u = stepNeural(filters[j], states[j], e);
      const double a = exponentialActivation(u, subject.mtus[j].shapeFactor);
      if (out) {
        maxErr = std::max(maxErr, std::abs(a - ref.data(r, refColumn[j])));
        ++compared;
      }
    }
    if (out) ++r;
  }
  std::printf("CEINMS activations (_Running1_, %zu rows x %zu MTUs): max |a - a_ref| = %.3g\n", r, n, maxErr);
  EXPECT_EQ(r, ref.rows());
  EXPECT_GT(compared, 0u);
  MYOKNEE_FIGURE("max_difference", maxErr);
  EXPECT_LT(maxErr, 1e-6);  // 5e-7: the reference's 6 decimals
}
