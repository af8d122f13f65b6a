#include "myoknee/muscle/wrap_geometry.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>

namespace myoknee::muscle {

using SimTK::Vec3;

namespace {

constexpr double kTwoPi = 2 * M_PI;

double wrapAngle(double a) {  // into [0, 2π)
  a = std::fmod(a, kTwoPi);
  return a < 0 ? a + kTwoPi : a;
}

/// A wrap around a circle in a plane: the plane has origin o (the circle's centre), orthonormal
/// axes e1, e2; the circle has radius rho. `dir` +1 wraps counter-clockwise about e1×e2.
struct PlaneCircle {
  Vec3 o, e1, e2;
  double rho;
  Vec3 at(double a) const { return o + rho * (std::cos(a) * e1 + std::sin(a) * e2); }
};

/// Tangent angles of the two-sided wrap of p → q (3-D points in the plane) around the circle.
/// A path leaving p counter-clockwise touches at α_p + β_p (β = acos(ρ/d)), arrives from q at
/// α_q − β_q; clockwise mirrors both. Returns the start angle a1 and the signed sweep.
void circleWrap(const PlaneCircle& c, const Vec3& p, const Vec3& q, int dir, double& a1, double& sweep) {
  const Vec3 dp = p - c.o, dq = q - c.o;
  const double up = SimTK::dot(dp, c.e1), vp = SimTK::dot(dp, c.e2);
  const double uq = SimTK::dot(dq, c.e1), vq = SimTK::dot(dq, c.e2);
  const double bp = std::acos(std::min(1.0, c.rho / std::hypot(up, vp)));
  const double bq = std::acos(std::min(1.0, c.rho / std::hypot(uq, vq)));
  const double ap = std::atan2(vp, up), aq = std::atan2(vq, uq);
  if (dir > 0) {
    a1 = ap + bp;
    sweep = wrapAngle(aq - bq - a1);
  } else {
    a1 = ap - bp;
    sweep = -wrapAngle(a1 - (aq + bq));
  }
}

bool allowedSide(const Vec3& midpoint, Quadrant quadrant) {
  return quadrant.sign == 0 || midpoint[quadrant.axis] * quadrant.sign > 0;
}

/// The point of segment p→q nearest the origin and whether it lies within radius r (with the
/// nearest point strictly between p and q, as OpenSim's IntersectLines test).
bool segmentHits(const Vec3& p, const Vec3& q, double r, Vec3& nearest) {
  const Vec3 d = q - p;
  const double dd = d.normSqr();
  const double t = dd > 0 ? -SimTK::dot(p, d) / dd : 0.0;
  nearest = p + std::clamp(t, 0.0, 1.0) * d;
  return t > 0 && t < 1 && nearest.normSqr() < r * r;
}

/// Decides whether and on which side the segment wraps, given the lengths and arc midpoints of the
/// counter-clockwise (0) and clockwise (1) candidates. Returns the chosen candidate or -1.
int chooseSide(bool hits, const Vec3& nearest, const std::array<double, 2>& len, const std::array<Vec3, 2>& mid,
               Quadrant quadrant, WrapStatus& status) {
  if (!hits) {
    if (quadrant.sign == 0 || nearest[quadrant.axis] * quadrant.sign > 0) { status = WrapStatus::NoWrap; return -1; }
  }
  int best = -1;
  for (int k = 0; k < 2; ++k)
    if (allowedSide(mid[k], quadrant) && (best < 0 || len[k] < len[best])) best = k;
  status = best < 0 ? WrapStatus::NoWrap : (hits ? WrapStatus::Mandatory : WrapStatus::Wrapped);
  return best;
}

/// Any unit vector perpendicular to a.
Vec3 perpendicular(const Vec3& a) {
  const Vec3 t = std::abs(a[0]) < 0.9 * a.norm() ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  return SimTK::cross(a, t).normalize();
}

}  // namespace

WrapResult wrapCylinder(const Vec3& p, const Vec3& q, double radius, Quadrant quadrant) {
  WrapResult out;
  const Vec3 p2(p[0], p[1], 0), q2(q[0], q[1], 0);
  if (p2.normSqr() < radius * radius || q2.normSqr() < radius * radius) { out.status = WrapStatus::InsideRadius; return out; }
  if (quadrant.axis == 2) quadrant.sign = 0;  // a cylinder's quadrant is about x or y
  Vec3 nearest;
  const bool hits = segmentHits(p2, q2, radius, nearest);
  if (!hits && quadrant.sign == 0) return out;
  const PlaneCircle c{Vec3(0), Vec3(1, 0, 0), Vec3(0, 1, 0), radius};
  std::array<double, 2> a1{}, sweep{}, len{};
  std::array<Vec3, 2> mid;
  for (int k = 0; k < 2; ++k) {
    circleWrap(c, p2, q2, k == 0 ? 1 : -1, a1[k], sweep[k]);
    len[k] = (c.at(a1[k]) - p2).norm() + radius * std::abs(sweep[k]) + (q2 - c.at(a1[k] + sweep[k])).norm();
    mid[k] = c.at(a1[k] + 0.5 * sweep[k]);
  }
  const int k = chooseSide(hits, nearest, len, mid, quadrant, out.status);
  if (k < 0) return out;
  // Helix: z varies linearly with the projected path length S (the unrolled path is straight).
  Vec3 t1 = c.at(a1[k]), t2 = c.at(a1[k] + sweep[k]);
  const double l1 = (t1 - p2).norm(), arc = radius * std::abs(sweep[k]), S = len[k];
  const double dz = q[2] - p[2];
  const double z1 = p[2] + dz * l1 / S, z2 = p[2] + dz * (l1 + arc) / S;
  out.r1 = Vec3(t1[0], t1[1], z1);
  out.r2 = Vec3(t2[0], t2[1], z2);
  out.arcLength = std::hypot(arc, z2 - z1);
  return out;
}

WrapResult wrapSphere(const Vec3& p, const Vec3& q, double radius, Quadrant quadrant) {
  WrapResult out;
  if (p.normSqr() < radius * radius || q.normSqr() < radius * radius) { out.status = WrapStatus::InsideRadius; return out; }
  Vec3 nearest;
  const bool hits = segmentHits(p, q, radius, nearest);
  if (!hits && quadrant.sign == 0) return out;
  // The plane of P, Q and the centre (any plane through P and the centre when they are collinear).
  const Vec3 e1 = p / p.norm();
  Vec3 e2 = q - SimTK::dot(q, e1) * e1;
  e2 = e2.norm() > 1e-12 * q.norm() ? e2 / e2.norm() : perpendicular(e1);
  const PlaneCircle c{Vec3(0), e1, e2, radius};
  std::array<double, 2> a1{}, sweep{}, len{};
  std::array<Vec3, 2> mid;
  for (int k = 0; k < 2; ++k) {
    circleWrap(c, p, q, k == 0 ? 1 : -1, a1[k], sweep[k]);
    len[k] = (c.at(a1[k]) - p).norm() + radius * std::abs(sweep[k]) + (q - c.at(a1[k] + sweep[k])).norm();
    mid[k] = c.at(a1[k] + 0.5 * sweep[k]);
  }
  const int k = chooseSide(hits, nearest, len, mid, quadrant, out.status);
  if (k < 0) return out;
  out.r1 = c.at(a1[k]);
  out.r2 = c.at(a1[k] + sweep[k]);
  out.arcLength = radius * std::abs(sweep[k]);
  return out;
}

namespace {

// 24-point Gauss–Legendre nodes and weights on [-1, 1] (positive half; symmetric).
constexpr std::array<double, 12> kGLx{0.0640568928626056, 0.1911188674736163, 0.3150426796961634, 0.4337935076260451,
                                      0.5454214713888396, 0.6480936519369755, 0.7401241915785544, 0.8200019859739029,
                                      0.8864155270044011, 0.9382745520027328, 0.9747285559713095, 0.9951872199970214};
constexpr std::array<double, 12> kGLw{0.1279381953467522, 0.1258374563468283, 0.1216704729278034, 0.1155056680537256,
                                      0.1074442701159656, 0.0976186521041139, 0.0861901615319533, 0.0733464814110803,
                                      0.0592985849154368, 0.0442774388174198, 0.0285313886289337, 0.0123412297999872};

/// Length in real space of the arc a ∈ [a1, a1 + sweep] of the scaled-space circle c, mapped by
/// x = D·x̃ (D = diag(radii)): ∫ |D ρ (−sin a e1 + cos a e2)| da, in panels of at most π/2.
double ellipseArcLength(const PlaneCircle& c, const Vec3& radii, double a1, double sweep) {
  const int panels = std::max(1, static_cast<int>(std::ceil(std::abs(sweep) / (0.5 * M_PI))));
  const double h = sweep / panels;
  double total = 0;
  for (int p = 0; p < panels; ++p) {
    const double mid = a1 + (p + 0.5) * h, half = 0.5 * h;
    for (int i = 0; i < 12; ++i)
      for (int s = -1; s <= 1; s += 2) {
        const double a = mid + s * half * kGLx[i];
        const Vec3 t = c.rho * (-std::sin(a) * c.e1 + std::cos(a) * c.e2);
        total += kGLw[i] * std::abs(half) * Vec3(radii[0] * t[0], radii[1] * t[1], radii[2] * t[2]).norm();
      }
  }
  return total;
}

Vec3 scale(const Vec3& a, const Vec3& b) { return Vec3(a[0] * b[0], a[1] * b[1], a[2] * b[2]); }
Vec3 unscale(const Vec3& a, const Vec3& b) { return Vec3(a[0] / b[0], a[1] / b[1], a[2] / b[2]); }

/// The best allowed wrap of P→Q over the ellipsoid in the section plane of angle phi (scaled space).
struct PlaneWrap {
  double length = INFINITY;
  WrapResult result;
};

PlaneWrap ellipsoidInPlane(const Vec3& p, const Vec3& q, const Vec3& ps, const Vec3& qs, const Vec3& radii, const Vec3& d,
                           const Vec3& n0, const Vec3& m0, double phi, bool hits, const Vec3& nearest, Quadrant quadrant) {
  PlaneWrap best;
  const Vec3 n = std::cos(phi) * n0 + std::sin(phi) * m0;
  const double off = SimTK::dot(n, ps);
  const double rho2 = 1 - off * off;
  if (rho2 <= 1e-12) return best;
  const PlaneCircle c{off * n, d, SimTK::cross(n, d), std::sqrt(rho2)};
  std::array<double, 2> a1{}, sweep{}, len{};
  std::array<Vec3, 2> mid;
  std::array<double, 2> arc{};
  for (int k = 0; k < 2; ++k) {
    circleWrap(c, ps, qs, k == 0 ? 1 : -1, a1[k], sweep[k]);
    arc[k] = ellipseArcLength(c, radii, a1[k], sweep[k]);
    len[k] = (scale(c.at(a1[k]), radii) - p).norm() + arc[k] + (q - scale(c.at(a1[k] + sweep[k]), radii)).norm();
    mid[k] = scale(c.at(a1[k] + 0.5 * sweep[k]), radii);
  }
  WrapStatus status;
  const int k = chooseSide(hits, nearest, len, mid, quadrant, status);
  if (k < 0) return best;
  best.length = len[k];
  best.result.status = status;
  best.result.r1 = scale(c.at(a1[k]), radii);
  best.result.r2 = scale(c.at(a1[k] + sweep[k]), radii);
  best.result.arcLength = arc[k];
  return best;
}

}  // namespace

WrapResult wrapEllipsoid(const Vec3& p, const Vec3& q, const Vec3& radii, Quadrant quadrant) {
  WrapResult out;
  // Scaled space: the ellipsoid becomes the unit sphere; lines, planes and tangency are kept.
  const Vec3 ps = unscale(p, radii), qs = unscale(q, radii);
  if (ps.normSqr() < 1 || qs.normSqr() < 1) { out.status = WrapStatus::InsideRadius; return out; }
  Vec3 nearest;
  const bool hits = segmentHits(ps, qs, 1.0, nearest);
  if (!hits && quadrant.sign == 0) return out;
  if ((qs - ps).norm() < 1e-14) return out;
  // Planes through P̃ and Q̃: normal n(φ) = cos φ n0 + sin φ m0, n0 the normal of the plane through
  // the centre; the plane meets the sphere while |sin φ| h < 1, h the distance of line P̃Q̃ to 0.
  const Vec3 d = (qs - ps).normalize();
  Vec3 n0 = SimTK::cross(ps, qs);
  n0 = n0.norm() > 1e-12 * ps.norm() * qs.norm() ? n0 / n0.norm() : perpendicular(d);
  const Vec3 m0 = SimTK::cross(d, n0);
  const double h = std::abs(SimTK::dot(m0, ps));
  const double phiMax = 0.999 * (h > 1 ? std::asin(1 / h) : 0.5 * M_PI);
  auto eval = [&](double phi) { return ellipsoidInPlane(p, q, ps, qs, radii, d, n0, m0, phi, hits, nearest, quadrant); };
  // Golden-section search for the shortest planar path, bracketed by [−φmax, φmax].
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double lo = -phiMax, hi = phiMax;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  PlaneWrap f1 = eval(x1), f2 = eval(x2);
  PlaneWrap best = eval(0.0);
  for (int it = 0; it < 60 && hi - lo > 1e-7; ++it) {
    if (f1.length < f2.length) {
      hi = x2; x2 = x1; f2 = f1; x1 = hi - g * (hi - lo); f1 = eval(x1);
    } else {
      lo = x1; x1 = x2; f1 = f2; x2 = lo + g * (hi - lo); f2 = eval(x2);
    }
  }
  for (const PlaneWrap* f : {&f1, &f2}) if (f->length < best.length) best = *f;
  if (!std::isfinite(best.length)) return out;
  return best.result;
}

namespace {

/// Squared distance from the point x to the circle of radius R about z in the z = 0 plane.
double circleDistanceSq(const Vec3& x, double R) {
  return x.normSqr() + R * R - 2 * R * std::hypot(x[0], x[1]);
}

/// Local minimum of the distance from p + u (q − p) to the circle, searched from u = 0 toward the
/// other end: sampled, then refined by golden section.
Vec3 nearestOnLineToCircle(const Vec3& p, const Vec3& q, double R) {
  const int n = 64;
  const Vec3 d = q - p;
  auto f = [&](double u) { return circleDistanceSq(p + u * d, R); };
  // Samples over u ∈ [−0.5, 1.5].
  const double u0 = -0.5, du = 2.0 / n;
  const int start = n / 4;  // the sample at u = 0
  // The local minimum reached by descending over the samples from u = 0.
  int k = start;
  int dir = f(u0 + (k + 1) * du) < f(u0 + k * du) ? 1 : -1;
  while (k + dir >= 0 && k + dir <= n && f(u0 + (k + dir) * du) < f(u0 + k * du)) k += dir;
  double lo = u0 + (k - 1) * du, hi = u0 + (k + 1) * du;
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo), f1 = f(x1), f2 = f(x2);
  for (int it = 0; it < 80 && hi - lo > 1e-13; ++it) {
    if (f1 < f2) { hi = x2; x2 = x1; f2 = f1; x1 = hi - g * (hi - lo); f1 = f(x1); }
    else { lo = x1; x1 = x2; f1 = f2; x2 = lo + g * (hi - lo); f2 = f(x2); }
  }
  return p + 0.5 * (lo + hi) * d;
}

}  // namespace

