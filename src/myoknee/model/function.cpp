#include "myoknee/model/function.h"

#include "myoknee/error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace myoknee::model {
namespace {

// OpenSim/Common/SimmMacros.h: spacing floor and end-point tolerance of SimmSpline and
// PiecewiseLinearFunction.
constexpr double kTinyNumber = 1e-7;
constexpr double kRoundoffError = 2e-13;

bool equalWithinError(double a, double b) { return std::abs(a - b) <= kRoundoffError; }

const char* kindName(FunctionSpec::Kind k) {
  switch (k) {
    case FunctionSpec::Kind::Constant: return "Constant";
    case FunctionSpec::Kind::Linear: return "LinearFunction";
    case FunctionSpec::Kind::SimmSpline: return "SimmSpline";
    case FunctionSpec::Kind::PiecewiseLinear: return "PiecewiseLinearFunction";
    case FunctionSpec::Kind::Polynomial: return "PolynomialFunction";
    case FunctionSpec::Kind::GCVSpline: return "GCVSpline";
    case FunctionSpec::Kind::Multiplier: return "MultiplierFunction";
  }
  return "Function";
}

// Knots of a SimmSpline or PiecewiseLinearFunction: same size, at least 2, finite, increasing.
void checkKnots(const FunctionSpec& s) {
  const std::string kind = kindName(s.kind);
  if (s.x.size() != s.y.size())
    throw InputError(kind + ": x has " + std::to_string(s.x.size()) + " values but y has " + std::to_string(s.y.size()));
  if (s.x.size() < 2) throw InputError(kind + ": needs at least 2 points, got " + std::to_string(s.x.size()));
  for (size_t i = 0; i < s.x.size(); ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]))
      throw InputError(kind + ": point " + std::to_string(i) + " is not finite");
    if (i > 0 && !(s.x[i] > s.x[i - 1]))
      throw InputError(kind + ": x must be strictly increasing (x[" + std::to_string(i) + "] <= x[" + std::to_string(i - 1) + "])");
  }
}

}  // namespace

