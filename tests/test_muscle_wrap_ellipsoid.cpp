// OpenSim's ellipsoid wrap: nearest points, the sphere limit, OpenSim's onset and quadrant rules,
// tangency, and the comparison with the shortest planar path.
#include "myoknee/muscle/wrap_ellipsoid.h"
#include "figures.h"

#include <gtest/gtest.h>

#include <random>

using namespace myoknee::muscle;
using SimTK::Vec3;

namespace {

double surface(const Vec3& x, const Vec3& a) {
  return std::sqrt(std::pow(x[0] / a[0], 2) + std::pow(x[1] / a[1], 2) + std::pow(x[2] / a[2], 2)) - 1;
}

Vec3 normal(const Vec3& x, const Vec3& a) {
  const Vec3 n(x[0] / (a[0] * a[0]), x[1] / (a[1] * a[1]), x[2] / (a[2] * a[2]));
  return n / n.norm();
}

/// Three draws of U, scaled by s, in this order. The draws are separate statements: the arguments
/// of one call (Vec3(U(rng), U(rng), U(rng))) are evaluated in an unspecified order, right to left
/// by GCC and left to right by clang, so the two compilers drew different samples from the same
/// seed (that, not the wrap solver, made clang's largest excess 55.0 mm against GCC's 46.0 mm).
Vec3 draw(std::mt19937& rng, std::uniform_real_distribution<double>& U, const Vec3& s) {
  Vec3 v;
  for (int i = 0; i < 3; ++i) v[i] = s[i] * U(rng);
  return v;
}

/// A random segment through the ellipsoid: end points outside, on opposite sides.
void crossingSegment(std::mt19937& rng, const Vec3& a, Vec3& p, Vec3& q) {
  std::uniform_real_distribution<double> U(-1, 1);
  for (;;) {
    const Vec3 c = draw(rng, U, 0.5 * a);  // a point inside
    Vec3 d = draw(rng, U, Vec3(1));
    if (d.norm() < 0.2) continue;
    d = d / d.norm();
    const double sp = 0.6 + 0.3 * U(rng);
    const double sq = 0.6 + 0.3 * U(rng);
    p = c + 3 * a.norm() * sp * d;
    q = c - 3 * a.norm() * sq * d;
    if (surface(p, a) > 0.01 && surface(q, a) > 0.01) return;
  }
}

}  // namespace

TEST(WrapEllipsoidOpenSim, NearestPointIsOnTheSurfaceAlongTheNormal) {
  const Vec3 a(0.04, 0.025, 0.06);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  double worstSurface = 0, worstNormal = 0, worstBrute = 0;
  for (int k = 0; k < 200; ++k) {
    const double scale = k % 2 ? 0.5 : 2.0;  // inside and outside
    const Vec3 x = draw(rng, U, scale * a);
    const Vec3 y = nearestPointOnEllipsoid(a, x);
    worstSurface = std::max(worstSurface, std::abs(surface(y, a)));
    const Vec3 d = x - y;
    if (d.norm() > 1e-9) worstNormal = std::max(worstNormal, SimTK::cross(d / d.norm(), normal(y, a)).norm());
    // No sampled surface point is nearer (1° grid).
    double brute = INFINITY;
    for (int i = 0; i <= 180; ++i)
      for (int j = 0; j < 360; ++j) {
        const double th = i * M_PI / 180, ph = j * M_PI / 180;
        brute = std::min(brute, (Vec3(a[0] * std::sin(th) * std::cos(ph), a[1] * std::sin(th) * std::sin(ph), a[2] * std::cos(th)) - x).norm());
      }
    worstBrute = std::max(worstBrute, d.norm() - brute);
  }
  std::printf("nearest point: |surface| %.3g, normal misalignment %.3g, worse than a 1° grid by %.3g m\n", worstSurface,
              worstNormal, worstBrute);
  MYOKNEE_FIGURE("surface", worstSurface);
  MYOKNEE_FIGURE("normal", worstNormal);
  MYOKNEE_FIGURE("nearer_grid_point", worstBrute);
  EXPECT_LT(worstSurface, 2e-13);  // 4.4e-14
  EXPECT_LT(worstNormal, 2e-14);   // 1.8e-15
  EXPECT_LE(worstBrute, 0.0);      // no grid point is nearer
}