WrapResult wrapTorus(const Vec3& p, const Vec3& q, double innerRadius, double outerRadius, Quadrant quadrant) {
  WrapResult out;
  if ((q - p).norm() == 0) return out;
  // Nearest points of the line to the centre circle, descending from each end.
  const std::array<Vec3, 2> a{nearestOnLineToCircle(p, q, outerRadius), nearestOnLineToCircle(q, p, outerRadius)};
  const std::array<double, 2> dist{circleDistanceSq(a[0], outerRadius), circleDistanceSq(a[1], outerRadius)};
  int pick = dist[0] < dist[1] ? 0 : 1;
  if (quadrant.sign != 0) {
    const bool ok0 = a[0][quadrant.axis] * quadrant.sign > 0, ok1 = a[1][quadrant.axis] * quadrant.sign > 0;
    if (ok0 && ok1) pick = dist[0] < dist[1] ? 0 : 1;
    else if (ok0) pick = 0;
    else if (ok1) pick = 1;
    else return out;
  }
  const double rho = std::hypot(a[pick][0], a[pick][1]);
  if (rho == 0) return out;
  const Vec3 c(a[pick][0] * outerRadius / rho, a[pick][1] * outerRadius / rho, 0);
  // Cylinder frame at c: x toward the torus centre, y = −z, z = x × y (tangent to the circle).
  const Vec3 ex = -c / c.norm(), ey(0, 0, -1), ez = SimTK::cross(ex, ey);
  auto toCyl = [&](const Vec3& x) { const Vec3 r = x - c; return Vec3(SimTK::dot(r, ex), SimTK::dot(r, ey), SimTK::dot(r, ez)); };
  auto fromCyl = [&](const Vec3& x) { return c + x[0] * ex + x[1] * ey + x[2] * ez; };
  WrapResult cyl = wrapCylinder(toCyl(p), toCyl(q), innerRadius, Quadrant{0, 1});
  if (!cyl.wrapped()) { out.status = cyl.status; return out; }
  out.status = WrapStatus::Wrapped;
  out.r1 = fromCyl(cyl.r1);
  out.r2 = fromCyl(cyl.r2);
  out.arcLength = cyl.arcLength;
  return out;
}

}  // namespace myoknee::muscle
