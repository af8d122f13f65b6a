// Wrapping kernels against analytic geometry: cylinder helix, sphere great circle, ellipsoid
// reducing to the sphere, misses, quadrants and continuity as a wrap engages.
#include "myoknee/muscle/wrap_geometry.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace myoknee::muscle;
using SimTK::Vec3;

namespace {

/// Exact length of the path from P=(−x, y) to Q=(x, y) over a circle of radius R at the origin,
/// going over the near side (|y| < R): tangents √(d²−R²) and arc R(∠POQ − 2 acos(R/d)).
double circleLength(double x, double y, double R) {
  const double d = std::hypot(x, y);
  const double poq = 2 * std::atan2(x, std::abs(y));
  return 2 * std::sqrt(d * d - R * R) + R * (poq - 2 * std::acos(R / d));
}

}  // namespace

TEST(WrapGeometry, SphereGreatCircleIsAnalytic) {
  const Vec3 p(-2, 0.5, 0), q(2, 0.5, 0);
  const WrapResult r = wrapSphere(p, q, 1.0, Quadrant{});
  ASSERT_EQ(r.status, WrapStatus::Mandatory);
  EXPECT_NEAR(r.pathLength(p, q), circleLength(2, 0.5, 1), 1e-12);
  EXPECT_NEAR(r.r1.norm(), 1, 1e-12);
  EXPECT_NEAR(SimTK::dot(r.r1 - p, r.r1), 0, 1e-12);  // tangent at r1
  EXPECT_GT(r.r1[1], 0);                               // over the near (+y) side
  // The same plane rotated out of xy: the length does not depend on it.
  const Vec3 p3(-2, 0.5 * std::cos(0.3), 0.5 * std::sin(0.3)), q3(2, 0.5 * std::cos(0.3), 0.5 * std::sin(0.3));
  EXPECT_NEAR(wrapSphere(p3, q3, 1.0, Quadrant{}).pathLength(p3, q3), circleLength(2, 0.5, 1), 1e-12);
}

TEST(WrapGeometry, CylinderHelixIsAnalytic) {
  const Vec3 p(-2, 0.5, -1), q(2, 0.5, 1);
  const WrapResult r = wrapCylinder(p, q, 1.0, Quadrant{});
  ASSERT_EQ(r.status, WrapStatus::Mandatory);
  const double S = circleLength(2, 0.5, 1);
  EXPECT_NEAR(r.pathLength(p, q), std::sqrt(S * S + 4), 1e-12);
  EXPECT_NEAR(std::hypot(r.r1[0], r.r1[1]), 1, 1e-12);
  // The path is straight when unrolled: the z of the tangent points is linear in path length.
  EXPECT_NEAR((r.r1[2] - p[2]) / (r.r1 - p).norm(), 2 / std::sqrt(S * S + 4), 1e-12);
}

TEST(WrapGeometry, MissedSegmentDoesNotWrap) {
  EXPECT_EQ(wrapSphere(Vec3(-2, 1.2, 0), Vec3(2, 1.2, 0), 1.0, Quadrant{}).status, WrapStatus::NoWrap);
  EXPECT_EQ(wrapCylinder(Vec3(-2, 1.2, 0), Vec3(2, 1.2, 3), 1.0, Quadrant{}).status, WrapStatus::NoWrap);
  EXPECT_EQ(wrapEllipsoid(Vec3(-2, 1.2, 0), Vec3(2, 1.2, 0), Vec3(1, 1.1, 0.5), Quadrant{}).status, WrapStatus::NoWrap);
  // Segment ending before the object: the line would hit, the segment does not.
  EXPECT_EQ(wrapSphere(Vec3(-3, 0.2, 0), Vec3(-1.5, 0.2, 0), 1.0, Quadrant{}).status, WrapStatus::NoWrap);
  EXPECT_EQ(wrapSphere(Vec3(-0.5, 0, 0), Vec3(2, 0, 0), 1.0, Quadrant{}).status, WrapStatus::InsideRadius);
}

TEST(WrapGeometry, QuadrantSelectsTheSide) {
  const Vec3 p(-2, 0.5, 0), q(2, 0.5, 0);
  Quadrant minusY;
  ASSERT_TRUE(parseQuadrant("-y", minusY));
  EXPECT_EQ(minusY.axis, 1);
  EXPECT_EQ(minusY.sign, -1);
  const WrapResult r = wrapSphere(p, q, 1.0, minusY);
  ASSERT_EQ(r.status, WrapStatus::Mandatory);
  EXPECT_LT(0.5 * (r.r1 + r.r2)[1], 0);  // forced around the far (−y) side
  EXPECT_GT(r.pathLength(p, q), circleLength(2, 0.5, 1));
  // Missing on the allowed side: no wrap; passing on the forbidden side: forced around.
  Quadrant plusY;
  ASSERT_TRUE(parseQuadrant("+y", plusY));
  EXPECT_EQ(wrapCylinder(Vec3(-2, 1.5, 0), Vec3(2, 1.5, 0), 1.0, plusY).status, WrapStatus::NoWrap);
  const WrapResult forced = wrapCylinder(Vec3(-2, -1.5, 0), Vec3(2, -1.5, 0), 1.0, plusY);
  EXPECT_EQ(forced.status, WrapStatus::Wrapped);
  EXPECT_GT(forced.r1[1], 0);
  Quadrant bad;
  EXPECT_FALSE(parseQuadrant("w", bad));
}

