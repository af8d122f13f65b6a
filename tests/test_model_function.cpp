// Function1D: OpenSim's function kinds, their derivatives, end behaviour and bad specs.
#include "myoknee/error.h"
#include "myoknee/model/function.h"

#include "shared_data.h"

#include <gtest/gtest.h>
#include <pugixml.hpp>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

using myoknee::InputError;
using myoknee::model::Function1D;
using myoknee::model::FunctionSpec;
using Kind = FunctionSpec::Kind;

namespace {

FunctionSpec knots(Kind kind, std::vector<double> x, std::vector<double> y, int degree = 5) {
  FunctionSpec s;
  s.kind = kind;
  s.x = std::move(x);
  s.y = std::move(y);
  s.degree = degree;
  return s;
}

// Central finite difference of derivative order-1, compared with derivative `order`, at points
// away from knots (where piecewise polynomials are smooth).
void expectDerivativesMatchFiniteDifferences(const Function1D& f, const std::vector<double>& at, int maxOrder,
                                             double relTol) {
  for (double x : at) {
    for (int order = 1; order <= maxOrder; ++order) {
      const double h = 1e-5 * std::max(1.0, std::abs(x));
      const double fd = (f.calc(x + h, order - 1) - f.calc(x - h, order - 1)) / (2 * h);
      const double an = f.calc(x, order);
      EXPECT_NEAR(an, fd, relTol * std::max(1.0, std::abs(an))) << "x=" << x << " order=" << order;
    }
  }
}

// Points strictly between the knots (midpoints and quarter points).
std::vector<double> between(const std::vector<double>& x) {
  std::vector<double> at;
  for (size_t i = 0; i + 1 < x.size(); ++i) {
    at.push_back(x[i] + 0.5 * (x[i + 1] - x[i]));
    at.push_back(x[i] + 0.27 * (x[i + 1] - x[i]));
  }
  return at;
}

std::vector<double> parseList(const std::string& s) {
  std::istringstream in(s);
  std::vector<double> v;
  double d;
  while (in >> d) v.push_back(d);
  return v;
}

}  // namespace

TEST(Function1D, ConstantAndLinear) {
  const Function1D c(FunctionSpec::constant(2.5));
  EXPECT_EQ(c.calc(-3.0), 2.5);
  EXPECT_EQ(c.calc(7.0, 1), 0.0);
  EXPECT_EQ(c.calc(7.0, 3), 0.0);
  const Function1D l(FunctionSpec::linear(-2.0, 0.5));  // {slope, intercept}
  EXPECT_DOUBLE_EQ(l.calc(3.0), -5.5);
  EXPECT_EQ(l.calc(3.0, 1), -2.0);
  EXPECT_EQ(l.calc(3.0, 2), 0.0);
}

TEST(Function1D, PolynomialIsHighestPowerFirst) {
  FunctionSpec s;
  s.kind = Kind::Polynomial;
  s.coefficients = {2.0, -1.0, 3.0, 0.5};  // 2x^3 - x^2 + 3x + 0.5
  const Function1D p(s);
  const double x = 1.7;
  EXPECT_NEAR(p.calc(x), 2 * x * x * x - x * x + 3 * x + 0.5, 1e-13);
  EXPECT_NEAR(p.calc(x, 1), 6 * x * x - 2 * x + 3, 1e-13);
  EXPECT_NEAR(p.calc(x, 2), 12 * x - 2, 1e-13);
  EXPECT_NEAR(p.calc(x, 3), 12.0, 1e-13);
  EXPECT_EQ(p.calc(x, 4), 0.0);
  expectDerivativesMatchFiniteDifferences(p, {-1.3, 0.0, 0.4, 2.2}, 3, 1e-6);
}

TEST(Function1D, MultiplierScalesValueAndDerivatives) {
  FunctionSpec inner;
  inner.kind = Kind::Polynomial;
  inner.coefficients = {1.0, 0.0, -2.0};
  FunctionSpec s;
  s.kind = Kind::Multiplier;
  s.scale = -0.75;
  s.inner = std::make_shared<const FunctionSpec>(inner);
  const Function1D f(s);
  EXPECT_NEAR(f.calc(2.0), -0.75 * 2.0, 1e-14);
  EXPECT_NEAR(f.calc(2.0, 1), -0.75 * 4.0, 1e-14);
  EXPECT_NEAR(f.calc(2.0, 2), -0.75 * 2.0, 1e-14);
  expectDerivativesMatchFiniteDifferences(f, {-0.5, 1.1}, 3, 1e-6);
}

