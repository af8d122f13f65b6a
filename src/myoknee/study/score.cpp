#include "myoknee/study/score.h"

#include "myoknee/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

namespace myoknee::study {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Linear interpolation of (t_k, v_k) at t, clamped to the first/last sample.
double interpolate(const std::vector<double>& t, const Eigen::Ref<const Eigen::VectorXd>& v, double at) {
  if (at <= t.front()) return v[0];
  if (at >= t.back()) return v[static_cast<Eigen::Index>(t.size()) - 1];
  const size_t hi = static_cast<size_t>(std::upper_bound(t.begin(), t.end(), at) - t.begin());
  const size_t lo = hi - 1;
  const double w = (at - t[lo]) / (t[hi] - t[lo]);
  return (1 - w) * v[static_cast<Eigen::Index>(lo)] + w * v[static_cast<Eigen::Index>(hi)];
}

void fillPercent(AlignedSeries& s) {
  const size_t n = s.time.size();
  s.percent.resize(n);
  const double t0 = n ? s.time.front() : 0, span = n > 1 ? s.time.back() - s.time.front() : 1;
  for (size_t k = 0; k < n; ++k) s.percent[k] = 100.0 * (s.time[k] - t0) / span;
}

void checkSeries(const io::Table& t, const std::string& role) {
  for (size_t k = 1; k < t.time.size(); ++k)
    if (!(t.time[k] > t.time[k - 1]))
      throw InputError(inputMessage(t.source.empty() ? role : t.source, fmt::format("row {}", k + 1),
                                    "increasing times in the first column"));
  if (t.time.size() < 2) throw InputError(inputMessage(t.source.empty() ? role : t.source, "", "at least two rows"));
}

void checkFinite(const io::Table& t, int col, const std::string& role) {
  for (Eigen::Index k = 0; k < t.rows(); ++k)
    if (!std::isfinite(t.data(k, col)))
      throw InputError(inputMessage(t.source.empty() ? role : t.source,
                                    fmt::format("column '{}', row {}", t.labels[col], k + 1), "a finite number"));
}

}  // namespace

AlignedSeries alignInTime(const std::vector<double>& estimateTime, const Eigen::Ref<const Eigen::VectorXd>& estimate,
                          const std::vector<double>& referenceTime, const Eigen::Ref<const Eigen::VectorXd>& reference) {
  AlignedSeries s;
  if (estimateTime.empty() || referenceTime.empty()) return s;
  const double slack = 1e-6;  // s: times written with 6–8 digits still count as inside
  const double lo = std::max(estimateTime.front(), referenceTime.front()) - slack;
  const double hi = std::min(estimateTime.back(), referenceTime.back()) + slack;
  std::vector<double> e, r;
  for (size_t k = 0; k < referenceTime.size(); ++k) {
    const double t = referenceTime[k];
    if (t < lo || t > hi) continue;
    s.time.push_back(t);
    e.push_back(interpolate(estimateTime, estimate, t));
    r.push_back(reference[static_cast<Eigen::Index>(k)]);
  }
  if (s.time.size() < 2) return AlignedSeries{};
  s.estimate = Eigen::Map<const Eigen::VectorXd>(e.data(), static_cast<Eigen::Index>(e.size()));
  s.reference = Eigen::Map<const Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size()));
  fillPercent(s);
  return s;
}

AlignedSeries alignInPercent(const std::vector<double>& estimateTime, const Eigen::Ref<const Eigen::VectorXd>& estimate,
                             const std::vector<double>& referenceTime, const Eigen::Ref<const Eigen::VectorXd>& reference,
                             int points) {
  AlignedSeries s;
  if (estimateTime.size() < 2 || referenceTime.size() < 2 || points < 2) return s;
  s.estimate.resize(points);
  s.reference.resize(points);
  for (int k = 0; k < points; ++k) {
    const double f = static_cast<double>(k) / (points - 1);
    s.time.push_back(100.0 * f);
    s.estimate[k] = interpolate(estimateTime, estimate, estimateTime.front() + f * (estimateTime.back() - estimateTime.front()));
    s.reference[k] =
        interpolate(referenceTime, reference, referenceTime.front() + f * (referenceTime.back() - referenceTime.front()));
  }
  s.percent = s.time;
  return s;
}

