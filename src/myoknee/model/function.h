// Scalar functions of one variable with OpenSim's semantics, precomputed once from a
// FunctionSpec (spline coefficients) and evaluated without allocation in the per-frame loop.
#pragma once

#include "myoknee/model/spec.h"

#include <memory>
#include <vector>

namespace myoknee::model {

/// A compiled FunctionSpec. calc(x, order) returns the value (order 0) or the order-th
/// derivative (1..3) at x, exactly as OpenSim's Function::calcValue/calcDerivative would.
/// Throws InputError from the constructor when the spec is invalid (e.g. too few knots,
/// non-increasing x).
class Function1D {
 public:
  explicit Function1D(const FunctionSpec& spec);
  double calc(double x, int order = 0) const;
  const FunctionSpec& spec() const { return spec_; }

 private:
  FunctionSpec spec_;
  std::vector<double> b_, c_, d_;            // SimmSpline cubic coefficients
  std::vector<double> coef_;                 // GCVSpline B-spline / piecewise coefficients
  std::shared_ptr<const Function1D> inner_;  // Multiplier
};

}  // namespace myoknee::model
