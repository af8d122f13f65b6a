// Simbody's own GCVSPL fit, used as the oracle for model::GCVSpline. Compiled as C++17 (see
// CMakeLists.txt): Simbody 3.7's SimTKcommon headers do not compile as C++20 with GCC 12
// (ambiguous operator== on its index types).
#include "simbody_spline_oracle.h"

#include <SimTKcommon.h>
#include <simmath/internal/SplineFitter.h>

namespace myoknee::test {

std::vector<double> simbodyGCVSpline(int degree, const std::vector<double>& x, const std::vector<double>& y,
                                     const std::vector<double>& at, int order) {
  const int n = static_cast<int>(x.size());
  SimTK::Vector xs(n), ys(n);
  for (int i = 0; i < n; ++i) {
    xs[i] = x[i];
    ys[i] = y[i];
  }
  // What OpenSim's GCVSpline::createSimTKFunction does with error_variance = 0.
  const SimTK::Spline s = SimTK::SplineFitter<SimTK::Real>::fitFromErrorVariance(degree, xs, ys, 0.0).getSpline();
  std::vector<double> out(at.size());
  for (size_t i = 0; i < at.size(); ++i) out[i] = order == 0 ? s.calcValue(at[i]) : s.calcDerivative(order, at[i]);
  return out;
}

}  // namespace myoknee::test
