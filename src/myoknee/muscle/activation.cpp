#include "myoknee/muscle/activation.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "myoknee/error.h"

namespace myoknee::muscle {

ActivationFilter makeActivationFilter(double c1, double c2, const char* where) {
  if (!(c1 > -1 && c1 < 1) || !(c2 > -1 && c2 < 1))
    throw InputError(inputMessage("", where ? where : "",
                                  "activation filter coefficients must satisfy -1 < C1, C2 < 1 (got C1 = " +
                                      std::to_string(c1) + ", C2 = " + std::to_string(c2) + ")"));
  ActivationFilter f;
  f.c1 = c1;
  f.c2 = c2;
  f.beta1 = c1 + c2;
  f.beta2 = c1 * c2;
  f.alpha = 1 + f.beta1 + f.beta2;
  return f;
}

double neuralActivation(const ActivationFilter& f, const NeuralState& s, double e) {
  if (f.clampExcitation) e = std::clamp(e, 0.0, 1.0);
  double u1 = s.u1, u2 = s.u2;
  if (s.count == 2) u1 = u2 = 0.5 * (s.e1 + s.e2);  // third sample: remove the start-up transient
  return f.alpha * e - f.beta1 * u1 - f.beta2 * u2;
}

void pushNeural(NeuralState& s, double u, double e) {
  if (s.count == 2) s.u1 = 0.5 * (s.e1 + s.e2);  // the state the third sample was computed from
  s.u2 = s.u1;
  s.u1 = u;
  s.e2 = s.e1;
  s.e1 = e;
  ++s.count;
}

double stepNeural(const ActivationFilter& f, NeuralState& s, double e) {
  const double u = neuralActivation(f, s, e);
  pushNeural(s, u, f.clampExcitation ? std::clamp(e, 0.0, 1.0) : e);
  return u;
}

double exponentialActivation(double u, double A) {
  if (std::abs(A) < 1e-6) return u;
  return std::expm1(A * u) / std::expm1(A);
}

double exponentialActivationSlope(double u, double A) {
  if (std::abs(A) < 1e-6) return 1.0;
  return A * std::exp(A * u) / std::expm1(A);
}

PiecewiseShape makePiecewiseShape(double A) {
  const double cos45 = std::sqrt(0.5);
  if (!(A > 0) || !(A < 0.3085 / cos45))
    throw InputError(inputMessage("", "", "piecewise activation shape factor must lie in (0, 0.436) (got " +
                                              std::to_string(A) + ")"));
  PiecewiseShape s;
  s.x0 = 0.3085 - A * cos45;
  s.y0 = 0.3085 + A * cos45;
  s.m = (1 - s.y0) / (1 - s.x0);
  s.c = s.y0 - s.m * s.x0;
  // Newton on g(p) = p·b(p)/(b(p)·X0 + 1) − m with b(p) = (e^{Y0/p} − 1)/X0; g'(p) by a central
  // difference (the iteration only runs once per muscle).
  auto g = [&](double p) {
    const double b = std::expm1(s.y0 / p) / s.x0;
    return p * b / (b * s.x0 + 1) - s.m;
  };
  double p = 0.05;
  for (int it = 0; it < 1000; ++it) {
    const double h = 1e-7 * std::max(1.0, std::abs(p));
    const double dg = (g(p + h) - g(p - h)) / (2 * h);
    const double step = g(p) / dg;
    double next = p - step;
    if (!(next > 0)) next = 0.5 * p;  // stay in p > 0
    const bool done = std::abs(next - p) < 1e-12;
    p = next;
    if (done) break;
  }
  s.p = p;
  s.b = std::expm1(s.y0 / p) / s.x0;
  return s;
}

double piecewiseActivation(const PiecewiseShape& s, double u) {
  if (u >= s.x0) return s.m * u + s.c;
  const double arg = s.b * u + 1;
  return arg <= 0 ? 0.0 : s.p * std::log(arg);
}

double delayedExcitation(const double* t, const double* v, long n, double time, double delay) {
  if (n <= 0) return 0;
  const double x = time - delay;
  if (x <= t[0]) return v[0];
  if (x >= t[n - 1]) return v[n - 1];
  const long i = static_cast<long>(std::upper_bound(t, t + n, x) - t) - 1;
  const double w = (x - t[i]) / (t[i + 1] - t[i]);
  return v[i] + w * (v[i + 1] - v[i]);
}

}  // namespace myoknee::muscle
