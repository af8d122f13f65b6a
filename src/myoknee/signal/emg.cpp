#include "myoknee/signal/emg.h"

#include "myoknee/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace myoknee::signal {

EmgFilterBank::EmgFilterBank(const EmgSettings& s, double fs)
    : band_(designButterworth(s.bandOrder, BandType::Bandpass, s.bandLow, s.bandHigh, fs)),
      low_(designButterworth(s.lowpassOrder, BandType::Lowpass, s.lowpass, fs)) {
  if (s.notch != 0.0) {
    notch_ = ZeroPhaseFilter(Sos{designNotch(s.notch, s.notchQ, fs)});
    hasNotch_ = true;
  }
}

int EmgFilterBank::minLength() const {
  return std::max({band_.minLength(), low_.minLength(), hasNotch_ ? notch_.minLength() : 0});
}

void EmgFilterBank::envelope(const double* x, int n, double* out, std::vector<double>& work) const {
  band_.apply(x, n, out, work);
  if (hasNotch_) notch_.apply(out, n, out, work);
  for (int i = 0; i < n; ++i) out[i] = std::abs(out[i]);
  low_.apply(out, n, out, work);
}

double uniformSamplingRate(const Table& t) {
  const Eigen::Index n = t.rows();
  if (n < 2) throw InputError(inputMessage(t.source, "", "fewer than 2 samples: no sampling rate"));
  const double dt = (t.time.back() - t.time.front()) / static_cast<double>(n - 1);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double off = t.time[static_cast<size_t>(i)] - (t.time.front() + static_cast<double>(i) * dt);
    if (std::abs(off) > 1e-3 * dt)
      throw InputError(inputMessage(t.source, fmt::format("row {} (time {})", i + 1, t.time[static_cast<size_t>(i)]),
                                    fmt::format("not uniformly sampled (step {} s expected); raw EMG must be", dt)));
  }
  return 1.0 / dt;
}

Eigen::MatrixXd calcEnvelopes(const Table& emg, const std::vector<std::string>& channels, const EmgSettings& s) {
  const Eigen::Index n = emg.rows();
  Eigen::MatrixXd out(n, static_cast<Eigen::Index>(channels.size()));
  // Columns first: every channel present and free of NaN before any filtering.
  std::vector<int> cols;
  for (const std::string& c : channels) {
    const int j = emg.column(c);
    if (j < 0) throw InputError(inputMessage(emg.source, "channel '" + c + "'", "mapped EMG channel not in the file"));
    for (Eigen::Index i = 0; i < n; ++i)
      if (std::isnan(emg.data(i, j)))
        throw InputError(inputMessage(emg.source, fmt::format("channel '{}', time {}", c, emg.time[static_cast<size_t>(i)]), "NaN sample"));
    cols.push_back(j);
  }
  if (!s.raw) {
    for (size_t k = 0; k < cols.size(); ++k) out.col(static_cast<Eigen::Index>(k)) = emg.data.col(cols[k]);
    return out;
  }
  const double fs = uniformSamplingRate(emg);
  // The filters' edges must lie below the file's Nyquist frequency: say which file.
  const EmgFilterBank bank = [&] {
    try {
      return EmgFilterBank(s, fs);
    } catch (const InputError& e) {
      throw InputError(inputMessage(emg.source, "", fmt::format("raw EMG sampled at {:.6g} Hz: {}", fs, e.what())));
    }
  }();
  if (n < bank.minLength())
    throw InputError(inputMessage(emg.source, "", fmt::format("{} samples; the filters need at least {}", n, bank.minLength())));
  std::vector<double> work(static_cast<size_t>(n + 2 * bank.minLength()));
  for (size_t k = 0; k < cols.size(); ++k)
    bank.envelope(emg.data.col(cols[k]).data(), static_cast<int>(n), out.col(static_cast<Eigen::Index>(k)).data(), work);
  return out;
}

Eigen::MatrixXd resampleLinear(const std::vector<double>& time, const Eigen::MatrixXd& columns, const std::vector<double>& at,
                               const std::string& source) {
  const double tol = 1e-6;
  const size_t n = time.size();
  if (n < 2 || static_cast<size_t>(columns.rows()) != n)
    throw InputError(inputMessage(source, "", "at least 2 samples with one time each are needed to resample"));
  if (!at.empty() && (at.front() < time.front() - tol || at.back() > time.back() + tol))
    throw InputError(inputMessage(source, "",
                                  fmt::format("requested times {}–{} s lie outside the EMG ({}–{} s)", at.front(), at.back(), time.front(), time.back())));
  Eigen::MatrixXd out(static_cast<Eigen::Index>(at.size()), columns.cols());
  size_t k = 0;  // interval [time[k], time[k+1]] holding the current time
  for (size_t r = 0; r < at.size(); ++r) {
    const double t = std::clamp(at[r], time.front(), time.back());
    if (r > 0 && at[r] <= at[r - 1]) throw InputError(inputMessage(source, "", "requested times must increase"));
    while (k + 2 < n && time[k + 1] < t) ++k;
    const double w = (t - time[k]) / (time[k + 1] - time[k]);
    out.row(static_cast<Eigen::Index>(r)) =
        (1.0 - w) * columns.row(static_cast<Eigen::Index>(k)) + w * columns.row(static_cast<Eigen::Index>(k + 1));
  }
  return out;
}