TEST(Function1D, PiecewiseLinearInterpolatesAndExtrapolatesWithEndSlopes) {
  const Function1D f(knots(Kind::PiecewiseLinear, {0, 1, 3}, {1, 3, 2}));
  EXPECT_DOUBLE_EQ(f.calc(0.5), 2.0);
  EXPECT_DOUBLE_EQ(f.calc(2.0), 2.5);
  EXPECT_DOUBLE_EQ(f.calc(-1.0), -1.0);  // slope 2 continued
  EXPECT_DOUBLE_EQ(f.calc(5.0), 1.0);    // slope -1/2 continued
  EXPECT_DOUBLE_EQ(f.calc(2.0, 1), -0.5);
  EXPECT_DOUBLE_EQ(f.calc(-1.0, 1), 2.0);
  EXPECT_EQ(f.calc(0.5, 2), 0.0);
  for (size_t i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(f.calc(f.spec().x[i]), f.spec().y[i]);
}

TEST(Function1D, SimmSplineReproducesCubicsExactly) {
  // The FMM end conditions match the third divided difference of the end points, so data from
  // any cubic are reproduced exactly (non-uniform knots on purpose).
  auto cubic = [](double x) { return 0.3 * x * x * x - 1.2 * x * x + 0.7 * x - 2.0; };
  std::vector<double> x = {-1.0, -0.4, 0.1, 0.9, 1.3, 2.2, 3.0};
  std::vector<double> y;
  for (double xi : x) y.push_back(cubic(xi));
  const Function1D f(knots(Kind::SimmSpline, x, y));
  for (double t : {-0.7, 0.0, 0.5, 1.7, 2.9}) {
    EXPECT_NEAR(f.calc(t), cubic(t), 1e-12);
    EXPECT_NEAR(f.calc(t, 1), 0.9 * t * t - 2.4 * t + 0.7, 1e-11);
    EXPECT_NEAR(f.calc(t, 2), 1.8 * t - 2.4, 1e-10);
    EXPECT_NEAR(f.calc(t, 3), 1.8, 1e-9);
  }
}

TEST(Function1D, SimmSplineThreePointsIsTheParabola) {
  // n = 3: s''' = 0 at both ends, so the spline is the parabola through the points.
  const Function1D f(knots(Kind::SimmSpline, {0, 1, 3}, {1, 0, 4}));
  // Parabola through (0,1),(1,0),(3,4): y = a x^2 + b x + 1 with a+b = -1, 9a+3b = 3 => a=1, b=-2.
  for (double t : {0.3, 1.5, 2.7}) EXPECT_NEAR(f.calc(t), t * t - 2 * t + 1, 1e-13);
  EXPECT_NEAR(f.calc(2.0, 2), 2.0, 1e-12);
}

TEST(Function1D, SimmSplineTwoPointsIsTheLine) {
  const Function1D f(knots(Kind::SimmSpline, {1, 3}, {2, 6}));
  EXPECT_DOUBLE_EQ(f.calc(2.0), 4.0);
  EXPECT_DOUBLE_EQ(f.calc(2.0, 1), 2.0);
  EXPECT_EQ(f.calc(2.0, 2), 0.0);
}

TEST(Function1D, SimmSplineOutsideRangeIsLinearWithEndSlope) {
  const Function1D f(knots(Kind::SimmSpline, {0, 0.5, 1.2, 2.0, 2.5}, {0, 0.4, -0.3, 0.8, 1.0}));
  const double b0 = f.calc(0.0, 1), bn = f.calc(2.5, 1);
  EXPECT_NEAR(f.calc(-0.3), 0.0 - 0.3 * b0, 1e-15);
  EXPECT_NEAR(f.calc(3.0), 1.0 + 0.5 * bn, 1e-15);
  EXPECT_EQ(f.calc(-0.3, 1), b0);
  EXPECT_EQ(f.calc(3.0, 1), bn);
  EXPECT_EQ(f.calc(-0.3, 2), 0.0);
  EXPECT_EQ(f.calc(3.0, 2), 0.0);
  // At the end knots the slope is continuous with the extrapolation.
  EXPECT_NEAR(f.calc(1e-9, 1), b0, 1e-6);
}

TEST(Function1D, SimmSplineOfDMKneeIsC2AndInterpolates) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file(myoknee::test::dataPath("dm/DM.osim").c_str()));
  int checked = 0;
  for (const auto& node : doc.select_nodes("//SimmSpline")) {
    const auto x = parseList(node.node().child_value("x"));
    const auto y = parseList(node.node().child_value("y"));
    if (x.size() < 4) continue;
    const Function1D f(knots(Kind::SimmSpline, x, y));
    for (size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(f.calc(x[i]), y[i], 1e-15);
    // Value, slope and curvature are continuous across the interior knots.
    for (size_t i = 1; i + 1 < x.size(); ++i) {
      const double e = 1e-9;
      for (int order = 0; order <= 2; ++order)
        EXPECT_NEAR(f.calc(x[i] - e, order), f.calc(x[i] + e, order), 1e-6) << "knot " << i << " order " << order;
    }
    expectDerivativesMatchFiniteDifferences(f, between(x), 3, 1e-5);
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(Function1D, SimmSplineKnownValuesFromDMKnee) {
  // First knee SimmSpline of DM.osim (knee_flex_l rotation2). Reference values from an independent
  // dense solve of the FMM equations: tests/fixtures/simm_spline_reference.py.
  const std::vector<double> x = {-0.174533, 0, 0.174533, 0.349066, 0.523599, 0.698132, 0.872665,
                                 1.0472, 1.22173, 1.39626, 1.5708, 1.74533, 1.91986, 2.0944};
  const std::vector<double> y = {0.00498946, 0, -0.00605682, -0.0127056, -0.0193932, -0.025694, -0.0313393,
                                 -0.0362354, -0.0404783, -0.044365, -0.0484046, -0.0533308, -0.0601155, -0.0699935};
  const Function1D f(knots(Kind::SimmSpline, x, y));
  EXPECT_EQ(f.calc(0.523599), -0.0193932);
  struct Ref {
    double t, v, d1, d2;
  };
  for (const Ref& r : {Ref{0.5, -0.018503740525172549, -0.037834935866607945, 0.011620909048647139},
                       Ref{1.3, -0.042239559002341248, -0.022193803126466072, 0.0054068631001482539},
                       Ref{2.0, -0.064190907407757944, -0.055434567025670213, -0.12052534032176858}}) {
    EXPECT_NEAR(f.calc(r.t), r.v, 1e-15);
    EXPECT_NEAR(f.calc(r.t, 1), r.d1, 1e-13);
    EXPECT_NEAR(f.calc(r.t, 2), r.d2, 1e-11);
  }
}

TEST(Function1D, GCVSplineInterpolatesAndHasContinuousDerivatives) {
  std::vector<double> x, y;
  for (int i = 0; i < 15; ++i) {
    x.push_back(0.1 * i + 0.01 * std::sin(3.0 * i));
    y.push_back(std::cos(2.0 * x.back()) + 0.05 * std::sin(17.0 * i));
  }
  for (int degree : {1, 3, 5, 7}) {
    const Function1D f(knots(Kind::GCVSpline, x, y, degree));
    for (size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(f.calc(x[i]), y[i], 1e-11) << "degree " << degree;
    expectDerivativesMatchFiniteDifferences(f, between(x), std::min(3, degree), 2e-4);
    EXPECT_EQ(f.calc(0.55, degree + 1), 0.0);
  }
}

TEST(Function1D, InvalidSpecsThrowInputError) {
  EXPECT_THROW(Function1D(knots(Kind::SimmSpline, {0}, {1})), InputError);
  EXPECT_THROW(Function1D(knots(Kind::SimmSpline, {0, 1, 1}, {1, 2, 3})), InputError);
  EXPECT_THROW(Function1D(knots(Kind::SimmSpline, {0, 1}, {1, 2, 3})), InputError);
  EXPECT_THROW(Function1D(knots(Kind::PiecewiseLinear, {1, 0}, {1, 2})), InputError);
  EXPECT_THROW(Function1D(knots(Kind::GCVSpline, {0, 1, 2, 3, 4}, {0, 1, 2, 3, 4}, 5)), InputError);  // < 6 points
  EXPECT_THROW(Function1D(knots(Kind::GCVSpline, {0, 1, 2, 3, 4, 5}, {0, 1, 2, 3, 4, 5}, 4)), InputError);
  FunctionSpec lin;
  lin.kind = Kind::Linear;
  lin.coefficients = {1.0};
  EXPECT_THROW(Function1D{lin}, InputError);
  FunctionSpec poly;
  poly.kind = Kind::Polynomial;
  EXPECT_THROW(Function1D{poly}, InputError);
  FunctionSpec mult;
  mult.kind = Kind::Multiplier;
  EXPECT_THROW(Function1D{mult}, InputError);
}