Function1D::Function1D(const FunctionSpec& spec) : spec_(spec) {
  using K = FunctionSpec::Kind;
  switch (spec_.kind) {
    case K::Constant:
      if (!std::isfinite(spec_.value)) throw InputError("Constant: value is not finite");
      break;
    case K::Linear:
      if (spec_.coefficients.size() != 2)
        throw InputError("LinearFunction: expected 2 coefficients {slope, intercept}, got " +
                         std::to_string(spec_.coefficients.size()));
      coef_ = spec_.coefficients;
      break;
    case K::Polynomial:
      if (spec_.coefficients.empty()) throw InputError("PolynomialFunction: no coefficients");
      coef_ = spec_.coefficients;
      break;
    case K::Multiplier:
      if (!spec_.inner) throw InputError("MultiplierFunction: no inner function");
      if (!std::isfinite(spec_.scale)) throw InputError("MultiplierFunction: scale is not finite");
      inner_ = std::make_shared<const Function1D>(*spec_.inner);
      break;
    case K::GCVSpline:
      gcv_ = model::GCVSpline(spec_.degree, spec_.x, spec_.y);
      break;
    case K::PiecewiseLinear: {
      checkKnots(spec_);
      // OpenSim PiecewiseLinearFunction::calcCoefficients: b_i = (y_{i+1}-y_i)/max(TINY, dx_i),
      // the last slope repeated.
      const size_t n = spec_.x.size();
      b_.assign(n, 0.0);
      for (size_t i = 0; i + 1 < n; ++i)
        b_[i] = (spec_.y[i + 1] - spec_.y[i]) / std::max(kTinyNumber, spec_.x[i + 1] - spec_.x[i]);
      b_[n - 1] = b_[n - 2];
      break;
    }
    case K::SimmSpline: {
      checkKnots(spec_);
      // Forsythe, Malcolm & Moler (1977) cubic spline, as OpenSim SimmSpline::calcCoefficients:
      // s(x) = y_i + b_i dx + c_i dx^2 + d_i dx^3 with sigma_i = s''(x_i)/6 solving
      //   h_{i-1} sigma_{i-1} + 2(h_{i-1}+h_i) sigma_i + h_i sigma_{i+1} = D_i - D_{i-1}
      // (D_i = (y_{i+1}-y_i)/h_i) and the end conditions that s''' at each end equals the third
      // divided difference of the four end points (n > 3); with n = 3 s''' = 0 at the ends, with
      // n = 2 the line. Every spacing is floored at TINY_NUMBER as OpenSim does.
      const std::vector<double>& x = spec_.x;
      const std::vector<double>& y = spec_.y;
      const int n = static_cast<int>(x.size());
      b_.assign(n, 0.0);
      c_.assign(n, 0.0);
      d_.assign(n, 0.0);
      auto gap = [&](int hi, int lo) { return std::max(kTinyNumber, x[hi] - x[lo]); };
      if (n == 2) {
        b_[0] = b_[1] = (y[1] - y[0]) / gap(1, 0);
        break;
      }
      // Tridiagonal system: diag in b, off-diagonal (the spacings h) in d, right side in c.
      std::vector<double>& diag = b_;
      std::vector<double>& off = d_;
      std::vector<double>& rhs = c_;
      off[0] = gap(1, 0);
      rhs[1] = (y[1] - y[0]) / off[0];
      for (int i = 1; i < n - 1; ++i) {
        off[i] = gap(i + 1, i);
        diag[i] = 2.0 * (off[i - 1] + off[i]);
        rhs[i + 1] = (y[i + 1] - y[i]) / off[i];
        rhs[i] = rhs[i + 1] - rhs[i];
      }
      // End rows: -h0 sigma_0 + h0 sigma_1 = h0^2 D3_left ; h sigma_{n-2} - h sigma_{n-1} = -h^2 D3_right.
      diag[0] = -off[0];
      diag[n - 1] = -off[n - 2];
      rhs[0] = 0.0;
      rhs[n - 1] = 0.0;
      if (n > 3) {
        const double left = rhs[2] / gap(3, 1) - rhs[1] / gap(2, 0);
        const double right = rhs[n - 2] / gap(n - 1, n - 3) - rhs[n - 3] / gap(n - 2, n - 4);
        rhs[0] = left * off[0] * off[0] / gap(3, 0);
        rhs[n - 1] = -right * off[n - 2] * off[n - 2] / gap(n - 1, n - 4);
      }
      // Gaussian elimination without pivoting (Thomas algorithm), then back substitution.
      for (int i = 1; i < n; ++i) {
        const double t = off[i - 1] / diag[i - 1];
        diag[i] -= t * off[i - 1];
        rhs[i] -= t * rhs[i - 1];
      }
      rhs[n - 1] /= diag[n - 1];
      for (int i = n - 2; i >= 0; --i) rhs[i] = (rhs[i] - off[i] * rhs[i + 1]) / diag[i];
      // Polynomial coefficients from sigma (now in c): b_i = D_i - h_i (sigma_{i+1} + 2 sigma_i),
      // c_i = 3 sigma_i, d_i = (sigma_{i+1} - sigma_i)/h_i; at the last knot the end slope
      // b = D_{n-2} + h_{n-2} (sigma_{n-2} + 2 sigma_{n-1}) and d repeats the last interval's.
      std::vector<double>& sigma = c_;
      b_[n - 1] = (y[n - 1] - y[n - 2]) / off[n - 2] + off[n - 2] * (sigma[n - 2] + 2.0 * sigma[n - 1]);
      for (int i = 0; i < n - 1; ++i) {
        b_[i] = (y[i + 1] - y[i]) / off[i] - off[i] * (sigma[i + 1] + 2.0 * sigma[i]);
        d_[i] = (sigma[i + 1] - sigma[i]) / off[i];
        c_[i] = 3.0 * sigma[i];
      }
      c_[n - 1] *= 3.0;
      d_[n - 1] = d_[n - 2];
      break;
    }
  }
}

int Function1D::intervalOf(double x) const {
  // OpenSim's bisection (SimmSpline / PiecewiseLinearFunction calcValue) for x strictly inside
  // (x0, xn-1): k with x_k <= x <= x_{k+1}, found by halving [lo, hi) from [0, n).
  const std::vector<double>& xs = spec_.x;
  const int n = static_cast<int>(xs.size());
  if (n < 3) return 0;
  int lo = 0, hi = n;
  while (true) {
    const int k = (lo + hi) / 2;
    if (x < xs[k]) hi = k;
    else if (x > xs[k + 1]) lo = k;
    else return k;
  }
}