namespace {

// A warning for one channel's values outside [0, 1], or an empty string.
std::string rangeWarning(const std::string& source, const std::string& channel, const Eigen::VectorXd& v, bool clamp) {
  const Eigen::Index above = (v.array() > 1.0).count(), below = (v.array() < 0.0).count();
  std::string w;
  if (above > 0) w += fmt::format("{} samples above 1 (max {:.4g})", above, v.maxCoeff());
  if (below > 0) w += fmt::format("{}{} samples below 0 (min {:.3g})", w.empty() ? "" : ", ", below, v.minCoeff());
  if (w.empty()) return w;
  return inputMessage(source, "channel '" + channel + "'",
                      "normalised excitation has " + w + (clamp ? "; clamped to [0, 1]" : "; kept as computed"));
}

}  // namespace

EmgExcitations calcExcitations(const Table& trial, const std::vector<Table>& mvc, const io::EmgMap& map,
                               const std::vector<std::string>& modelMuscles, const std::vector<double>* times,
                               const EmgSettings& s) {
  EmgExcitations r;
  // The model check: every mapped muscle exists; muscles without EMG are listed.
  if (!modelMuscles.empty()) {
    for (const io::EmgMapEntry& e : map.entries)
      if (std::find(modelMuscles.begin(), modelMuscles.end(), e.muscle) == modelMuscles.end())
        throw InputError(inputMessage(map.source, "line " + std::to_string(e.line), "muscle '" + e.muscle + "' is not in the model"));
    for (const std::string& m : modelMuscles) {
      const bool mapped = std::any_of(map.entries.begin(), map.entries.end(), [&](const io::EmgMapEntry& e) { return e.muscle == m; });
      if (!mapped) r.musclesWithoutEmg.push_back(m);
    }
  }
  r.channels = map.channels();
  Eigen::MatrixXd env = calcEnvelopes(trial, r.channels, s);

  // Step 5: the per-channel maximum over the trial and the MVC recordings.
  const Eigen::Index nc = env.cols();
  r.maxima.assign(static_cast<size_t>(nc), -std::numeric_limits<double>::infinity());
  r.maximumFrom.assign(static_cast<size_t>(nc), "");
  auto raise = [&](const Eigen::MatrixXd& e, const std::string& from) {
    for (Eigen::Index c = 0; c < nc; ++c) {
      const double m = e.col(c).maxCoeff();
      if (m > r.maxima[static_cast<size_t>(c)]) {
        r.maxima[static_cast<size_t>(c)] = m;
        r.maximumFrom[static_cast<size_t>(c)] = from;
      }
    }
  };
  if (s.trialInMaximum || mvc.empty()) raise(env, trial.source);
  for (const Table& m : mvc) raise(calcEnvelopes(m, r.channels, s), m.source);
  for (Eigen::Index c = 0; c < nc; ++c)
    if (!(r.maxima[static_cast<size_t>(c)] > 0.0))
      throw InputError(inputMessage(trial.source, "channel '" + r.channels[static_cast<size_t>(c)] + "'",
                                    fmt::format("maximum envelope {} is not positive: cannot normalise", r.maxima[static_cast<size_t>(c)])));
  Eigen::MatrixXd& norm = env;  // normalised in place
  for (Eigen::Index c = 0; c < nc; ++c) norm.col(c) /= r.maxima[static_cast<size_t>(c)];

  // Step 6: the output time base.
  Table& out = r.excitations;
  if (times) {
    norm = resampleLinear(trial.time, norm, *times, trial.source);
    out.time = *times;
  } else {
    out.time = trial.time;
  }
  for (Eigen::Index c = 0; c < nc; ++c) {
    const std::string w = rangeWarning(trial.source, r.channels[static_cast<size_t>(c)], norm.col(c), s.clamp);
    if (!w.empty()) r.warnings.push_back(w);
  }
  if (s.clamp) norm = norm.cwiseMax(0.0).cwiseMin(1.0);
  r.largest = norm.size() ? norm.maxCoeff() : 0.0;
  r.smallest = norm.size() ? norm.minCoeff() : 0.0;

  // Step 7: one column per mapped muscle (the weighted sum of its channels).
  Table perChannel;
  perChannel.time = out.time;
  perChannel.labels = r.channels;
  perChannel.data = std::move(norm);
  perChannel.source = trial.source;
  out = io::excitationsPerMuscle(map, perChannel);
  out.name = trial.name.empty() ? "excitations" : trial.name + "_excitations";
  return r;
}

}  // namespace myoknee::signal
