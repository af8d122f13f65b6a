#include "myoknee/muscle/ceinms_muscle.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "myoknee/error.h"

namespace myoknee::muscle {

void fmmSpline(const double* x, const double* y, std::size_t n, double* b, double* c, double* d) {
  for (std::size_t i = 0; i < n; ++i) b[i] = c[i] = d[i] = 0;
  if (n == 2) {
    b[0] = b[1] = (y[1] - y[0]) / (x[1] - x[0]);
    return;
  }
  // Forsythe, Malcolm & Moler (1977) SPLINE: tridiagonal system with b = diagonal, d = off-diagonal,
  // c = right-hand side, then the coefficients of y_i + b_i·dx + c_i·dx² + d_i·dx³.
  const std::size_t m = n - 1;
  d[0] = x[1] - x[0];
  c[1] = (y[1] - y[0]) / d[0];
  for (std::size_t i = 1; i < m; ++i) {
    d[i] = x[i + 1] - x[i];
    b[i] = 2 * (d[i - 1] + d[i]);
    c[i + 1] = (y[i + 1] - y[i]) / d[i];
    c[i] = c[i + 1] - c[i];
  }
  b[0] = -d[0];
  b[m] = -d[m - 1];
  c[0] = c[m] = 0;
  if (n > 3) {  // end third derivatives from third divided differences
    c[0] = c[2] / (x[3] - x[1]) - c[1] / (x[2] - x[0]);
    c[m] = c[m - 1] / (x[m] - x[m - 2]) - c[m - 2] / (x[m - 1] - x[m - 3]);
    c[0] = c[0] * d[0] * d[0] / (x[3] - x[0]);
    c[m] = -c[m] * d[m - 1] * d[m - 1] / (x[m] - x[m - 3]);
  }
  for (std::size_t i = 1; i < n; ++i) {
    const double t = d[i - 1] / b[i - 1];
    b[i] -= t * d[i - 1];
    c[i] -= t * c[i - 1];
  }
  c[m] /= b[m];
  for (std::size_t j = 0; j < m; ++j) {
    const std::size_t i = m - 1 - j;
    c[i] = (c[i] - d[i] * c[i + 1]) / b[i];
  }
  b[m] = (y[m] - y[m - 1]) / d[m - 1] + d[m - 1] * (c[m - 1] + 2 * c[m]);
  for (std::size_t i = 0; i < m; ++i) {
    b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2 * c[i]);
    d[i] = (c[i + 1] - c[i]) / d[i];
    c[i] *= 3;
  }
  c[m] *= 3;
  d[m] = d[m - 1];
}

CeinmsCurve::CeinmsCurve(std::vector<double> x, std::vector<double> y) : x_(std::move(x)), y_(std::move(y)) {
  const std::size_t n = x_.size();
  if (n < 2 || y_.size() != n)
    throw InputError(inputMessage("", "curve", "needs at least 2 points and as many y as x values"));
  for (std::size_t i = 1; i < n; ++i)
    if (!(x_[i] > x_[i - 1])) throw InputError(inputMessage("", "curve", "x points must be strictly increasing"));
  b_.assign(n, 0.0);
  c_.assign(n, 0.0);
  d_.assign(n, 0.0);
  fmmSpline(x_.data(), y_.data(), n, b_.data(), c_.data(), d_.data());
}

std::size_t CeinmsCurve::segment(double x) const {
  const auto it = std::upper_bound(x_.begin(), x_.end(), x);
  const std::size_t k = static_cast<std::size_t>(it - x_.begin());
  return k == 0 ? 0 : std::min(k - 1, x_.size() - 2);
}

double CeinmsCurve::value(double x) const {
  if (x <= x_.front()) return y_.front();
  if (x >= x_.back()) return y_.back();
  const std::size_t k = segment(x);
  const double dx = x - x_[k];
  return y_[k] + dx * (b_[k] + dx * (c_[k] + dx * d_[k]));
}

double CeinmsCurve::derivative(double x) const {
  if (x < x_.front() || x > x_.back()) return 0;
  const std::size_t k = segment(x);
  const double dx = x - x_[k];
  return b_[k] + dx * (2 * c_[k] + 3 * dx * d_[k]);
}

CeinmsCurves CeinmsCurves::defaults() {
  CeinmsCurves c;
  c.activeForceLength = CeinmsCurve(
      {-5, 0, 0.401, 0.402, 0.4035, 0.52725, 0.62875, 0.71875, 0.86125, 1.045, 1.2175, 1.43875, 1.61875, 1.62, 1.621, 2.2, 5},
      {0, 0, 0, 0, 0, 0.226667, 0.636667, 0.856667, 0.95, 0.993333, 0.77, 0.246667, 0, 0, 0, 0, 0});
  c.passiveForceLength = CeinmsCurve({-5, 0.998, 0.999, 1, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.601, 1.602, 5},
                                     {0, 0, 0, 0, 0.035, 0.12, 0.26, 0.55, 1.17, 2, 2, 2, 2});
  c.forceVelocity = CeinmsCurve({-10, -1, -0.6, -0.3, -0.1, 0, 0.1, 0.3, 0.6, 0.8, 10},
                                {0, 0, 0.08, 0.2, 0.55, 1, 1.4, 1.6, 1.7, 1.75, 1.75});
  c.tendonForceStrain = CeinmsCurve(
      {-10, -0.002, -0.001, 0, 0.00131, 0.00281, 0.00431, 0.00581, 0.00731, 0.00881, 0.0103, 0.0118, 0.0123, 9.2, 9.201, 9.202, 20},
      {0, 0, 0, 0, 0.0108, 0.0257, 0.0435, 0.0652, 0.0915, 0.123, 0.161, 0.208, 0.227, 345, 345, 345, 345});
  return c;
}

