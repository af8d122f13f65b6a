// Zero-phase filtering of a sampled signal through a cascade of second-order sections, exactly
// as scipy.signal.sosfiltfilt(sos, x) with its defaults (padtype='odd', padlen from the rule
// below), and the odd extension it shares with OpenSim's Signal::Pad.
//
// What SciPy does (scipy/signal/_signaltools.py, sosfiltfilt, _validate_pad, odd_ext, sosfilt_zi):
//  1. padlen = 3 (2 S + 1 - min(#sections with b2 = 0, #sections with a2 = 0)), S sections;
//     the signal must be longer than padlen (else an error);
//  2. odd extension by padlen points at each end (point reflection about the end samples):
//     x[-k] = 2 x[0] - x[k], x[n-1+k] = 2 x[n-1] - x[n-1-k], k = 1..padlen;
//  3. zi = sosfilt_zi(sos): per section the steady state of direct form II transposed for a
//     unit step at its input, scaled by the DC gain of the sections before it; for one section
//     with DC gain g = (b0+b1+b2)/(1+a1+a2): z0 = g - b0, z1 = b2 - a2 g (what lfilter_zi solves);
//  4. forward pass over the extended signal from the state zi * x_ext[0]; backward pass over the
//     reversed output from the state zi * (last forward output); reverse; drop the padding.
// Direct form II transposed per section: y = b0 x + z0, z0 <- b1 x - a1 y + z1, z1 <- b2 x - a2 y.
#pragma once

#include "myoknee/signal/butterworth.h"

#include <vector>

namespace myoknee::signal {

/// Writes the odd (point-reflection) extension of s[0..n) by `pad` points at each end into
/// out[0..n+2 pad). Requires 0 <= pad <= n-1 (checked by the callers). Does not allocate.
void oddExtend(const double* s, int n, int pad, double* out);

/// A cascade of sections prepared for zero-phase filtering (padding length and the steady-state
/// initial conditions computed once). Filtering does not allocate once the workspace has grown
/// to the longest signal.
class ZeroPhaseFilter {
 public:
  /// Most sections a filter may have (a band filter of prototype order 64).
  static constexpr int kMaxSections = 64;

  ZeroPhaseFilter() = default;
  /// Throws InputError for no sections or more than kMaxSections.
  explicit ZeroPhaseFilter(Sos sos);

  /// SciPy's default padlen for these sections (rule 1 above).
  int padLength() const { return padlen_; }
  /// Shortest signal the filter accepts (padLength() + 1).
  int minLength() const { return padlen_ + 1; }
  const Sos& sections() const { return sos_; }
  /// sosfilt_zi: the per-section steady state {z0, z1} for a unit input.
  const std::vector<std::array<double, 2>>& steadyState() const { return zi_; }

  /// y[0..n) = sosfiltfilt(sos, x[0..n)); y may equal x. Throws InputError when n < minLength().
  /// `work` grows to n + 2 padLength() on first use and is reused afterwards.
  void apply(const double* x, int n, double* y, std::vector<double>& work) const;

  /// Convenience form (allocates).
  std::vector<double> apply(const std::vector<double>& x) const;

 private:
  // One direct form II transposed pass over v[0..m) in place, forward or backward (which is
  // the forward pass of the reversed signal), from the steady state scaled by `scale`.
  void pass(double* v, int m, double scale, bool backward) const;

  Sos sos_;
  std::vector<std::array<double, 2>> zi_;
  int padlen_ = 0;
};

}  // namespace myoknee::signal