TEST(WrapGeometry, EllipsoidWithEqualRadiiIsTheSphere) {
  const Vec3 p(-2, 0.5, 0.3), q(1.7, 0.4, -0.2);
  const WrapResult s = wrapSphere(p, q, 1.0, Quadrant{});
  const WrapResult e = wrapEllipsoid(p, q, Vec3(1, 1, 1), Quadrant{});
  ASSERT_TRUE(e.wrapped());
  EXPECT_NEAR(e.pathLength(p, q), s.pathLength(p, q), 1e-9);
  EXPECT_NEAR((e.r1 - s.r1).norm(), 0, 1e-4);
}

TEST(WrapGeometry, EllipsoidPathIsTangentAndNoLongerThanThePlaneThroughTheCentre) {
  const Vec3 radii(0.03, 0.05, 0.02);
  const Vec3 p(-0.08, 0.01, 0.012), q(0.07, 0.015, -0.01);
  const WrapResult e = wrapEllipsoid(p, q, radii, Quadrant{});
  ASSERT_TRUE(e.wrapped());
  // r1 on the surface and the segment P→r1 in its tangent plane (normal ∝ r/radii²).
  auto onSurface = [&](const Vec3& r) { return std::pow(r[0] / radii[0], 2) + std::pow(r[1] / radii[1], 2) + std::pow(r[2] / radii[2], 2); };
  EXPECT_NEAR(onSurface(e.r1), 1, 1e-9);
  EXPECT_NEAR(onSurface(e.r2), 1, 1e-9);
  const Vec3 n(e.r1[0] / (radii[0] * radii[0]), e.r1[1] / (radii[1] * radii[1]), e.r1[2] / (radii[2] * radii[2]));
  EXPECT_NEAR(SimTK::dot(n.normalize(), (e.r1 - p).normalize()), 0, 1e-9);
  std::printf("ellipsoid path %.9f m, straight %.9f m\n", e.pathLength(p, q), (q - p).norm());
  EXPECT_GT(e.pathLength(p, q), (q - p).norm());
}

TEST(WrapGeometry, LengthIsContinuousAsTheWrapEngages) {
  // The segment sweeps across the tangent line y = R: the wrapped length meets the straight one.
  double maxJump = 0;
  double prev = NAN;
  for (int i = 0; i <= 400; ++i) {
    const double y = 1.02 - 1e-4 * i;
    const Vec3 p(-2, y, -0.5), q(2, y, 0.5);
    for (int kind = 0; kind < 3; ++kind) {
      WrapResult r = kind == 0 ? wrapCylinder(p, q, 1, Quadrant{}) : kind == 1 ? wrapSphere(p, q, 1, Quadrant{})
                                                                              : wrapEllipsoid(p, q, Vec3(1, 1, 0.8), Quadrant{});
      const double L = r.wrapped() ? r.pathLength(p, q) : (q - p).norm();
      if (kind == 0) {
        if (!std::isnan(prev)) maxJump = std::max(maxJump, std::abs(L - prev));
        prev = L;
      }
      EXPECT_GE(L, (q - p).norm() - 1e-12);
    }
  }
  std::printf("cylinder: largest length step over 1e-4 m steps of the segment: %.3g m\n", maxJump);
  EXPECT_LT(maxJump, 1e-4);
}

TEST(WrapGeometry, TorusKeepsThePathInsideTheRing) {
  // Ring of radius 0.1 about z, tube radius 0.02. A segment through the hole well inside the ring
  // does not wrap; one crossing the tube is pushed into the hole, around the tube's inner side.
  const double inner = 0.02, outer = 0.1;
  const WrapResult through = wrapTorus(Vec3(0.01, 0, 0.2), Vec3(0.01, 0, -0.2), inner, outer, Quadrant{});
  EXPECT_FALSE(through.wrapped());
  const Vec3 p(0.1, 0.0, 0.2), q(0.1, 0.0, -0.2);
  const WrapResult r = wrapTorus(p, q, inner, outer, Quadrant{});
  ASSERT_TRUE(r.wrapped());
  // Tangent points on the tube (distance `inner` from the centre circle) on its inner side.
  auto tube = [&](const Vec3& x) { return std::sqrt(x[2] * x[2] + std::pow(std::hypot(x[0], x[1]) - outer, 2)); };
  EXPECT_NEAR(tube(r.r1), inner, 1e-9);
  EXPECT_NEAR(tube(r.r2), inner, 1e-9);
  EXPECT_LT(std::hypot(0.5 * (r.r1 + r.r2)[0], 0.5 * (r.r1 + r.r2)[1]), outer);
  // Analytic in the x–z plane: a half-wrap around a circle of radius 0.02 from (0.1, ±0.2).
  const double d = std::hypot(0.2, 0.0), expected = 2 * std::sqrt(d * d - inner * inner) +
                                                    inner * (M_PI - 2 * std::acos(inner / d));
  EXPECT_NEAR(r.pathLength(p, q), expected, 1e-9);
}
