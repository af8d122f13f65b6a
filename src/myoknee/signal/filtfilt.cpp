#include "myoknee/signal/filtfilt.h"

#include "myoknee/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>

namespace myoknee::signal {

void oddExtend(const double* s, int n, int pad, double* out) {
  for (int k = 1; k <= pad; ++k) {
    out[pad - k] = 2.0 * s[0] - s[k];
    out[pad + n - 1 + k] = 2.0 * s[n - 1] - s[n - 1 - k];
  }
  std::copy(s, s + n, out + pad);
}

ZeroPhaseFilter::ZeroPhaseFilter(Sos sos) : sos_(std::move(sos)) {
  if (sos_.empty() || sos_.size() > static_cast<size_t>(kMaxSections))
    throw InputError(fmt::format("zero-phase filter: {} sections; 1 to {} expected", sos_.size(), kMaxSections));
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

void ZeroPhaseFilter::pass(double* v, int m, double scale, bool backward) const {
  // All sections per sample, as scipy's sosfilt does: the sections' recurrences overlap in the
  // processor instead of waiting on one another. State on the stack (at most kMaxSections).
  const int ns = static_cast<int>(sos_.size());
  std::array<double, 2 * kMaxSections> z;
  for (int k = 0; k < ns; ++k) {
    z[2 * k] = zi_[k][0] * scale;
    z[2 * k + 1] = zi_[k][1] * scale;
  }
  const SosSection* sec = sos_.data();
  const int step = backward ? -1 : 1;
  for (int i = backward ? m - 1 : 0, c = 0; c < m; ++c, i += step) {
    double x = v[i];
    for (int k = 0; k < ns; ++k) {
      const SosSection& s = sec[k];
      const double y = s[0] * x + z[2 * k];
      z[2 * k] = s[1] * x - s[4] * y + z[2 * k + 1];
      z[2 * k + 1] = s[2] * x - s[5] * y;
      x = y;
    }
    v[i] = x;
  }
}

void ZeroPhaseFilter::apply(const double* x, int n, double* y, std::vector<double>& work) const {
  if (n < minLength())
    throw InputError(fmt::format("zero-phase filter: {} samples; at least {} needed (padding of {} at each end)", n, minLength(), padlen_));
  const int m = n + 2 * padlen_;
  if (static_cast<int>(work.size()) < m) work.resize(static_cast<size_t>(m));
  double* v = work.data();
  oddExtend(x, n, padlen_, v);
  // Forward from x_ext[0] times the steady state; backward (the reversed signal) from the last
  // forward output.
  pass(v, m, v[0], false);
  pass(v, m, v[m - 1], true);
  std::copy(v + padlen_, v + padlen_ + n, y);
}

std::vector<double> ZeroPhaseFilter::apply(const std::vector<double>& x) const {
  std::vector<double> y(x.size()), work;
  apply(x.data(), static_cast<int>(x.size()), y.data(), work);
  return y;
}

}  // namespace myoknee::signal
