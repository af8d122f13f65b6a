// The Millard2012 muscle curves as OpenSim 4 builds them by default (Millard et al. 2013,
// J Biomech Eng 135(2):021005; OpenSim's SmoothSegmentedFunctionFactory): C¹/C² chains of quintic
// Bezier "corner" segments built from a few curve parameters, evaluated as y(x) by inverting
// x(u) on the segment (Newton with a bisection safeguard), linearly extrapolated outside the
// Bezier range with the end slopes. All quantities are normalised (lengths by the optimal fibre
// length or tendon slack length, velocities by lopt·vmax, forces by Fmax).
// The curves are built once from the parameters; evaluation does not allocate.
#pragma once

#include "myoknee/model/muscle_parameters.h"

#include <string>

namespace myoknee::muscle {

/// y and dy/dx of a curve at x.
struct CurveValue {
  double value = 0, derivative = 0;
};

/// A chain of up to 5 quintic Bezier segments (OpenSim's SmoothSegmentedFunction without the
/// integral). Segment i has control points (x[i][k], y[i][k]), k = 0..5, with x monotone in u.
class BezierCurve {
 public:
  static constexpr int kMaxSegments = 5;
  BezierCurve() = default;

  /// Appends the corner segment from (x0, y0) with slope dydx0 to (x1, y1) with slope dydx1:
  /// control points at the ends, twice at each end moved by `c` towards the tangents'
  /// intersection (c = 0.1 + 0.8·curviness; OpenSim's calcQuinticBezierCornerControlPoints).
  void addCorner(double x0, double y0, double dydx0, double x1, double y1, double dydx1, double c);

  /// Sets the linear extrapolation left of the first and right of the last segment.
  void setExtrapolation(double xLeft, double yLeft, double slopeLeft, double xRight, double yRight,
                        double slopeRight);

  CurveValue evaluate(double x) const;
  double value(double x) const { return evaluate(x).value; }
  double derivative(double x) const { return evaluate(x).derivative; }

  int segments() const { return n_; }
  double controlX(int seg, int k) const { return px_[seg][k]; }
  double controlY(int seg, int k) const { return py_[seg][k]; }
  double xBegin() const { return x0_; }
  double xEnd() const { return x1_; }

 private:
  int n_ = 0;
  double px_[kMaxSegments][6] = {}, py_[kMaxSegments][6] = {};
  double x0_ = 0, y0_ = 0, dydx0_ = 0, x1_ = 0, y1_ = 0, dydx1_ = 0;
};

/// The curves' parameters are the model's (model/muscle_parameters.h, OpenSim 4 defaults).
using model::ActiveForceLengthParams;
using model::FibreForceLengthParams;
using model::ForceVelocityParams;
using model::MillardCurveParameters;
using model::TendonForceLengthParams;

/// Builders (throw InputError when the parameters violate OpenSim's constraints).
BezierCurve buildActiveForceLengthCurve(const ActiveForceLengthParams& p);
BezierCurve buildForceVelocityCurve(const ForceVelocityParams& p);
BezierCurve buildFibreForceLengthCurve(const FibreForceLengthParams& p);
BezierCurve buildTendonForceLengthCurve(const TendonForceLengthParams& p);

/// The four curves of one Millard2012EquilibriumMuscle.
struct MillardCurves {
  BezierCurve activeForceLength, forceVelocity, fibreForceLength, tendonForceLength;
};

/// The four curves from a muscle's curve parameters. `muscle` names the muscle in error messages.
MillardCurves buildMillardCurves(const MillardCurveParameters& parameters, const std::string& muscle = "");

}  // namespace myoknee::muscle