FitScore calcFit(const Eigen::Ref<const Eigen::VectorXd>& estimate, const Eigen::Ref<const Eigen::VectorXd>& reference) {
  FitScore f;
  f.samples = static_cast<int>(reference.size());
  if (f.samples == 0) {
    f.rmse = f.r2 = f.pearsonR2 = kNaN;
    return f;
  }
  const double n = f.samples;
  const double ssRes = (estimate - reference).squaredNorm();
  const double meanE = estimate.mean(), meanR = reference.mean();
  const Eigen::VectorXd de = estimate.array() - meanE, dr = reference.array() - meanR;
  const double ssTot = dr.squaredNorm(), ssE = de.squaredNorm(), cross = de.dot(dr);
  f.rmse = std::sqrt(ssRes / n);
  f.r2 = ssTot > 0 ? 1.0 - ssRes / ssTot : kNaN;
  f.pearsonR2 = ssTot > 0 && ssE > 0 ? cross * cross / (ssTot * ssE) : kNaN;
  return f;
}

PeakScore calcPeak(const AlignedSeries& s, const PeakWindow& w) {
  PeakScore p;
  p.window = w;
  std::vector<Eigen::Index> in;
  for (size_t k = 0; k < s.percent.size(); ++k)
    if (s.percent[k] >= w.fromPercent - 1e-9 && s.percent[k] <= w.toPercent + 1e-9) in.push_back(static_cast<Eigen::Index>(k));
  if (in.empty()) {
    p.fit = calcFit(Eigen::VectorXd(), Eigen::VectorXd());
    p.referencePeak = p.peakTime = p.peakPercent = p.estimateAtPeak = p.errorAtPeak = kNaN;
    p.estimatePeak = p.estimatePeakPercent = kNaN;
    return p;
  }
  Eigen::VectorXd e(static_cast<Eigen::Index>(in.size())), r(e.size());
  Eigen::Index best = in.front(), bestEstimate = in.front();
  for (size_t k = 0; k < in.size(); ++k) {
    e[static_cast<Eigen::Index>(k)] = s.estimate[in[k]];
    r[static_cast<Eigen::Index>(k)] = s.reference[in[k]];
    if (s.reference[in[k]] > s.reference[best]) best = in[k];
    if (s.estimate[in[k]] > s.estimate[bestEstimate]) bestEstimate = in[k];
  }
  p.estimatePeak = s.estimate[bestEstimate];
  p.estimatePeakPercent = s.percent[static_cast<size_t>(bestEstimate)];
  p.fit = calcFit(e, r);
  p.referencePeak = s.reference[best];
  p.peakTime = s.time[static_cast<size_t>(best)];
  p.peakPercent = s.percent[static_cast<size_t>(best)];
  p.estimateAtPeak = s.estimate[best];
  p.errorAtPeak = p.estimateAtPeak - p.referencePeak;
  return p;
}

bool hasPercentColumn(const io::Table& table) {
  std::string label;
  for (char ch : table.timeLabel) label += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return label.find("percent") != std::string::npos || label == "%" || label == "pct";
}

