#include "myoknee/study/statistics.h"

#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

namespace myoknee::study {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The upper (1 + confidence)/2 quantile of Student's t with df degrees of freedom.
double tQuantile(double df, double confidence) {
  return boost::math::quantile(boost::math::students_t(df), 0.5 + confidence / 2);
}

/// Shortest round-trip decimal; empty for "does not apply" is the caller's choice.
std::string num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{}", v);
}

/// A power of two near the largest finite magnitude of `y` (1 when there is none): the statistics are computed
/// on y / scale, so that no sum of squares overflows (values near 1e160 squared are past 1e308, and
/// gave t = −0, p = 1) or underflows; F, t, p and η² do not depend on the scale.
double scaleOf(const Eigen::Ref<const Eigen::MatrixXd>& y) {
  double m = 0;
  for (Eigen::Index j = 0; j < y.cols(); ++j)
    for (Eigen::Index i = 0; i < y.rows(); ++i)
      if (std::isfinite(y(i, j))) m = std::max(m, std::abs(y(i, j)));
  if (!(m > 0)) return 1.0;
  int e = 0;
  (void)std::frexp(m, &e);
  return std::ldexp(1.0, e - 1);  // a power of two (finite: at most 2^1023): the scaled values, below 2 in magnitude, are exact
}

}  // namespace

RmAnova calcRmAnova(const Eigen::Ref<const Eigen::MatrixXd>& y) {
  RmAnova a;
  a.n = static_cast<int>(y.rows());
  a.k = static_cast<int>(y.cols());
  a.df1 = a.k - 1;
  a.df2 = static_cast<double>(a.k - 1) * (a.n - 1);
  if (a.n < 2 || a.k < 2) {
    a.ssConditions = a.ssSubjects = a.ssError = a.F = a.p = a.partialEta2 = a.generalizedEta2 = kNaN;
    return a;
  }
  // On the scaled values z = y / scale; the sums of squares are scale² times theirs.
  const double scale = scaleOf(y);
  const Eigen::MatrixXd z = y / scale;
  const double grand = z.mean();
  const double ssConditions = a.n * (z.colwise().mean().array() - grand).square().sum();
  const double ssSubjects = a.k * (z.rowwise().mean().array() - grand).square().sum();
  // The residual z_ij − z̄_i. − z̄_.j + z̄, summed directly (not as a difference of sums).
  Eigen::MatrixXd r = z.colwise() - z.rowwise().mean();
  r.rowwise() -= z.colwise().mean();
  const double ssError = (r.array() + grand).square().sum();
  a.ssConditions = ssConditions * scale * scale;
  a.ssSubjects = ssSubjects * scale * scale;
  a.ssError = ssError * scale * scale;
  a.F = (ssConditions / a.df1) / (ssError / a.df2);
  if (std::isnan(a.F)) a.p = kNaN;
  else if (std::isinf(a.F)) a.p = 0;
  else a.p = boost::math::cdf(boost::math::complement(boost::math::fisher_f(a.df1, a.df2), a.F));
  a.partialEta2 = ssConditions / (ssConditions + ssError);
  a.generalizedEta2 = ssConditions / (ssConditions + ssSubjects + ssError);
  return a;
}

PairedTest calcPairedTest(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b, int comparisons,
                          double confidence) {
  PairedTest t;
  t.n = static_cast<int>(a.size());
  // The differences of the scaled values (a − b itself may overflow), their mean and SD scaled back.
  const double scale = std::max(scaleOf(a), scaleOf(b));
  const Eigen::VectorXd d = a / scale - b / scale;
  const double mean = t.n > 0 ? d.mean() : kNaN;
  t.meanDifference = mean * scale;
  t.df = t.n - 1;
  if (t.n < 2) {
    t.sdDifference = t.t = t.p = t.pBonferroni = t.ciLow = t.ciHigh = kNaN;
    return t;
  }
  const double sd = std::sqrt((d.array() - mean).square().sum() / t.df);
  t.sdDifference = sd * scale;
  const double se = sd / std::sqrt(static_cast<double>(t.n));
  t.t = mean / se;
  if (std::isnan(t.t)) t.p = kNaN;
  else if (std::isinf(t.t)) t.p = 0;
  else t.p = 2 * boost::math::cdf(boost::math::complement(boost::math::students_t(t.df), std::abs(t.t)));
  t.pBonferroni = std::isnan(t.p) ? kNaN : std::min(1.0, comparisons * t.p);
  const double h = tQuantile(t.df, confidence) * se;
  t.ciLow = (mean - h) * scale;
  t.ciHigh = (mean + h) * scale;
  return t;
}

VariantSummary calcSummary(const Eigen::Ref<const Eigen::VectorXd>& x, double confidence) {
  VariantSummary s;
  s.n = static_cast<int>(x.size());
  const double scale = scaleOf(x);
  const Eigen::VectorXd z = x / scale;
  const double mean = s.n > 0 ? z.mean() : kNaN;
  s.mean = mean * scale;
  if (s.n < 2) {
    s.sd = s.ciLow = s.ciHigh = kNaN;
    return s;
  }
  const double sd = std::sqrt((z.array() - mean).square().sum() / (s.n - 1));
  s.sd = sd * scale;
  const double h = tQuantile(s.n - 1, confidence) * sd / std::sqrt(static_cast<double>(s.n));
  s.ciLow = (mean - h) * scale;
  s.ciHigh = (mean + h) * scale;
  return s;
}