double ceinmsPennation(double lRef, double phiRef, double lm) {
  const double v = lRef * std::sin(phiRef) / lm;
  if (v <= 0) return 0;
  if (v >= 1) return 0.5 * 3.14159265358979323846;
  return std::asin(v);
}

double ceinmsStiffFibreLength(const CeinmsMtuParameters& p, double lmt, double a, CeinmsForceVariant variant) {
  const double l0 = variant == CeinmsForceVariant::legacy2013 ? ceinmsOptimalFibreLength(p, a) : p.optimalFibreLength;
  const double h = l0 * std::sin(p.pennationAngleAtOptimal);
  const double along = lmt - p.tendonSlackLength;
  return std::sqrt(h * h + along * along);
}

CeinmsFibreForce ceinmsFibreForce(const CeinmsCurves& c, const CeinmsMtuParameters& p, double a, double lm, double vm,
                                  CeinmsForceVariant variant) {
  CeinmsFibreForce f;
  const double l0a = ceinmsOptimalFibreLength(p, a);
  double normActive, normPassive;
  if (variant == CeinmsForceVariant::legacy2013) {
    normActive = normPassive = lm / l0a;
    f.normFibreVelocity = 0.002 * vm / l0a;
    f.pennation = ceinmsPennation(l0a, p.pennationAngleAtOptimal, lm);
  } else {
    normActive = lm / l0a;
    normPassive = lm / p.optimalFibreLength;
    f.normFibreVelocity = std::clamp(vm / p.optimalFibreLength, -p.maxContractionVelocity, p.maxContractionVelocity) /
                          p.maxContractionVelocity;
    f.pennation = ceinmsPennation(p.optimalFibreLength, p.pennationAngleAtOptimal, lm);
  }
  f.normFibreLength = normActive;
  f.activeForceLength = c.activeForceLength.value(normActive);
  f.passiveForceLength = c.passiveForceLength.value(normPassive);
  f.forceVelocity = c.forceVelocity.value(f.normFibreVelocity);
  double fibre = f.activeForceLength * f.forceVelocity * a + f.passiveForceLength + p.damping * f.normFibreVelocity;
  if (variant == CeinmsForceVariant::spec) fibre = std::max(0.0, fibre);
  f.force = p.strengthCoefficient * p.maxIsometricForce * fibre * std::cos(f.pennation);
  return f;
}

double ceinmsTendonForce(const CeinmsCurves& c, const CeinmsMtuParameters& p, double lmt, double lm) {
  const double phi = ceinmsPennation(p.optimalFibreLength, p.pennationAngleAtOptimal, lm);
  const double lt = lmt - lm * std::cos(phi);
  const double strain = (lt - p.tendonSlackLength) / p.tendonSlackLength;
  return p.strengthCoefficient * p.maxIsometricForce * c.tendonForceStrain.value(strain);
}

CeinmsElasticResult ceinmsElasticFibreLength(const CeinmsCurves& c, const CeinmsMtuParameters& p, double a, double lmt,
                                             double lmPrev, double dt, double tol, CeinmsForceVariant variant,
                                             double near) {
  auto g = [&](double lm) {
    const double vm = dt > 0 ? (lm - lmPrev) / dt : 0.0;
    return ceinmsTendonForce(c, p, lmt, lm) - ceinmsFibreForce(c, p, a, lm, vm, variant).force;
  };
  CeinmsElasticResult r;
  const double lmin = 0.2 * p.optimalFibreLength, lmax = 2 * p.optimalFibreLength;
  double lo = lmin, hi = lmax;
  double glo, ghi;
  if (near > lmin && near < lmax) {
    // Grow a bracket around the given length until g changes sign (or the full range is reached).
    double half = 0.05 * near;
    lo = std::max(lmin, near - half), hi = std::min(lmax, near + half);
    glo = g(lo), ghi = g(hi);
    while ((glo > 0) == (ghi > 0) && (lo > lmin || hi < lmax)) {
      half *= 1.5;
      const double nlo = std::max(lmin, near - half), nhi = std::min(lmax, near + half);
      if (nlo < lo) lo = nlo, glo = g(lo);
      if ((glo > 0) != (ghi > 0)) break;
      if (nhi > hi) hi = nhi, ghi = g(hi);
    }
  } else {
    glo = g(lo), ghi = g(hi);
  }
  if (glo == 0) return {lo, 0, 0, true};
  if (ghi == 0) return {hi, 0, 0, true};
  if ((glo > 0) == (ghi > 0)) {
    r.bracketed = false;
    r.fibreLength = ceinmsStiffFibreLength(p, lmt);
    r.residual = g(r.fibreLength);
    return r;
  }
  // Illinois false position (a secant/Newton step on the bracket) with bisection every third
  // iteration that does not halve the bracket: always converges, superlinear near the root.
  int side = 0;
  double width = hi - lo;
  double x = lo, gx = glo;
  for (int it = 1; it <= 300; ++it) {
    r.iterations = it;
    x = (lo * ghi - hi * glo) / (ghi - glo);
    if (!(x > lo && x < hi) || (it % 3 == 0 && hi - lo > 0.5 * width)) x = 0.5 * (lo + hi);
    if (it % 3 == 0) width = hi - lo;
    gx = g(x);
    if (std::abs(gx) < tol || hi - lo < 1e-15) break;
    if ((gx > 0) == (glo > 0)) {
      lo = x, glo = gx;
      if (side == -1) ghi *= 0.5;
      side = -1;
    } else {
      hi = x, ghi = gx;
      if (side == 1) glo *= 0.5;
      side = 1;
    }
  }
  r.fibreLength = x;
  r.residual = gx;
  return r;
}

}  // namespace myoknee::muscle
