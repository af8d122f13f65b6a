// Simbody's SplineFitter as a test oracle (no Simbody headers here, so C++20 tests can use it).
#pragma once

#include <vector>

namespace myoknee::test {

/// SimTK::SplineFitter::fitFromErrorVariance(degree, x, y, 0) evaluated (order 0..) at `at`.
/// Debian's Simbody is built with assertions on: every t must lie in [x.front(), x.back()].
std::vector<double> simbodyGCVSpline(int degree, const std::vector<double>& x, const std::vector<double>& y,
                                     const std::vector<double>& at, int order);

}  // namespace myoknee::test
