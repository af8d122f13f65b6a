// The interpolating natural spline of odd degree 2m-1 that OpenSim's GCVSpline evaluates.
//
// What OpenSim 4 does (facts, from opensim-core OpenSim/Common/GCVSpline.cpp and Simbody
// SimTKmath SplineFitter.h, GCVSPLUtil.h, gcvspl.cpp):
//  - A GCVSpline has a degree 1, 3, 5 or 7 (half order m = (degree+1)/2, clamped to 1..4) and
//    needs at least 2m points (OpenSim logs an error and leaves the spline empty below that;
//    Simbody's GCVSPL returns ier=1, "Too few data points"). x must be strictly increasing.
//  - error_variance defaults to 0 (GCVSpline property, GCVSplineSet(degree, storage, 0.0)).
//    createSimTKFunction() calls SimTK::SplineFitter::fitFromErrorVariance(degree, x, y, 0), i.e.
//    Woltring's GCVSPL with mode MD=3, VAL=0, unit weights. With VAL=0 the MD=3 criterion is the
//    mean squared residual, which falls as the smoothing parameter p falls; GCVSPL halves p
//    from 1/el until p*el < 1e-15 and then uses p = 1e-15/el. The result is the natural spline
//    that interpolates the data (up to a relative 1e-15 of smoothing): that is what this class
//    computes, from its definition, without any smoothing.
//  - The natural spline of degree 2m-1 with knots at the data abscissae is a piecewise
//    polynomial of degree 2m-1, continuous with its first 2m-2 derivatives, whose derivatives of
//    order m..2m-2 vanish at x[0] and x[n-1]. Beyond the end knots it continues as the
//    polynomial of degree m-1 with the end knot's value and first m-1 derivatives (SPLDER's
//    extension, interval index 0 or n), so a quintic extrapolates as a quadratic and a linear
//    GCVSpline extrapolates as a constant.
//  - Evaluation (Simbody SplineImpl -> SPLDER): derivatives of order >= 2m (above the degree)
//    are 0. The interval holding t is the l with x[l] <= t < x[l+1]; t >= x[n-1] uses the right
//    extension (so at t = x[n-1] the derivatives of order >= m are 0) and t < x[0] the left one.
//    (Simbody asserts x[0] <= t <= x[n-1] in debug builds only; release builds extrapolate.)
//
// The fit solves for the scaled derivatives of order 1..m-1 at every knot (the Hermite form),
// a sparse linear system of n(m-1) equations; evaluation is a binary search and a Horner sum
// and never allocates.
#pragma once

#include <vector>

namespace myoknee::model {

/// Interpolating natural spline of degree 1, 3, 5 or 7 through (x, y): OpenSim's GCVSpline with
/// error variance 0. Immutable after construction; calc() is thread-safe and allocation-free.
class GCVSpline {
 public:
  GCVSpline() = default;
  /// Fits the spline. Throws InputError when the degree is not 1, 3, 5 or 7, when x and y differ
  /// in size, when there are fewer than degree+1 points, or when x is not strictly increasing or
  /// not finite.
  GCVSpline(int degree, const std::vector<double>& x, const std::vector<double>& y);

  /// Value (order 0) or order-th derivative of the spline at t; 0 for order > degree.
  double calc(double t, int order = 0) const;

  int degree() const { return 2 * m_ - 1; }
  int size() const { return static_cast<int>(x_.size()); }
  bool empty() const { return x_.empty(); }
  const std::vector<double>& x() const { return x_; }

 private:
  int segmentOf(double t) const;

  int m_ = 0;                       // half order
  std::vector<double> x_;           // knots
  // Segment s (0 = left extension, 1..n-1 = interval [x[s-1], x[s]), n = right extension) is
  // q_s(u) = sum_k coef_[s*2m + k] u^k with u = (t - anchor_[s]) * invH_[s].
  std::vector<double> anchor_, invH_, coef_;
};

}  // namespace myoknee::model
