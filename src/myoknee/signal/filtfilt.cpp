#include "myoknee/signal/filtfilt.h"

#include "myoknee/error.h"

#include <fmt/format.h>

#include <algorithm>

namespace myoknee::signal {

void oddExtend(const double* s, int n, int pad, double* out) {
  for (int k = 1; k <= pad; ++k) {
    out[pad - k] = 2.0 * s[0] - s[k];
    out[pad + n - 1 + k] = 2.0 * s[n - 1] - s[n - 1 - k];
  }
  std::copy(s, s + n, out + pad);
}

ZeroPhaseFilter::ZeroPhaseFilter(Sos sos) : sos_(std::move(sos)) {
  // Rule 1: sections with b2 = 0 or a2 = 0 (first-order ones) count once, not twice.
  int b2zero = 0, a2zero = 0;
  for (const SosSection& s : sos_) {
    b2zero += s[2] == 0.0;
    a2zero += s[5] == 0.0;
  }
  padlen_ = 3 * (2 * static_cast<int>(sos_.size()) + 1 - std::min(b2zero, a2zero));
  // Rule 3: steady states, each section fed the DC output of the ones before it.
  double scale = 1.0;
  for (const SosSection& s : sos_) {
    const double g = (s[0] + s[1] + s[2]) / (s[3] + s[4] + s[5]);
    zi_.push_back({scale * (g - s[0]), scale * (s[2] - s[5] * g)});
    scale *= g;
  }
}

void ZeroPhaseFilter::pass(double* v, int m, double scale) const {
  for (size_t k = 0; k < sos_.size(); ++k) {
    const SosSection& s = sos_[k];
    double z0 = zi_[k][0] * scale, z1 = zi_[k][1] * scale;
    const double b0 = s[0], b1 = s[1], b2 = s[2], a1 = s[4], a2 = s[5];
    for (int i = 0; i < m; ++i) {
      const double x = v[i];
      const double y = b0 * x + z0;
      z0 = b1 * x - a1 * y + z1;
      z1 = b2 * x - a2 * y;
      v[i] = y;
    }
  }
}

void ZeroPhaseFilter::apply(const double* x, int n, double* y, std::vector<double>& work) const {
  if (n < minLength())
    throw InputError(fmt::format("zero-phase filter: {} samples; at least {} needed (padding of {} at each end)", n, minLength(), padlen_));
  const int m = n + 2 * padlen_;
  if (static_cast<int>(work.size()) < m) work.resize(static_cast<size_t>(m));
  double* v = work.data();
  oddExtend(x, n, padlen_, v);
  // Forward from x_ext[0] times the steady state; backward from the last forward output.
  pass(v, m, v[0]);
  std::reverse(v, v + m);
  pass(v, m, v[0]);
  std::reverse(v, v + m);
  std::copy(v + padlen_, v + padlen_ + n, y);
}

std::vector<double> ZeroPhaseFilter::apply(const std::vector<double>& x) const {
  std::vector<double> y(x.size()), work;
  apply(x.data(), static_cast<int>(x.size()), y.data(), work);
  return y;
}

}  // namespace myoknee::signal