std::vector<ColumnScore> scoreColumns(const io::Table& estimate, const io::Table& reference,
                                      const std::vector<std::pair<std::string, std::string>>& columns,
                                      const ScoreSettings& settings) {
  checkSeries(estimate, "estimate");
  checkSeries(reference, "reference");
  std::vector<ColumnScore> out;
  for (const auto& [estLabel, refLabel] : columns) {
    const int ce = estimate.requireColumn(estLabel), cr = reference.requireColumn(refLabel);
    checkFinite(estimate, ce, "estimate");
    checkFinite(reference, cr, "reference");
    const Eigen::VectorXd e = settings.estimateScale * estimate.data.col(ce);
    const Eigen::VectorXd r = reference.data.col(cr);
    const AlignedSeries s = settings.alignment == Alignment::Time
                                ? alignInTime(estimate.time, e, reference.time, r)
                                : alignInPercent(estimate.time, e, reference.time, r, settings.percentPoints);
    if (static_cast<int>(s.time.size()) < std::max(2, settings.minSamples)) {
      const bool percent = hasPercentColumn(reference) || hasPercentColumn(estimate);
      throw InputError(inputMessage(
          estimate.source.empty() ? "estimate" : estimate.source, "column '" + estLabel + "'",
          fmt::format("times overlapping the reference's ({} … {} {}) in at least {} reference samples; {} align{}",
                      reference.time.front(), reference.time.back(), hasPercentColumn(reference) ? "%" : "s",
                      std::max(2, settings.minSamples), s.time.size(),
                      percent && settings.alignment == Alignment::Time
                          ? fmt::format(" (the {}'s first column is '{}', not time: align in percent)",
                                        hasPercentColumn(reference) ? "reference" : "estimate",
                                        hasPercentColumn(reference) ? reference.timeLabel : estimate.timeLabel)
                          : std::string())));
    }
    ColumnScore c;
    c.estimate = estLabel;
    c.reference = refLabel;
    c.whole = calcPeak(s, PeakWindow{0, 100});
    for (const PeakWindow& w : settings.peakWindows) c.peaks.push_back(calcPeak(s, w));
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<PeakWindow> parsePeakWindows(const std::string& text, const std::string& what) {
  std::vector<PeakWindow> out;
  size_t start = 0;
  while (start <= text.size() && !text.empty()) {
    const size_t comma = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, comma - start);
    const size_t dash = item.find('-', 1);
    PeakWindow w;
    bool ok = dash != std::string::npos;
    if (ok) {
      try {
        size_t used1 = 0, used2 = 0;
        const std::string a = item.substr(0, dash), b = item.substr(dash + 1);
        w.fromPercent = std::stod(a, &used1);
        w.toPercent = std::stod(b, &used2);
        ok = used1 == a.size() && used2 == b.size();
      } catch (const std::exception&) {
        ok = false;
      }
    }
    ok = ok && w.fromPercent >= 0 && w.toPercent <= 100 && w.fromPercent < w.toPercent;
    if (!ok) throw InputError(inputMessage(what, "'" + item + "'", "a window FROM-TO in percent, 0 ≤ FROM < TO ≤ 100"));
    out.push_back(w);
    start = comma + 1;
  }
  if (out.empty()) throw InputError(inputMessage(what, "", "windows FROM-TO in percent, e.g. 0-50,50-100"));
  return out;
}

std::string scoresToCsv(const std::vector<ColumnScore>& scores) {
  std::string csv =
      "estimate,reference,window,samples,rmse,r2,pearson_r2,reference_peak,peak_time,peak_percent,estimate_at_peak,"
      "error_at_peak,estimate_peak,estimate_peak_percent\n";
  auto row = [&](const ColumnScore& c, const PeakScore& p, const std::string& window) {
    csv += fmt::format("{},{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n", c.estimate, c.reference,
                       window, p.fit.samples, p.fit.rmse, p.fit.r2, p.fit.pearsonR2, p.referencePeak, p.peakTime, p.peakPercent,
                       p.estimateAtPeak, p.errorAtPeak, p.estimatePeak, p.estimatePeakPercent);
  };
  for (const ColumnScore& c : scores) {
    row(c, c.whole, "all");
    for (const PeakScore& p : c.peaks) row(c, p, fmt::format("{:g}-{:g}", p.window.fromPercent, p.window.toPercent));
  }
  return csv;
}

std::string scoresToText(const std::vector<ColumnScore>& scores) {
  size_t we = 8, wr = 9;
  for (const ColumnScore& c : scores) we = std::max(we, c.estimate.size()), wr = std::max(wr, c.reference.size());
  std::string text = fmt::format("{:<{}} {:<{}} {:>8} {:>4} {:>10} {:>8} {:>8} {:>10} {:>6} {:>10} {:>10} {:>10} {:>6}\n",
                                 "estimate", we, "reference", wr, "window", "n", "RMSE", "R²", "Pearson", "ref peak", "at %",
                                 "est there", "error", "est peak", "at %");
  auto row = [&](const ColumnScore& c, const PeakScore& p, const std::string& window) {
    text += fmt::format("{:<{}} {:<{}} {:>8} {:>4} {:>10.4g} {:>8.3f} {:>8.3f} {:>10.4g} {:>6.1f} {:>10.4g} {:>10.3g} {:>10.4g} {:>6.1f}\n",
                        c.estimate, we, c.reference, wr, window, p.fit.samples, p.fit.rmse, p.fit.r2, p.fit.pearsonR2,
                        p.referencePeak, p.peakPercent, p.estimateAtPeak, p.errorAtPeak, p.estimatePeak, p.estimatePeakPercent);
  };
  for (const ColumnScore& c : scores) {
    row(c, c.whole, "all");
    for (const PeakScore& p : c.peaks) row(c, p, fmt::format("{:g}-{:g}", p.window.fromPercent, p.window.toPercent));
  }
  return text;
}

}  // namespace myoknee::study
