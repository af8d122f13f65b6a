#include "myoknee/muscle/millard_curves.h"

#include <algorithm>
#include <cmath>

#include "myoknee/error.h"

namespace myoknee::muscle {
namespace {

// Quintic Bezier value and du-derivative from control values p[0..5] (Bernstein basis).
inline void bezier(const double* p, double u, double& value, double& dvdu) {
  const double v = 1 - u;
  const double u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u;
  const double v2 = v * v, v3 = v2 * v, v4 = v3 * v, v5 = v4 * v;
  value = v5 * p[0] + 5 * u * v4 * p[1] + 10 * u2 * v3 * p[2] + 10 * u3 * v2 * p[3] + 5 * u4 * v * p[4] + u5 * p[5];
  dvdu = 5 * (v4 * (p[1] - p[0]) + 4 * u * v3 * (p[2] - p[1]) + 6 * u2 * v2 * (p[3] - p[2]) +
              4 * u3 * v * (p[4] - p[3]) + u4 * (p[5] - p[4]));
}

// OpenSim's scaleCurviness: curviness ∈ [0, 1] → control-point fraction c ∈ [0.1, 0.9].
inline double scaleCurviness(double curviness) { return 0.1 + 0.8 * curviness; }

void require(bool ok, const std::string& what) {
  if (!ok) throw InputError(inputMessage("", "", what));
}

}  // namespace

void BezierCurve::addCorner(double x0, double y0, double dydx0, double x1, double y1, double dydx1, double c) {
  require(n_ < kMaxSegments, "a Bezier curve has at most 5 segments");
  // Intersection of the two end tangents (midpoint when they are parallel).
  double xC = std::abs(dydx0 - dydx1) > std::sqrt(2.220446049250313e-16)
                  ? (y1 - y0 - x1 * dydx1 + x0 * dydx0) / (dydx0 - dydx1)
                  : 0.5 * (x0 + x1);
  const double yC = (xC - x1) * dydx1 + y1;
  const double a = (xC - x0) * (xC - x0) + (yC - y0) * (yC - y0);
  const double b = (xC - x1) * (xC - x1) + (yC - y1) * (yC - y1);
  const double d = (x1 - x0) * (x1 - x0) + (y1 - y0) * (y1 - y0);
  require(d > a && d > b, "curve parameters do not form a C-shaped Bezier corner (tangent intersection outside the segment)");
  const double xm0 = x0 + c * (xC - x0), ym0 = y0 + c * (yC - y0);
  const double xm1 = x1 + c * (xC - x1), ym1 = y1 + c * (yC - y1);
  const double xs[6] = {x0, xm0, xm0, xm1, xm1, x1}, ys[6] = {y0, ym0, ym0, ym1, ym1, y1};
  std::copy(xs, xs + 6, px_[n_]);
  std::copy(ys, ys + 6, py_[n_]);
  ++n_;
}

void BezierCurve::setExtrapolation(double xl, double yl, double sl, double xr, double yr, double sr) {
  x0_ = xl, y0_ = yl, dydx0_ = sl, x1_ = xr, y1_ = yr, dydx1_ = sr;
}

CurveValue BezierCurve::evaluate(double x) const {
  if (x < x0_) return {y0_ + dydx0_ * (x - x0_), dydx0_};
  if (x > x1_) return {y1_ + dydx1_ * (x - x1_), dydx1_};
  int i = 0;
  while (i < n_ - 1 && x >= px_[i][5]) ++i;
  const double* X = px_[i];
  const double* Y = py_[i];
  // Solve x(u) = x on [0, 1]: Newton from the chord estimate, kept inside a shrinking bracket.
  double lo = 0, hi = 1;
  double u = std::clamp((x - X[0]) / (X[5] - X[0]), 0.0, 1.0);
  const double tol = 1e-15 * std::max(1.0, std::abs(X[5] - X[0]));
  double xu = 0, dxdu = 0;
  for (int it = 0; it < 60; ++it) {
    bezier(X, u, xu, dxdu);
    const double r = xu - x;
    if (std::abs(r) <= tol) break;
    if (r > 0) hi = u; else lo = u;
    double next = dxdu > 0 ? u - r / dxdu : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (hi - lo < 1e-16) break;
    u = next;
  }
  bezier(X, u, xu, dxdu);
  double yu = 0, dydu = 0;
  bezier(Y, u, yu, dydu);
  return {yu, dydu / dxdu};
}

BezierCurve buildActiveForceLengthCurve(const ActiveForceLengthParams& p) {
  const double x0 = p.minNormActiveFibreLength, x1 = p.transitionNormFibreLength, x2 = 1.0,
               x3 = p.maxNormActiveFibreLength, ylow = p.minimumValue, dydx = p.shallowAscendingSlope;
  const double rootEps = std::sqrt(2.220446049250313e-16);
  require(x0 >= 0 && x1 > x0 + rootEps && x2 > x1 + rootEps && x3 > x2 + rootEps,
          "ActiveForceLengthCurve: 0 <= min_norm_active_fiber_length < transition_norm_fiber_length < 1 < max_norm_active_fiber_length is required");
  require(ylow >= 0, "ActiveForceLengthCurve: minimum_value must be >= 0");
  require(dydx >= 0 && dydx < (1 - ylow) / (x2 - x1), "ActiveForceLengthCurve: shallow_ascending_slope must lie in [0, (1 - minimum_value)/(1 - transition_norm_fiber_length))");
  const double c = scaleCurviness(1.0);
  const double xDelta = 0.05 * x2;  // half-width of the plateau shoulder
  const double xs = x2 - xDelta;
  const double y0 = 0, dydx0 = 0;
  const double y1 = 1 - dydx * (xs - x1);
  const double dydx01 = 1.25 * (y1 - y0) / (x1 - x0);
  const double x01 = x0 + 0.5 * (x1 - x0), y01 = y0 + 0.5 * (y1 - y0);
  const double x1s = x1 + 0.5 * (xs - x1), y1s = y1 + 0.5 * (1 - y1), dydx1s = dydx;
  const double y2 = 1, dydx2 = 0, y3 = 0, dydx3 = 0;
  const double x23 = (x2 + xDelta) + 0.5 * (x3 - (x2 + xDelta)), y23 = y2 + 0.5 * (y3 - y2);
  const double dydx23 = (y3 - y2) / ((x3 - xDelta) - (x2 + xDelta));
  BezierCurve k;
  k.addCorner(x0, ylow, dydx0, x01, y01, dydx01, c);
  k.addCorner(x01, y01, dydx01, x1s, y1s, dydx1s, c);
  k.addCorner(x1s, y1s, dydx1s, x2, y2, dydx2, c);
  k.addCorner(x2, y2, dydx2, x23, y23, dydx23, c);
  k.addCorner(x23, y23, dydx23, x3, ylow, dydx3, c);
  k.setExtrapolation(x0, ylow, 0, x3, ylow, 0);
  return k;
}

BezierCurve buildForceVelocityCurve(const ForceVelocityParams& p) {
  const double fmaxE = p.maxEccentricVelocityForceMultiplier, dydxC = p.concentricSlopeAtVmax,
               dydxNearC = p.concentricSlopeNearVmax, dydxIso = p.isometricSlope, dydxE = p.eccentricSlopeAtVmax,
               dydxNearE = p.eccentricSlopeNearVmax;
  require(fmaxE > 1, "ForceVelocityCurve: max_eccentric_velocity_force_multiplier must be > 1");
  require(dydxC >= 0 && dydxC < 1, "ForceVelocityCurve: concentric_slope_at_vmax must lie in [0, 1)");
  require(dydxNearC > dydxC && dydxNearC <= 1, "ForceVelocityCurve: concentric_slope_near_vmax must lie in (concentric_slope_at_vmax, 1]");
  require(dydxIso > 1, "ForceVelocityCurve: isometric_slope must be > 1");
  require(dydxE >= 0 && dydxE < fmaxE - 1, "ForceVelocityCurve: eccentric_slope_at_vmax must lie in [0, max_eccentric_velocity_force_multiplier - 1)");
  require(dydxNearE >= dydxE && dydxNearE < fmaxE - 1, "ForceVelocityCurve: eccentric_slope_near_vmax must lie in [eccentric_slope_at_vmax, max_eccentric_velocity_force_multiplier - 1)");
  require(p.concentricCurviness >= 0 && p.concentricCurviness <= 1 && p.eccentricCurviness >= 0 && p.eccentricCurviness <= 1,
          "ForceVelocityCurve: curviness must lie in [0, 1]");
  const double cC = scaleCurviness(p.concentricCurviness), cE = scaleCurviness(p.eccentricCurviness);
  const double xC = -1, yC = 0, xNearC = -0.9;
  const double yNearC = yC + 0.5 * dydxNearC * (xNearC - xC) + 0.5 * dydxC * (xNearC - xC);
  const double xIso = 0, yIso = 1, xE = 1, yE = fmaxE, xNearE = 0.9;
  const double yNearE = yE + 0.5 * dydxNearE * (xNearE - xE) + 0.5 * dydxE * (xNearE - xE);
  BezierCurve k;
  k.addCorner(xC, yC, dydxC, xNearC, yNearC, dydxNearC, cC);
  k.addCorner(xNearC, yNearC, dydxNearC, xIso, yIso, dydxIso, cC);
  k.addCorner(xIso, yIso, dydxIso, xNearE, yNearE, dydxNearE, cE);
  k.addCorner(xNearE, yNearE, dydxNearE, xE, yE, dydxE, cE);
  k.setExtrapolation(xC, yC, dydxC, xE, yE, dydxE);
  return k;
}

BezierCurve buildFibreForceLengthCurve(const FibreForceLengthParams& p) {
  const double e0 = p.strainAtZeroForce, e1 = p.strainAtOneNormForce;
  require(e1 > e0, "FiberForceLengthCurve: strain_at_one_norm_force must exceed strain_at_zero_force");
  const bool kLowSet = p.stiffnessAtLowForce >= 0, kIsoSet = p.stiffnessAtOneNormForce >= 0, cSet = p.curviness >= 0;
  require((kLowSet && kIsoSet && cSet) || (!kLowSet && !kIsoSet && !cSet),
          "FiberForceLengthCurve: stiffness_at_low_force, stiffness_at_one_norm_force and curviness must all be set or all be absent");
  const double kIso = kIsoSet ? p.stiffnessAtOneNormForce : 2.0 / (e1 - e0);
  const double kLow = kLowSet ? p.stiffnessAtLowForce : 0.2;
  const double curv = cSet ? p.curviness : 0.75;
  require(kIso > 1.0 / (e1 - e0), "FiberForceLengthCurve: stiffness_at_one_norm_force must exceed 1/(strain_at_one_norm_force - strain_at_zero_force)");
  require(kLow > 0 && kLow < 1.0 / (e1 - e0), "FiberForceLengthCurve: stiffness_at_low_force must lie in (0, 1/(strain_at_one_norm_force - strain_at_zero_force))");
  require(curv >= 0 && curv <= 1, "FiberForceLengthCurve: curviness must lie in [0, 1]");
  const double c = scaleCurviness(curv);
  const double xZero = 1 + e0, yZero = 0, xIso = 1 + e1, yIso = 1;
  const double deltaX = std::min(0.1 * (1.0 / kIso), 0.1 * (xIso - xZero));
  const double xLow = xZero + deltaX, xFoot = xZero + 0.5 * (xLow - xZero), yLow = kLow * (xLow - xFoot);
  BezierCurve k;
  k.addCorner(xZero, yZero, 0, xLow, yLow, kLow, c);
  k.addCorner(xLow, yLow, kLow, xIso, yIso, kIso, c);
  k.setExtrapolation(xZero, yZero, 0, xIso, yIso, kIso);
  return k;
}

BezierCurve buildTendonForceLengthCurve(const TendonForceLengthParams& p) {
  const double eIso = p.strainAtOneNormForce;
  require(eIso > 0, "TendonForceLengthCurve: strain_at_one_norm_force must be > 0");
  const bool kSet = p.stiffnessAtOneNormForce >= 0, fSet = p.normForceAtToeEnd >= 0, cSet = p.curviness >= 0;
  require((kSet && fSet && cSet) || (!kSet && !fSet && !cSet),
          "TendonForceLengthCurve: stiffness_at_one_norm_force, norm_force_at_toe_end and curviness must all be set or all be absent");
  const double kIso = kSet ? p.stiffnessAtOneNormForce : 1.375 / eIso;
  const double fToe = fSet ? p.normForceAtToeEnd : 2.0 / 3.0;
  const double curv = cSet ? p.curviness : 0.5;
  require(fToe > 0 && fToe < 1, "TendonForceLengthCurve: norm_force_at_toe_end must lie in (0, 1)");
  require(kIso > 1 / eIso, "TendonForceLengthCurve: stiffness_at_one_norm_force must exceed 1/strain_at_one_norm_force");
  require(curv >= 0 && curv <= 1, "TendonForceLengthCurve: curviness must lie in [0, 1]");
  const double c = scaleCurviness(curv);
  const double x0 = 1, y0 = 0, xIso = 1 + eIso, yIso = 1;
  const double yToe = fToe, xToe = (yToe - 1) / kIso + xIso;
  const double xFoot = 1 + (xToe - 1) / 10, yFoot = 0;
  const double yToeMid = 0.5 * yToe, xToeMid = (yToeMid - yIso) / kIso + xIso;
  const double dydxToeMid = (yToeMid - yFoot) / (xToeMid - xFoot);
  const double xToeCtrl = xFoot + 0.5 * (xToeMid - xFoot), yToeCtrl = yFoot + dydxToeMid * (xToeCtrl - xFoot);
  BezierCurve k;
  k.addCorner(x0, y0, 0, xToeCtrl, yToeCtrl, dydxToeMid, c);
  k.addCorner(xToeCtrl, yToeCtrl, dydxToeMid, xToe, yToe, kIso, c);
  k.setExtrapolation(x0, y0, 0, xToe, yToe, kIso);
  return k;
}

MillardCurves buildMillardCurves(const MillardCurveParameters& p, const std::string& muscle) {
  try {
    return {buildActiveForceLengthCurve(p.activeForceLength), buildForceVelocityCurve(p.forceVelocity),
            buildFibreForceLengthCurve(p.fibreForceLength), buildTendonForceLengthCurve(p.tendonForceLength)};
  } catch (const InputError& e) {
    if (muscle.empty()) throw;
    throw InputError(inputMessage("", "muscle " + muscle, e.what()));
  }
}

}  // namespace myoknee::muscle
