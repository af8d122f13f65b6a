// Scalar functions of one variable with OpenSim's semantics, precomputed once from a
// FunctionSpec (spline coefficients) and evaluated without allocation in the per-frame loop.
#pragma once

#include "myoknee/model/spec.h"
#include "myoknee/model/gcv_spline.h"

#include <memory>
#include <vector>

namespace myoknee::model {

/// A compiled FunctionSpec. calc(x, order) returns the value (order 0) or the order-th
/// derivative (1..3) at x, exactly as OpenSim's Function::calcValue/calcDerivative would.
/// Throws InputError from the constructor when the spec is invalid (e.g. too few knots,
/// non-increasing x).
///
/// OpenSim semantics reproduced (opensim-core OpenSim/Common, Simbody SimTKcommon Function.h):
///  - Constant: value; every derivative 0.
///  - LinearFunction {slope, intercept}: slope*x + intercept (SimTK::Function::Linear).
///  - PolynomialFunction: coefficients highest power first, f = c0 x^N + ... + cN
///    (SimTK::Function::Polynomial); derivatives of the polynomial, 0 above its degree.
///  - MultiplierFunction: scale * inner(x), derivatives scale * inner^(k)(x).
///  - SimmSpline: Forsythe-Malcolm-Moler cubic spline (see function.cpp); outside [x0, xn-1]
///    the value is extrapolated linearly with the end slope b, the 2nd derivative is 0.
///    OpenSim throws for derivative order 3; here order 3 is 6 d_k inside, 0 outside.
///  - PiecewiseLinearFunction: linear between knots, extrapolated with the end segments'
///    slopes; derivatives of order >= 2 are 0.
///  - GCVSpline: interpolating natural spline of degree 1/3/5/7 (model::GCVSpline), which
///    extrapolates as a polynomial of degree m-1.
class Function1D {
 public:
  explicit Function1D(const FunctionSpec& spec);
  double calc(double x, int order = 0) const;
  const FunctionSpec& spec() const { return spec_; }

 private:
  double calcSimmSpline(double x, int order) const;
  double calcPiecewiseLinear(double x, int order) const;
  double calcPolynomial(double x, int order) const;
  int intervalOf(double x) const;

  FunctionSpec spec_;
  std::vector<double> b_, c_, d_;            // SimmSpline cubic / piecewise-linear slope coefficients
  std::vector<double> coef_;                 // Linear / Polynomial coefficients (highest power first)
  model::GCVSpline gcv_;                    // GCVSpline
  std::shared_ptr<const Function1D> inner_;  // Multiplier
};

}  // namespace myoknee::model