TEST(WrapEllipsoidOpenSim, EqualsTheGreatCircleOnASphere) {
  const double R = 0.03;
  std::mt19937 rng(11);
  double worst = 0;
  int n = 0;
  for (EllipsoidMethod m : {EllipsoidMethod::Hybrid, EllipsoidMethod::Midpoint, EllipsoidMethod::Axial})
    for (int k = 0; k < 100; ++k) {
      Vec3 p, q;
      crossingSegment(rng, Vec3(R), p, q);
      const WrapResult e = wrapEllipsoidOpenSim(p, q, Vec3(R), Quadrant{}, m);
      const WrapResult s = wrapSphere(p, q, R, Quadrant{});
      ASSERT_TRUE(e.wrapped());
      ASSERT_TRUE(s.wrapped());
      worst = std::max({worst, std::abs(e.pathLength(p, q) - s.pathLength(p, q)), (e.r1 - s.r1).norm(), (e.r2 - s.r2).norm()});
      ++n;
    }
  std::printf("sphere: %d wraps (hybrid, midpoint, axial) vs the great circle: max difference %.3g m\n", n, worst);
  MYOKNEE_FIGURE("wraps", n);
  MYOKNEE_FIGURE("max_difference", worst);
  EXPECT_LT(worst, 1e-15);  // 1.1e-16
}

TEST(WrapEllipsoidOpenSim, OnsetAndQuadrantFollowOpenSim) {
  const Vec3 a(0.04, 0.025, 0.06);
  // A segment passing beside the ellipsoid does not wrap, with or without a quadrant.
  const Vec3 p(0.1, 0.04, 0.0), q(-0.1, 0.04, 0.0);
  EXPECT_EQ(wrapEllipsoidOpenSim(p, q, a, Quadrant{}, EllipsoidMethod::Hybrid).status, WrapStatus::NoWrap);
  EXPECT_EQ(wrapEllipsoidOpenSim(p, q, a, Quadrant{1, -1}, EllipsoidMethod::Hybrid).status, WrapStatus::NoWrap);
  // An end point inside.
  EXPECT_EQ(wrapEllipsoidOpenSim(Vec3(0.01, 0, 0), q, a, Quadrant{}, EllipsoidMethod::Hybrid).status, WrapStatus::InsideRadius);
  // A segment through it, slightly above the centre: unconstrained it wraps over +y; with −y it goes under.
  const Vec3 p2(0.1, 0.004, 0.001), q2(-0.1, 0.004, 0.001);
  for (EllipsoidMethod m : {EllipsoidMethod::Hybrid, EllipsoidMethod::Midpoint, EllipsoidMethod::Axial}) {
    const WrapResult up = wrapEllipsoidOpenSim(p2, q2, a, Quadrant{}, m);
    const WrapResult down = wrapEllipsoidOpenSim(p2, q2, a, Quadrant{1, -1}, m);
    ASSERT_TRUE(up.wrapped());
    ASSERT_TRUE(down.wrapped());
    EXPECT_GT(up.r1[1] + up.r2[1], 0);
    EXPECT_LT(down.r1[1] + down.r2[1], 0);
    EXPECT_GT(down.pathLength(p2, q2), up.pathLength(p2, q2));
  }
}

