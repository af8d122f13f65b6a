#include "myoknee/signal/opensim_filter.h"

#include "myoknee/bounds.h"
#include "myoknee/error.h"
#include "myoknee/signal/filtfilt.h"
#include "myoknee/model/gcv_spline.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include "myoknee/units.h"
#include <string>

namespace myoknee::signal {

std::vector<double> padLikeOpenSim(const std::vector<double>& s, int pad) {
  const int n = static_cast<int>(s.size());
  if (pad == 0) return {s.begin(), s.end()};
  if (pad < 0 || pad > n - 1)
    throw InputError("padLikeOpenSim: pad " + std::to_string(pad) + " must be in 0.." + std::to_string(n - 1));
  std::vector<double> out(static_cast<size_t>(n + 2 * pad));
  // Point reflection about the end samples, the same odd extension as SciPy's filtfilt.
  oddExtend(s.data(), n, pad, out.data());
  return out;
}

Butterworth3 butterworth3LikeOpenSim(double T, double fc) {
  if (!(T > 0.0)) throw InputError("butterworth3LikeOpenSim: sample interval must be positive");
  const double fs = 1.0 / T;
  // OpenSim Signal::LowpassIIR: a cutoff at or above Nyquist becomes 0.49 fs.
  if (fc >= 0.5 * fs) fc = 0.49 * fs;
  // Bilinear transform with prewarping: wa = tan(wc T / 2), wc = 2 pi fc.
  const double wa = std::tan(2.0 * myoknee::kPi * fc * T / 2.0);
  const double wa2 = wa * wa, wa3 = wa2 * wa;
  const double den = (wa + 1.0) * (wa2 + wa + 1.0);
  Butterworth3 f;
  f.cutoff = fc;
  f.a = {wa3 / den, 3.0 * wa3 / den, 3.0 * wa3 / den, wa3 / den};
  f.b = {1.0, (3.0 * wa3 + 2.0 * wa2 - 2.0 * wa - 3.0) / den, (3.0 * wa3 - 2.0 * wa2 - 2.0 * wa + 3.0) / den,
         (wa - 1.0) * (wa2 - wa + 1.0) / den};
  return f;
}

namespace {

// One causal pass y[i] = sum_k a_k x[i-k] - sum_{k>=1} b_k y[i-k] for i >= 3, y[0..2] = x[0..2].
void filterPass(const Butterworth3& f, const std::vector<double>& x, std::vector<double>& y) {
  const size_t n = x.size();
  y.assign(n, 0.0);
  for (size_t i = 0; i < 3 && i < n; ++i) y[i] = x[i];
  for (size_t i = 3; i < n; ++i)
    y[i] = f.a[0] * x[i] + f.a[1] * x[i - 1] + f.a[2] * x[i - 2] + f.a[3] * x[i - 3] - f.b[1] * y[i - 1] -
           f.b[2] * y[i - 2] - f.b[3] * y[i - 3];
}

void checkTime(const std::vector<double>& time, Eigen::Index rows) {
  if (static_cast<Eigen::Index>(time.size()) != rows)
    throw InputError("OpenSim filter: " + std::to_string(time.size()) + " times but " + std::to_string(rows) + " rows");
  for (size_t i = 0; i < time.size(); ++i) {
    if (!std::isfinite(time[i])) throw InputError("OpenSim filter: time " + std::to_string(i) + " is not finite");
    if (i > 0 && !(time[i] > time[i - 1]))
      throw InputError("OpenSim filter: time must be strictly increasing (row " + std::to_string(i) + ")");
  }
}

}  // namespace

std::vector<double> lowpassIIRLikeOpenSim(const std::vector<double>& s, double T, double fc) {
  if (s.size() < 4) throw InputError("lowpassIIRLikeOpenSim: needs at least 4 samples");
  const Butterworth3 f = butterworth3LikeOpenSim(T, fc);
  // Forward pass, reverse, forward pass, reverse back: zero phase.
  std::vector<double> x(s.begin(), s.end()), y;
  filterPass(f, x, y);
  std::reverse(y.begin(), y.end());
  filterPass(f, y, x);
  std::reverse(x.begin(), x.end());
  return x;
}

namespace {

/// Storage::lowpassIIR's sample interval (the smallest step) and whether it resamples at it.
struct ResampleRule {
  double dtMin = std::numeric_limits<double>::infinity();
  bool resample = false;
};
ResampleRule resampleRule(const std::vector<double>& t) {
  ResampleRule r;
  for (size_t i = 1; i < t.size(); ++i) r.dtMin = std::min(r.dtMin, t[i] - t[i - 1]);
  const double dtMean = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  r.resample = dtMean - r.dtMin > std::numeric_limits<double>::epsilon();
  return r;
}

/// Storage::resample(T, 5) -> GCVSplineSet::constructStorage(0, T): t = t0, t += T while t <= t_last.
std::vector<double> resampledTimes(const std::vector<double>& t, double T) {
  (void)boundedStepCount(t.front(), t.back(), T, "resampling at the smallest time step of the coordinates (OpenSim's, before its filter)");
  std::vector<double> out;
  for (double x = t.front(); x <= t.back(); x += T) out.push_back(x);
  return out;
}

std::vector<double> paddedTimes(const std::vector<double>& time) {
  const int n = static_cast<int>(time.size());
  if (n < 2) throw InputError("OpenSim filter: needs at least 2 rows to pad");
  // Storage::pad(getSize()/2).
  return padLikeOpenSim(time, n / 2);
}

}  // namespace

void requireLowpassCutoff(double cutoff, const std::vector<double>& time, const std::string& source) {
  if (cutoff < 0.0) return;
  double dtMin = std::numeric_limits<double>::infinity();
  for (size_t i = 1; i < time.size(); ++i) dtMin = std::min(dtMin, time[i] - time[i - 1]);
  // The rate of the samples: their mean step (times written with 8 decimals, 1/120 s as 0.00833333
  // and 0.00833334, make the smallest step read a rate a hair above 120 Hz).
  const double dtMean = time.size() > 1 ? (time.back() - time.front()) / static_cast<double>(time.size() - 1) : dtMin;
  const double nyquist = 0.5 / std::max(dtMin, dtMean);
  if (!std::isfinite(cutoff) || cutoff == 0.0)
    throw InputError(inputMessage(source, "", fmt::format("low-pass cut-off {} Hz: expected a cut-off > 0 Hz, or a negative one for none", cutoff)));
  if (time.size() > 1 && cutoff >= nyquist * (1 - 1e-6))
    throw InputError(inputMessage(source, "", fmt::format("low-pass cut-off {:g} Hz is at or above the Nyquist frequency {:g} Hz of these samples "
                                                          "({:g} Hz; OpenSim would quietly filter at {:g} Hz): expected a cut-off below {:g} Hz, "
                                                          "or a negative one for none", cutoff, nyquist, 2 * nyquist, 0.98 * nyquist, nyquist)));
  // OpenSim resamples non-uniform times at their smallest step before filtering: bounded first.
  if (time.size() > 1 && dtMean - dtMin > std::numeric_limits<double>::epsilon()) {
    try {
      (void)boundedStepCount(time.front(), time.back(), dtMin, "resampling at the smallest time step of the coordinates (OpenSim's, before its filter)");
    } catch (const InputError& e) {
      throw InputError(inputMessage(source, "", e.what()));
    }
  }
}

std::vector<double> filteredTimesLikeOpenSim(const std::vector<double>& time, double cutoff) {
  checkTime(time, static_cast<Eigen::Index>(time.size()));
  requireLowpassCutoff(cutoff, time);
  if (cutoff < 0.0) return time;
  std::vector<double> padded = paddedTimes(time);
  const ResampleRule rule = resampleRule(padded);
  return rule.resample ? resampledTimes(padded, rule.dtMin) : padded;
}

std::vector<double> outputTimesLikeOpenSim(const std::vector<double>& time, double cutoff, double start, double end) {
  if (time.empty() || start > time.back() || end < time.front() || start > end) return {};
  const std::vector<double> rows = filteredTimesLikeOpenSim(time, cutoff);
  // Storage::findIndex: the last row at or before t (the first row when t precedes them all).
  const auto findIndex = [&rows](double t) {
    const auto it = std::upper_bound(rows.begin(), rows.end(), t);
    return it == rows.begin() ? size_t{0} : static_cast<size_t>(it - rows.begin()) - 1;
  };
  const size_t first = findIndex(std::max(start, time.front()));
  const size_t last = findIndex(std::min(end, time.back()));
  return {rows.begin() + static_cast<std::ptrdiff_t>(first), rows.begin() + static_cast<std::ptrdiff_t>(last) + 1};
}

FilteredTable padAndLowpassLikeOpenSim(const std::vector<double>& time, const Eigen::MatrixXd& columns, double cutoff) {
  checkTime(time, columns.rows());
  requireLowpassCutoff(cutoff, time);
  FilteredTable out;
  if (cutoff < 0.0) {
    out.time.assign(time.begin(), time.end());
    out.columns = columns;
    return out;
  }
  const int n = static_cast<int>(time.size());
  out.time = paddedTimes(time);
  const int pad = n / 2;
  const Eigen::Index np = static_cast<Eigen::Index>(out.time.size());
  out.columns.resize(np, columns.cols());
  std::vector<double> col(n);
  for (Eigen::Index c = 0; c < columns.cols(); ++c) {
    for (int i = 0; i < n; ++i) col[i] = columns(i, c);
    const std::vector<double> p = padLikeOpenSim(col, pad);
    for (Eigen::Index i = 0; i < np; ++i) out.columns(i, c) = p[i];
  }
  // Storage::lowpassIIR: T = smallest step; resample at T when the mean step is larger by > Eps.
  const ResampleRule rule = resampleRule(out.time);
  if (rule.resample) {
    std::vector<double> t = resampledTimes(out.time, rule.dtMin);
    Eigen::MatrixXd resampled(static_cast<Eigen::Index>(t.size()), columns.cols());
    for (Eigen::Index c = 0; c < columns.cols(); ++c) {
      std::vector<double> y(out.columns.col(c).data(), out.columns.col(c).data() + np);
      const model::GCVSpline spline(5, out.time, y);
      for (size_t i = 0; i < t.size(); ++i) resampled(static_cast<Eigen::Index>(i), c) = spline.calc(t[i]);
    }
    out.time = std::move(t);
    out.columns = std::move(resampled);
  }
  const Eigen::Index rows = out.columns.rows();
  std::vector<double> y(static_cast<size_t>(rows));
  for (Eigen::Index c = 0; c < out.columns.cols(); ++c) {
    for (Eigen::Index i = 0; i < rows; ++i) y[i] = out.columns(i, c);
    const std::vector<double> f = lowpassIIRLikeOpenSim(y, rule.dtMin, cutoff);
    for (Eigen::Index i = 0; i < rows; ++i) out.columns(i, c) = f[i];
  }
  return out;
}

SplinedKinematics splineKinematicsLikeOpenSim(const std::vector<double>& time, const Eigen::MatrixXd& columns,
                                              double cutoff, const std::vector<double>& at) {
  const FilteredTable table = padAndLowpassLikeOpenSim(time, columns, cutoff);
  const Eigen::Index nt = static_cast<Eigen::Index>(at.size());
  const Eigen::Index nc = table.columns.cols();
  SplinedKinematics out;
  out.q.resize(nt, nc);
  out.qdot.resize(nt, nc);
  out.qddot.resize(nt, nc);
  const Eigen::Index rows = table.columns.rows();
  std::vector<double> y(static_cast<size_t>(rows));
  for (Eigen::Index c = 0; c < nc; ++c) {
    for (Eigen::Index i = 0; i < rows; ++i) y[i] = table.columns(i, c);
    // GCVSplineSet(5, storage): quintic, error variance 0.
    const model::GCVSpline spline(5, table.time, y);
    for (Eigen::Index i = 0; i < nt; ++i) {
      out.q(i, c) = spline.calc(at[i], 0);
      out.qdot(i, c) = spline.calc(at[i], 1);
      out.qddot(i, c) = spline.calc(at[i], 2);
    }
  }
  return out;
}

}  // namespace myoknee::signal
