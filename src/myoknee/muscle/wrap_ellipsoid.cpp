#include "myoknee/muscle/wrap_ellipsoid.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>

namespace myoknee::muscle {
namespace {

using SimTK::Vec3;

// OpenSim's constants (WrapEllipsoid.cpp).
constexpr double kMuBlendMin = 0.7073;  // below: 100 % fan
constexpr double kMuBlendMax = 0.9;     // above: 100 % axial ("Frans")
constexpr int kFanSamples = 300;
constexpr double kSvBoundaryBlend = 0.3;
constexpr double kRoundoff = 2e-13;     // SIMM's ROUNDOFF_ERROR, in units of the mean radius

/// Largest root t > −min a_i² of Σ_i (a_i u_i / (t + a_i²))² = 1 over the n axes given (all u_i ≠ 0):
/// the function is convex and decreasing there, so a Newton step safeguarded by bisection converges.
template <int N>
double secularRoot(const std::array<double, N>& a, const std::array<double, N>& u,
                   double start = std::numeric_limits<double>::quiet_NaN()) {
  double amin2 = std::numeric_limits<double>::infinity(), amax = 0, un = 0;
  for (int i = 0; i < N; ++i) {
    amin2 = std::min(amin2, a[i] * a[i]);
    amax = std::max(amax, a[i]);
    un += u[i] * u[i];
  }
  auto g = [&](double t, double& dg) {
    double s = 0;
    dg = 0;
    for (int i = 0; i < N; ++i) {
      const double r = a[i] * u[i] / (t + a[i] * a[i]);
      s += r * r;
      dg -= 2 * r * r / (t + a[i] * a[i]);
    }
    return s - 1;
  };
  double lo = -amin2, hi = std::max(amax * std::sqrt(un), 0.0);
  // Newton from the upper bound, or from `start` (a nearby point's root) when it lies in the bracket.
  double t = (start > lo && start < hi) ? start : hi, dg = 0;
  for (int it = 0; it < 200; ++it) {
    const double f = g(t, dg);
    if (f > 0) lo = t; else hi = t;
    if (std::abs(f) < 1e-15 || hi - lo <= 1e-16 * (std::abs(lo) + std::abs(hi))) break;
    double next = t - f / dg;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    t = next;
  }
  return t;
}

/// Nearest point of the ellipse (x/a)² + (y/b)² = 1 to (u, v) (with OpenSim's handling of points
/// on the axes).
void nearestOnEllipse(double a, double b, double u, double v, double scale, double& x, double& y) {
  const bool u0 = std::abs(u) <= kRoundoff * scale, v0 = std::abs(v) <= kRoundoff * scale;
  if (u0 && v0) {
    if (a < b) { x = u < 0 ? -a : a; y = v; }
    else { x = u; y = v < 0 ? -b : b; }
    return;
  }
  if (u0) {
    if (a >= b || std::abs(v) >= b - a * a / b) { x = u; y = v >= 0 ? b : -b; }
    else { y = b * b * v / (b * b - a * a); x = a * std::sqrt(std::abs(1 - (y / b) * (y / b))); }
    return;
  }
  if (v0) {
    if (b >= a || std::abs(u) >= a - b * b / a) { x = u >= 0 ? a : -a; y = v; }
    else { x = a * a * u / (a * a - b * b); y = b * std::sqrt(std::abs(1 - (x / a) * (x / a))); }
    return;
  }
  const double t = secularRoot<2>({a, b}, {u, v});
  x = a * a * u / (t + a * a);
  y = b * b * v / (t + b * b);
}

/// Tangent points from an external point X to the circle (centre c, radius ρ, in the plane with unit
/// normal n): the one on the `side` (sign of n·((Y − X) × (T − X)), Y the other end point).
Vec3 tangentPoint(const Vec3& X, const Vec3& Y, const Vec3& c, double rho, const Vec3& n, double side) {
  const Vec3 d = c - X;
  const double dist = d.norm();
  if (dist <= rho) return X;  // on the circle (OpenSim returns the end point itself)
  const Vec3 e = d / dist, f = SimTK::cross(n, e);
  // T = X + s (cos β e ± sin β f), s = √(dist² − ρ²), sin β = ρ / dist.
  const double s = std::sqrt(dist * dist - rho * rho), cb = s / dist, sb = rho / dist;
  const Vec3 t1 = X + s * (cb * e + sb * f), t2 = X + s * (cb * e - sb * f);
  const double s1 = SimTK::dot(n, SimTK::cross(Y - X, t1 - X));
  return (s1 * side >= 0) ? t1 : t2;
}

/// Length of the ellipse arc X(θ) = a ⊙ (c + ρ (cos θ e1 + sin θ e2)), θ from θ0 over Δθ (signed):
/// composite 8-point Gauss–Legendre on 16 panels.
double arcLength(const Vec3& a, const Vec3& c, double rho, const Vec3& e1, const Vec3& e2, double th0, double dth) {
  static const double x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
  static const double w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  const int panels = 16;
  const double h = dth / panels;
  double L = 0;
  for (int k = 0; k < panels; ++k) {
    const double mid = th0 + (k + 0.5) * h;
    for (int j = 0; j < 4; ++j)
      for (int sgn : {-1, 1}) {
        const double th = mid + sgn * x[j] * 0.5 * h;
        const Vec3 dX = rho * (-std::sin(th) * e1 + std::cos(th) * e2);
        L += w[j] * 0.5 * std::abs(h) * Vec3(a[0] * dX[0], a[1] * dX[1], a[2] * dX[2]).norm();
      }
  }
  return L;
}

Vec3 scaled(const Vec3& v, const Vec3& a) { return Vec3(v[0] / a[0], v[1] / a[1], v[2] / a[2]); }
Vec3 unscaled(const Vec3& v, const Vec3& a) { return Vec3(v[0] * a[0], v[1] * a[1], v[2] * a[2]); }

}  // namespace

Vec3 nearestPointOnEllipsoid(const Vec3& a, const Vec3& x, int keepAxis, double* root) {
  const double scale = (a[0] + a[1] + a[2]) / 3;
  // OpenSim's special case: a coordinate (the given one, else any that is zero, preferring the
  // narrowest cross-section) is kept and the 2-D problem solved in the other two.
  if (keepAxis < 0) {
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 3; ++i)
      if (std::abs(x[i]) <= kRoundoff * scale) {
        const double sum = a[(i + 1) % 3] + a[(i + 2) % 3];
        if (sum < best) { best = sum; keepAxis = i; }
      }
  }
  if (keepAxis >= 0) {
    // OpenSim's pairs: x kept → (y, z); y kept → (z, x); z kept → (x, y).
    const int i = (keepAxis + 1) % 3, j = (keepAxis + 2) % 3;
    Vec3 out = x;
    nearestOnEllipse(a[i], a[j], x[i], x[j], scale, out[i], out[j]);
    return out;
  }
  const double t = secularRoot<3>({a[0], a[1], a[2]}, {x[0], x[1], x[2]},
                                  root ? *root : std::numeric_limits<double>::quiet_NaN());
  if (root) *root = t;
  return Vec3(a[0] * a[0] * x[0] / (t + a[0] * a[0]), a[1] * a[1] * x[1] / (t + a[1] * a[1]),
              a[2] * a[2] * x[2] / (t + a[2] * a[2]));
}