TEST(WrapEllipsoidOpenSim, TangentAndNoShorterThanTheShortestPlanarPath) {
  const Vec3 a(0.035, 0.02, 0.07);
  std::mt19937 rng(5);
  double worstTangent = 0, worstSurface = 0, maxExcess = 0, sumExcess = 0, minExcess = INFINITY;
  int n = 0;
  for (EllipsoidMethod m : {EllipsoidMethod::Hybrid, EllipsoidMethod::Midpoint, EllipsoidMethod::Axial})
    for (int k = 0; k < 200; ++k) {
      Vec3 p, q;
      crossingSegment(rng, a, p, q);
      const WrapResult w = wrapEllipsoidOpenSim(p, q, a, Quadrant{}, m);
      ASSERT_TRUE(w.wrapped());
      worstSurface = std::max({worstSurface, std::abs(surface(w.r1, a)), std::abs(surface(w.r2, a))});
      worstTangent = std::max({worstTangent, std::abs(SimTK::dot((w.r1 - p) / (w.r1 - p).norm(), normal(w.r1, a))),
                               std::abs(SimTK::dot((w.r2 - q) / (w.r2 - q).norm(), normal(w.r2, a)))});
      const WrapResult s = wrapEllipsoid(p, q, a, Quadrant{});
      const double excess = w.pathLength(p, q) - s.pathLength(p, q);
      maxExcess = std::max(maxExcess, excess);
      minExcess = std::min(minExcess, excess);
      sumExcess += excess;
      ++n;
    }
  std::printf("ellipsoid, %d wraps: tangent points on the surface to %.3g, tangent to %.3g; length − shortest planar path: "
              "mean %.3g mm, max %.3g mm, min %.3g mm\n", n, worstSurface, worstTangent, 1e3 * sumExcess / n, 1e3 * maxExcess,
              1e3 * minExcess);
  MYOKNEE_FIGURE("wraps", n);
  MYOKNEE_FIGURE("surface", worstSurface);
  MYOKNEE_FIGURE("tangent", worstTangent);
  MYOKNEE_FIGURE("mean_excess_mm", 1e3 * sumExcess / n);
  MYOKNEE_FIGURE("max_excess_mm", 1e3 * maxExcess);
  EXPECT_LT(worstSurface, 5e-14);  // 1.6e-15
  EXPECT_LT(worstTangent, 1e-13);  // 6.6e-15
  EXPECT_GT(minExcess, -1e-7);  // the shortest planar path is a lower bound of every planar path
  // The same on every compiler since the draws are sequenced (GCC -O3 and clang -O1 with the
  // sanitizers: bit-identical lengths): the largest excess, 55.04 mm, is an axial-method wrap.
  EXPECT_NEAR(1e3 * sumExcess / n, 1.27, 0.05);
  EXPECT_NEAR(1e3 * maxExcess, 55.04, 1);
}

TEST(WrapEllipsoidOpenSim, ASegmentThatBarelyCrossesWrapsByAlmostNothing) {
  // P1_lenhart2015's MCLp4 over Med_LigP_r at a pose met in COMAK (dm-bouncy, 0.12 s): the segment
  // grazes the ellipsoid, the tangent points nearly coincide, and the plane's a0 lies outside its
  // circle. The wrapped path must stay within round-off of the straight one; it once took the
  // full turn around the ellipsoid (+36 mm) there. Moving P along the segment's normal through the
  // onset, the length changes continuously.
  const Vec3 radii(0.025, 0.0054, 0.0053);
  const Vec3 p(0.013889316, 0.014460237, -0.004887951), q(-0.001644374, -0.004951742, -0.005410893);
  const WrapResult w = wrapEllipsoidOpenSim(p, q, radii, Quadrant{}, EllipsoidMethod::Hybrid);
  ASSERT_TRUE(w.wrapped());
  const double excess = w.pathLength(p, q) - (q - p).norm();
  std::printf("grazing wrap: length − straight %.3g m, arc %.3g m\n", excess, w.arcLength);
  EXPECT_GE(excess, -1e-12);
  EXPECT_LT(excess, 1e-9);
  double previous = -1, worstJump = 0;
  for (int k = -200; k <= 200; ++k) {
    const Vec3 pk = p + Vec3(0, 0, 1e-7 * k);  // across the onset
    const WrapResult wk = wrapEllipsoidOpenSim(pk, q, radii, Quadrant{}, EllipsoidMethod::Hybrid);
    const double len = wk.wrapped() ? wk.pathLength(pk, q) : (q - pk).norm();
    if (previous >= 0) worstJump = std::max(worstJump, std::abs(len - previous));
    previous = len;
  }
  std::printf("largest length change between poses 0.1 µm apart across the onset: %.3g m\n", worstJump);
  EXPECT_LT(worstJump, 1e-7);
}