double Function1D::calcSimmSpline(double x, int order) const {
  const std::vector<double>& xs = spec_.x;
  const std::vector<double>& ys = spec_.y;
  const int n = static_cast<int>(xs.size());
  // Outside the knots: linear extrapolation with the end slope (OpenSim SimmSpline::calcValue).
  if (x < xs[0]) return order == 0 ? ys[0] + (x - xs[0]) * b_[0] : (order == 1 ? b_[0] : 0.0);
  if (x > xs[n - 1]) return order == 0 ? ys[n - 1] + (x - xs[n - 1]) * b_[n - 1] : (order == 1 ? b_[n - 1] : 0.0);
  // At an end knot (within ROUNDOFF_ERROR) the stored end values.
  int k;
  if (equalWithinError(x, xs[0])) {
    if (order == 0) return ys[0];
    k = 0;
    x = xs[0];
  } else if (equalWithinError(x, xs[n - 1])) {
    if (order == 0) return ys[n - 1];
    if (order == 1) return b_[n - 1];
    if (order == 2) return 2.0 * c_[n - 1];
    return 6.0 * d_[n - 1];
  } else {
    k = intervalOf(x);
  }
  const double dx = x - xs[k];
  switch (order) {
    case 0: return ys[k] + dx * (b_[k] + dx * (c_[k] + dx * d_[k]));
    case 1: return b_[k] + dx * (2.0 * c_[k] + 3.0 * dx * d_[k]);
    case 2: return 2.0 * c_[k] + 6.0 * dx * d_[k];
    default: return 6.0 * d_[k];
  }
}

double Function1D::calcPiecewiseLinear(double x, int order) const {
  const std::vector<double>& xs = spec_.x;
  const std::vector<double>& ys = spec_.y;
  const int n = static_cast<int>(xs.size());
  if (order >= 2) return 0.0;
  // Outside the knots: continue the end segments (OpenSim PiecewiseLinearFunction::calcValue).
  if (x < xs[0]) return order == 0 ? ys[0] + (x - xs[0]) * b_[0] : b_[0];
  if (x > xs[n - 1]) return order == 0 ? ys[n - 1] + (x - xs[n - 1]) * b_[n - 1] : b_[n - 1];
  if (equalWithinError(x, xs[0])) return order == 0 ? ys[0] : b_[0];
  if (equalWithinError(x, xs[n - 1])) return order == 0 ? ys[n - 1] : b_[n - 1];
  const int k = intervalOf(x);
  return order == 0 ? ys[k] + (x - xs[k]) * b_[k] : b_[k];
}

double Function1D::calcPolynomial(double x, int order) const {
  // f = c_0 x^N + c_1 x^(N-1) + ... + c_N (SimTK::Function::Polynomial): Horner on the
  // differentiated coefficients c_i (N-i)!/(N-i-order)!.
  const int degree = static_cast<int>(coef_.size()) - 1;
  double value = 0.0;
  for (int i = 0; i <= degree - order; ++i) {
    double c = coef_[i];
    for (int j = 0; j < order; ++j) c *= static_cast<double>(degree - i - j);
    value = value * x + c;
  }
  return value;
}

double Function1D::calc(double x, int order) const {
  using K = FunctionSpec::Kind;
  if (order < 0) return std::numeric_limits<double>::quiet_NaN();
  switch (spec_.kind) {
    case K::Constant: return order == 0 ? spec_.value : 0.0;
    case K::Linear: return order == 0 ? coef_[0] * x + coef_[1] : (order == 1 ? coef_[0] : 0.0);
    case K::Polynomial: return calcPolynomial(x, order);
    case K::Multiplier: return spec_.scale * inner_->calc(x, order);
    case K::GCVSpline: return gcv_.calc(x, order);
    case K::PiecewiseLinear: return calcPiecewiseLinear(x, order);
    case K::SimmSpline: return calcSimmSpline(x, order);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace myoknee::model