WrapResult wrapEllipsoidOpenSim(const Vec3& p1, const Vec3& p2, const Vec3& a, Quadrant quadrant, EllipsoidMethod method) {
  WrapResult out;
  // 1. Inside, collinear with the centre, or a segment that misses: no wrap.
  const double p1e = scaled(p1, a).normSqr() - 1, p2e = scaled(p2, a).normSqr() - 1;
  if (p1e < -1e-4 || p2e < -1e-4) { out.status = WrapStatus::InsideRadius; return out; }
  if (p1.norm() == 0 || p2.norm() == 0 || std::abs(SimTK::dot(p1 / p1.norm(), p2 / p2.norm()) - 1) < 1e-4) return out;
  const Vec3 p1p2 = p1 - p2;
  const Vec3 f1 = scaled(p1p2, a), f2 = scaled(p2, a);
  const double aa = f1.normSqr(), bb = 2 * SimTK::dot(f1, f2), cc = f2.normSqr() - 1;
  const double disc = bb * bb - 4 * aa * cc;
  if (disc < 0) return out;
  const double l1 = (-bb + std::sqrt(disc)) / (2 * aa), l2 = (-bb - std::sqrt(disc)) / (2 * aa);
  if (!(0 < l1 && l1 < 1) || !(0 < l2 && l2 < 1)) return out;
  const Vec3 r1 = p2 + l1 * p1p2, r2 = p2 + l2 * p1p2;  // r1 nearer P
  const Vec3 r1r2 = r2 - r1;

  // 2. The surface point c1 that, with P and Q, spans the wrap plane.
  Vec3 mu = p1p2 / p1p2.norm();
  std::array<double, 3> t{};
  std::array<Vec3, 3> sv, c1axis;
  for (int i = 0; i < 3; ++i) {
    mu[i] = std::abs(mu[i]);
    t[i] = r1r2[i] != 0 ? -r1[i] / r1r2[i] : std::numeric_limits<double>::infinity();
    if (std::isfinite(t[i])) {
      sv[i] = r1 + t[i] * r1r2;
      c1axis[i] = nearestPointOnEllipsoid(a, sv[i], i);
    }
  }
  int best = 0;
  for (int i = 1; i < 3; ++i)
    if (mu[i] > mu[best]) best = i;
  Vec3 c1(0);
  double fanWeight = -std::numeric_limits<double>::infinity();
  const Vec3 mid = r1 + 0.5 * r1r2;
  if (method == EllipsoidMethod::Midpoint) {
    c1 = nearestPointOnEllipsoid(a, mid);
  } else {
    if (method == EllipsoidMethod::Hybrid && mu[best] > kMuBlendMin) {
      // Fade the axial result out when its sv nears the chord's ends.
      double s = 1;
      if (t[best] < 0 || t[best] > 1) s = 0;
      else if (t[best] < kSvBoundaryBlend) s = t[best] / kSvBoundaryBlend;
      else if (t[best] > 1 - kSvBoundaryBlend) s = (1 - t[best]) / kSvBoundaryBlend;
      if (s < 1) mu[best] = kMuBlendMin + s * (mu[best] - kMuBlendMin);
    }
    if (method == EllipsoidMethod::Axial || mu[best] > kMuBlendMin) c1 = c1axis[best];
    if (method == EllipsoidMethod::Hybrid && mu[best] < kMuBlendMax) {
      // The fan: mean direction from chord points to their nearest surface points.
      Vec3 sum(0);
      // Each sample's secular root starts Newton at its neighbour's: the same points, fewer steps.
      double tNear = std::numeric_limits<double>::quiet_NaN();
      for (int i = 1; i < kFanSamples - 1; ++i) {
        const Vec3 s = r1 + (double(i) / kFanSamples) * r1r2;
        const Vec3 nearest = nearestPointOnEllipsoid(a, s, -1, &tNear);
        Vec3 v = nearest - s;
        const double n = v.norm();
        if (n > 0) sum += v / n;
      }
      // OpenSim works in coordinates scaled by 3/(a₀+a₁+a₂), so its unit fan vector is the mean
      // radius long in metres.
      const double n = sum.norm();
      const double meanRadius = (a[0] + a[1] + a[2]) / 3;
      const Vec3 fanPoint = mid + (n > 0 ? (meanRadius / n) * sum : Vec3(0));
      if (mu[best] <= kMuBlendMin) {
        c1 = nearestPointOnEllipsoid(a, fanPoint);
        fanWeight = 1;
      } else {
        const double tt = (mu[best] - kMuBlendMin) / (kMuBlendMax - kMuBlendMin);
        c1 = nearestPointOnEllipsoid(a, tt * c1 + (1 - tt) * nearestPointOnEllipsoid(a, fanPoint));
        fanWeight = 1 - tt;
      }
    }
  }

  // 3. A quadrant moves a c1 on the forbidden side across, toward the dividing plane.
  if (quadrant.sign != 0) {
    const int ax = quadrant.axis;
    if ((c1[ax] >= 0 ? 1 : -1) != quadrant.sign) {
      const double orig = c1[ax];
      c1[ax] = -c1[ax];
      if (std::isinf(fanWeight)) fanWeight = 1 - (mu[best] - kMuBlendMin) / (kMuBlendMax - kMuBlendMin);
      fanWeight = std::min(fanWeight, 1.0);
      if (fanWeight > 0) {
        const double bisection = 0.5 * (orig + c1[ax]);
        c1[ax] += fanWeight * (bisection - c1[ax]);
        c1 = nearestPointOnEllipsoid(a, c1);
      }
    }
  }

  // 4. The plane through P, Q and c1; in the scaled space (ellipsoid → unit sphere) it cuts a circle.
  Vec3 vs = SimTK::cross(p1p2, p1 - c1);
  if (vs.norm() == 0) return out;
  vs = vs / vs.norm();
  const Vec3 P = scaled(p1, a), Q = scaled(p2, a), C1 = scaled(c1, a);
  Vec3 n = SimTK::cross(Q - P, C1 - P);
  if (n.norm() == 0) return out;
  n = n / n.norm();
  const double h = SimTK::dot(n, P);  // plane: n·X = h
  const Vec3 centre = h * n;
  const double rho = std::sqrt(std::max(0.0, 1 - h * h));
  if (rho <= 0) return out;
  const double side = SimTK::dot(n, SimTK::cross(Q - P, C1 - P));
  const Vec3 T1 = tangentPoint(P, Q, centre, rho, n, side);
  const Vec3 T2 = tangentPoint(Q, P, centre, rho, n, -side);

  // The curve on the side of chord T1T2 away from a0 (where the plane meets the axis most normal to it).
  int imax = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(vs[i]) > std::abs(vs[imax])) imax = i;
  Vec3 a0(0);
  a0[imax] = SimTK::dot(vs, c1) / vs[imax];  // the plane vs·x = vs·c1 meets the axis here
  const Vec3 A0 = scaled(a0, a);
  const Vec3 e1 = (T1 - centre) / rho, e2 = SimTK::cross(n, e1);
  auto angle = [&](const Vec3& X) { return std::atan2(SimTK::dot(X - centre, e2), SimTK::dot(X - centre, e1)); };
  double th2 = angle(T2);  // T1 at θ = 0; counter-clockwise sweep th2 ∈ (−π, π] → take it in [0, 2π)
  if (th2 < 0) th2 += 2 * M_PI;
  // OpenSim sweeps from r1 to r2 through the shorter angle as seen from a0 (CalcDistanceOnEllipsoid).
  // In the plane's coordinates (e1, e2): Δφ, the shorter signed angle from T1 − A0 to T2 − A0, and
  // s, the sign of dφ/dθ at T1 for counter-clockwise travel ((T1 − A0)·e1). The counter-clockwise
  // arc (θ from 0 to th2) is the sweep when the two agree. When T1 and T2 nearly coincide (a
  // segment that barely crosses) Δφ and the arc's start stay consistent to first order, so the
  // near-zero arc is kept; the earlier test of an arc midpoint against chord T1T2 was lost in
  // round-off there and once gave the full turn around the ellipsoid (MCLp4: 36 mm longer between
  // two poses 4 µm apart).
  const Vec3 d1 = T1 - A0, d2 = T2 - A0;
  const double u1 = SimTK::dot(d1, e1), v1 = SimTK::dot(d1, e2), u2 = SimTK::dot(d2, e1), v2 = SimTK::dot(d2, e2);
  const double dphi = std::atan2(u1 * v2 - v1 * u2, u1 * u2 + v1 * v2);
  const bool ccw = (dphi >= 0) == (u1 >= 0);
  double dth = ccw ? th2 : th2 - 2 * M_PI;  // signed sweep from T1 to T2
  // With a quadrant, a curve that starts back toward P is replaced by the far-side curve.
  if (quadrant.sign != 0) {
    const Vec3 dir1 = unscaled((dth > 0 ? 1.0 : -1.0) * e2, a);               // travel direction at T1
    const Vec3 dir2 = unscaled((dth > 0 ? -1.0 : 1.0) * (-std::sin(dth) * e1 + std::cos(dth) * e2), a);  // at T2, backward
    const Vec3 r1p1 = p1 - unscaled(T1, a), r2p2 = p2 - unscaled(T2, a);
    if (SimTK::dot(dir1, r1p1) > 0 || SimTK::dot(dir2, r2p2) > 0) dth = dth > 0 ? dth - 2 * M_PI : dth + 2 * M_PI;
  }
  out.status = WrapStatus::Mandatory;
  out.r1 = unscaled(T1, a);
  out.r2 = unscaled(T2, a);
  out.arcLength = arcLength(a, centre, rho, e1, e2, 0.0, dth);
  return out;
}

}  // namespace myoknee::muscle