std::vector<ScoreStatistics> calcStatistics(const io::ScoreTable& table, const StatisticsSettings& settings) {
  using Key = std::tuple<std::string, std::string, std::string, std::string>;
  std::vector<std::string> variantOrder;
  std::vector<Key> keyOrder;
  struct Cells {
    std::vector<std::string> trials;                         // order of first appearance
    std::map<std::pair<std::string, std::string>, double> v;  // (trial, variant) → value
    std::vector<std::string> variants;
  };
  std::map<Key, Cells> byKey;
  for (const io::ScoreRow& r : table.rows) {
    if (std::find(variantOrder.begin(), variantOrder.end(), r.variant) == variantOrder.end()) variantOrder.push_back(r.variant);
    const Key key{r.quantity, r.item, r.window, r.metric};
    auto [it, fresh] = byKey.try_emplace(key);
    if (fresh) keyOrder.push_back(key);
    Cells& c = it->second;
    const std::string trial = r.subject + "/" + r.trial;
    if (std::find(c.trials.begin(), c.trials.end(), trial) == c.trials.end()) c.trials.push_back(trial);
    if (std::find(c.variants.begin(), c.variants.end(), r.variant) == c.variants.end()) c.variants.push_back(r.variant);
    c.v[{trial, r.variant}] = r.value;
  }

  std::vector<ScoreStatistics> out;
  for (const Key& key : keyOrder) {
    const Cells& c = byKey.at(key);
    ScoreStatistics s;
    s.key = {std::get<0>(key), std::get<1>(key), std::get<2>(key), std::get<3>(key)};
    for (const auto& v : variantOrder)
      if (std::find(c.variants.begin(), c.variants.end(), v) != c.variants.end()) s.variants.push_back(v);
    for (const auto& trial : c.trials) {
      bool complete = true;
      for (const auto& v : s.variants) {
        const auto it = c.v.find({trial, v});
        complete = complete && it != c.v.end() && !std::isnan(it->second);
      }
      (complete ? s.trials : s.excluded).push_back(trial);
    }
    const int n = static_cast<int>(s.trials.size()), k = static_cast<int>(s.variants.size());
    Eigen::MatrixXd y(n, k);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < k; ++j) y(i, j) = c.v.at({s.trials[static_cast<size_t>(i)], s.variants[static_cast<size_t>(j)]});
    s.anova = calcRmAnova(y);
    for (int j = 0; j < k; ++j) {
      s.summaries.push_back(calcSummary(y.col(j), settings.confidence));
      s.summaries.back().variant = s.variants[static_cast<size_t>(j)];
    }
    const int m = k * (k - 1) / 2;
    for (int a = 0; a < k; ++a)
      for (int b = a + 1; b < k; ++b) {
        PairedTest t = calcPairedTest(y.col(a), y.col(b), m, settings.confidence);
        t.a = s.variants[static_cast<size_t>(a)];
        t.b = s.variants[static_cast<size_t>(b)];
        s.pairs.push_back(t);
      }
    out.push_back(std::move(s));
  }
  return out;
}

std::string statisticsToCsv(const std::vector<ScoreStatistics>& stats) {
  std::string out =
      "quantity,item,window,metric,test,variant_a,variant_b,n,excluded,mean,sd,ci_low,ci_high,statistic,df1,df2,p,p_bonferroni,"
      "partial_eta2,generalized_eta2,excluded_trials\n";
  for (const ScoreStatistics& s : stats) {
    std::string excluded;
    for (const auto& e : s.excluded) excluded += (excluded.empty() ? "" : ";") + e;
    const std::string key = fmt::format("{},{},{},{}", s.key.quantity, s.key.item, s.key.window, s.key.metric);
    const size_t x = s.excluded.size();
    for (const VariantSummary& v : s.summaries)
      out += fmt::format("{},summary,{},,{},{},{},{},{},{},,,,,,,,{}\n", key, v.variant, v.n, x, num(v.mean), num(v.sd), num(v.ciLow),
                         num(v.ciHigh), excluded);
    const RmAnova& a = s.anova;
    out += fmt::format("{},anova,,,{},{},,,,,{},{},{},{},,{},{},{}\n", key, a.n, x, num(a.F), num(a.df1), num(a.df2), num(a.p),
                       num(a.partialEta2), num(a.generalizedEta2), excluded);
    for (const PairedTest& t : s.pairs)
      out += fmt::format("{},paired_t,{},{},{},{},{},{},{},{},{},{},,{},{},,,{}\n", key, t.a, t.b, t.n, x, num(t.meanDifference),
                         num(t.sdDifference), num(t.ciLow), num(t.ciHigh), num(t.t), num(t.df), num(t.p), num(t.pBonferroni), excluded);
  }
  return out;
}

std::string statisticsToText(const std::vector<ScoreStatistics>& stats, double alpha) {
  std::string out;
  for (const ScoreStatistics& s : stats) {
    const RmAnova& a = s.anova;
    out += fmt::format("{} {} {} {}: n = {}{}, F({:g}, {:g}) = {:.4g}, p = {:.3g}, partial η² = {:.3f}, generalized η² = {:.3f}\n",
                       s.key.quantity, s.key.item, s.key.window, s.key.metric, a.n,
                       s.excluded.empty() ? "" : fmt::format(" ({} trials dropped)", s.excluded.size()), a.df1, a.df2, a.F, a.p,
                       a.partialEta2, a.generalizedEta2);
    for (const PairedTest& t : s.pairs)
      if (t.pBonferroni < alpha)
        out += fmt::format("    {} − {} = {:.4g} [{:.4g}, {:.4g}], t({:g}) = {:.3f}, p_Bonferroni = {:.3g}\n", t.a, t.b,
                           t.meanDifference, t.ciLow, t.ciHigh, t.df, t.t, t.pBonferroni);
  }
  return out;
}

}  // namespace myoknee::study
