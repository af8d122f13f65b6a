// model::GCVSpline: OpenSim's GCVSpline (error variance 0) — interpolating natural spline.
#include "myoknee/error.h"
#include "myoknee/model/gcv_spline.h"

#include "simbody_spline_oracle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using myoknee::model::GCVSpline;

namespace {

// Non-uniform abscissae and noisy data, like marker-derived coordinates.
void noisyData(int n, std::vector<double>& x, std::vector<double>& y) {
  x.resize(n);
  y.resize(n);
  for (int i = 0; i < n; ++i) {
    x[i] = 0.01 * i + 0.002 * std::sin(1.3 * i);
    y[i] = std::sin(5.0 * x[i]) + 0.01 * std::cos(37.0 * i);
  }
}

}  // namespace

TEST(GCVSpline, MatchesSimbodySplineFitterWithZeroErrorVariance) {
  std::vector<double> x, y;
  noisyData(40, x, y);
  std::vector<double> at;
  for (double t = x.front(); t <= x.back(); t += 0.0007) at.push_back(t);
  at.insert(at.end(), x.begin(), x.end());
  for (int degree : {1, 3, 5, 7}) {
    const GCVSpline s(degree, x, y);
    for (int order = 0; order <= 3; ++order) {
      const std::vector<double> ref = myoknee::test::simbodyGCVSpline(degree, x, y, at, order);
      double scale = 1.0;
      for (double r : ref) scale = std::max(scale, std::abs(r));
      for (size_t i = 0; i < at.size(); ++i)
        EXPECT_NEAR(s.calc(at[i], order), ref[i], 1e-9 * scale) << "degree " << degree << " order " << order << " t " << at[i];
    }
  }
}

TEST(GCVSpline, InterpolatesTheData) {
  std::vector<double> x, y;
  noisyData(25, x, y);
  for (int degree : {1, 3, 5, 7}) {
    const GCVSpline s(degree, x, y);
    for (size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(s.calc(x[i]), y[i], 1e-12) << "degree " << degree;
  }
}

TEST(GCVSpline, ReproducesPolynomialsOfDegreeBelowHalfOrderEverywhere) {
  // A polynomial of degree <= m-1 is itself a natural spline of degree 2m-1, so it is reproduced
  // exactly, inside and outside the knots. (Degree m..2m-1 is not: natural ends force
  // f^(m..2m-2) = 0 at the end knots.)
  auto quad = [](double t) { return 0.5 - 1.5 * t + 2.0 * t * t; };
  std::vector<double> x, y;
  for (int i = 0; i < 12; ++i) {
    x.push_back(0.3 * i + 0.05 * std::cos(2.0 * i));
    y.push_back(quad(x.back()));
  }
  const GCVSpline s(5, x, y);
  for (double t : {-0.5, 0.1, 1.234, 2.9, 4.0}) {
    EXPECT_NEAR(s.calc(t), quad(t), 1e-10);
    EXPECT_NEAR(s.calc(t, 1), -1.5 + 4.0 * t, 1e-9);
    EXPECT_NEAR(s.calc(t, 2), 4.0, 1e-8);
    EXPECT_NEAR(s.calc(t, 3), 0.0, 1e-7);
  }
}

TEST(GCVSpline, NaturalEndConditionsAndPolynomialExtension) {
  std::vector<double> x, y;
  noisyData(20, x, y);
  const GCVSpline s(5, x, y);  // m = 3
  const double x0 = x.front(), xn = x.back();
  // f''' = f'''' = 0 at both ends (from inside).
  for (int order : {3, 4}) {
    EXPECT_NEAR(s.calc(x0, order), 0.0, 1e-6 * std::abs(s.calc(0.5 * (x0 + xn), order)) + 1e-6);
    EXPECT_NEAR(s.calc(std::nextafter(xn, x0), order), 0.0, 1e-6 * std::abs(s.calc(0.5 * (x0 + xn), order)) + 1e-6);
  }
  // Beyond the ends: the quadratic with the end value, slope and curvature.
  for (double d : {0.01, 0.2}) {
    const double left = s.calc(x0) - d * s.calc(x0, 1) + 0.5 * d * d * s.calc(x0, 2);
    const double right = s.calc(xn) + d * s.calc(xn, 1) + 0.5 * d * d * s.calc(xn, 2);
    EXPECT_NEAR(s.calc(x0 - d), left, 1e-12);
    EXPECT_NEAR(s.calc(xn + d), right, 1e-12);
    EXPECT_EQ(s.calc(xn + d, 3), 0.0);
  }
  // Degree 1 extrapolates as a constant.
  const GCVSpline lin(1, x, y);
  EXPECT_DOUBLE_EQ(lin.calc(x0 - 1.0), y.front());
  EXPECT_DOUBLE_EQ(lin.calc(xn + 1.0), y.back());
}

TEST(GCVSpline, DerivativesMatchFiniteDifferences) {
  std::vector<double> x, y;
  noisyData(30, x, y);
  for (int degree : {3, 5, 7}) {
    const GCVSpline s(degree, x, y);
    for (size_t i = 0; i + 1 < x.size(); ++i) {
      const double t = x[i] + 0.37 * (x[i + 1] - x[i]);
      for (int order = 1; order <= 3; ++order) {
        const double h = 1e-6;
        const double fd = (s.calc(t + h, order - 1) - s.calc(t - h, order - 1)) / (2 * h);
        const double an = s.calc(t, order);
        EXPECT_NEAR(an, fd, 1e-5 * std::max(1.0, std::abs(an))) << "degree " << degree << " order " << order;
      }
    }
    EXPECT_EQ(s.calc(0.1, degree + 1), 0.0);
  }
}

TEST(GCVSpline, BadInputThrows) {
  using myoknee::InputError;
  const std::vector<double> x = {0, 1, 2, 3, 4, 5}, y = {0, 1, 0, 1, 0, 1};
  EXPECT_THROW(GCVSpline(2, x, y), InputError);
  EXPECT_THROW(GCVSpline(9, x, y), InputError);
  EXPECT_THROW(GCVSpline(7, x, y), InputError);  // needs 8 points
  EXPECT_THROW(GCVSpline(5, x, std::vector<double>{0, 1}), InputError);
  EXPECT_THROW(GCVSpline(5, std::vector<double>{0, 1, 2, 2, 4, 5}, y), InputError);
  EXPECT_NO_THROW(GCVSpline(5, x, y));
}
