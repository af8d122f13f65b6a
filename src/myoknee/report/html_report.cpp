#include "myoknee/report/html_report.h"

#include "myoknee/error.h"
#include "myoknee/io/score_table.h"
#include "myoknee/io/table.h"
#include "myoknee/report/svg_plot.h"
#include "myoknee/study/score.h"
#include "myoknee/study/statistics.h"

#include <Eigen/Core>
#include <simbody/internal/common.h>
#include <boost/version.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace myoknee::report {

namespace {

struct QuantityInfo {
  std::string name, title, reference, defaultUnits, axis;
};

const std::vector<QuantityInfo>& quantities() {
  static const std::vector<QuantityInfo> q{
      {"contact_force", "Tibiofemoral contact force against in vivo", "in vivo", "BW", "Contact force"},
      {"excitation", "Muscle excitations against EMG", "EMG", "normalised, 0–1", "Excitation"},
      {"moment", "Joint moments against inverse dynamics", "inverse dynamics", "N·m", "Moment"}};
  return q;
}

const QuantityInfo& quantityInfo(const std::string& name) {
  for (const auto& q : quantities())
    if (q.name == name) return q;
  return quantities().front();
}

std::string h(const std::string& s) { return escapeXml(s); }

std::string fmtNum(double v, int digits = 3) {
  if (std::isnan(v)) return "–";
  if (std::isinf(v)) return v > 0 ? "∞" : "−∞";
  return fmt::format("{:.{}g}", v, digits);
}

std::string fmtP(double p) {
  if (std::isnan(p)) return "–";
  if (p < 1e-4) return fmt::format("{:.1e}", p);
  return fmt::format("{:.4f}", p);
}

std::string stars(double p) { return p < 0.001 ? "***" : p < 0.01 ? "**" : p < 0.05 ? "*" : ""; }

/// Mean and SD over rows of equal-length vectors.
void meanSd(const std::vector<Eigen::VectorXd>& rows, Eigen::VectorXd& mean, Eigen::VectorXd& sd) {
  const Eigen::Index m = rows.front().size();
  mean = Eigen::VectorXd::Zero(m);
  sd = Eigen::VectorXd::Zero(m);
  for (const auto& r : rows) mean += r;
  mean /= static_cast<double>(rows.size());
  if (rows.size() < 2) {
    sd.setConstant(std::nan(""));
    return;
  }
  for (const auto& r : rows) sd += (r - mean).array().square().matrix();
  sd = (sd / static_cast<double>(rows.size() - 1)).array().sqrt().matrix();
}

std::vector<double> toStd(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

std::string readWhole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(inputMessage(path, "", "a readable settings file"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  constexpr size_t kMax = 200000;
  if (s.size() > kMax) s = s.substr(0, kMax) + "\n… (cut at 200 kB)";
  return s;
}

/// The per-item curves of one quantity: estimate per variant and reference per trial, each a
/// percentPoints vector.
struct QuantityCurves {
  std::vector<std::string> items;                                              // first appearance
  std::map<std::string, std::map<std::string, std::vector<Eigen::VectorXd>>> estimate;  // item → variant → trials
  std::map<std::string, std::map<std::string, Eigen::VectorXd>> reference;     // item → trial → curve
  std::string units;
};

constexpr const char* kCss = R"(
body{font-family:system-ui,-apple-system,'Segoe UI','DejaVu Sans',sans-serif;color:#1a1a1a;background:#f6f7f9;margin:0;line-height:1.45}
main{max-width:1360px;margin:0 auto;padding:24px 28px 48px}
h1{font-size:28px;margin:8px 0 4px}h2{font-size:21px;margin:36px 0 8px;border-bottom:2px solid #d7dbe0;padding-bottom:4px}
h3{font-size:16px;margin:18px 0 6px}p.lead{color:#444;margin:0 0 12px}
.grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(min(100%,540px),1fr));gap:14px;align-items:start}
.grid.bars{grid-template-columns:repeat(auto-fill,minmax(min(100%,270px),1fr))}
.grid svg{display:block;width:100%;height:auto;background:#fff;border:1px solid #dde1e6;border-radius:6px;box-sizing:border-box}
table{border-collapse:collapse;background:#fff;font-size:13px;margin:8px 0}
th,td{border:1px solid #dde1e6;padding:4px 8px;text-align:right;white-space:nowrap}td.w{white-space:normal;text-align:left;font-size:12px}th{background:#eef1f4}td.l,th.l{text-align:left}
.facts{display:flex;gap:22px;flex-wrap:wrap;margin:12px 0}.facts div{background:#fff;border:1px solid #dde1e6;border-radius:6px;padding:8px 14px}
.facts b{display:block;font-size:22px}.note{color:#8a4b00}
pre{background:#fff;border:1px solid #dde1e6;padding:10px;overflow-x:auto;font-size:12px;max-height:420px}
details{margin:6px 0}summary{cursor:pointer;font-weight:600}
)";

/// What every section of the report reads: the study's variants (in order of appearance, each
/// with its colour), trials and subjects, the score statistics and the curves per quantity.
struct ReportInputs {
  std::vector<std::string> variants, trials;
  std::set<std::string> subjects;
  std::vector<study::ScoreStatistics> stats;
  std::map<std::string, QuantityCurves> curves;
  std::map<std::string, std::vector<std::string>> runComments;  // run → header comments of its estimate files
  std::string colourOf(const std::string& v) const {
    return paletteColour(static_cast<int>(std::find(variants.begin(), variants.end(), v) - variants.begin()));
  }
};

void addUnique(std::vector<std::string>& v, const std::string& s) {
  if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(s);
}

/// Reads the scores and every run's time series (resampled onto percent of its window).
ReportInputs readReportInputs(const StudyFiles& files, const ReportSettings& settings, Report& report) {
  ReportInputs in;
  const io::ScoreTable scores = io::readScoreTable(files.scores);
  in.stats = study::calcStatistics(scores);
  for (const auto& r : scores.rows) {
    addUnique(in.variants, r.variant);
    addUnique(in.trials, r.subject + "/" + r.trial);
    in.subjects.insert(r.subject);
  }
  for (const auto& s : files.series) addUnique(in.variants, s.run.variant);
  for (const auto& c : files.convergence) addUnique(in.variants, c.run.variant);

  for (const SeriesFiles& sf : files.series) {
    const io::Table est = io::readSto(sf.estimate);
    for (const auto& c : est.comments) addUnique(in.runComments[sf.run.name()], c);
    QuantityCurves& qc = in.curves[sf.quantity];
    if (qc.units.empty()) {
      const auto u = est.header.find("units");
      qc.units = u != est.header.end() ? u->second : quantityInfo(sf.quantity).defaultUnits;
    }
    const std::string trial = sf.run.subject + "/" + sf.run.trial;
    if (sf.reference.empty()) {  // drawn alone, and said so in the figure
      report.notes.push_back(sf.run.name() + ": " + sf.quantity + " has no reference file; its estimate is drawn without one");
      if (est.rows() < 2) throw InputError(inputMessage(sf.estimate, "", "at least two rows to draw a series"));
      for (size_t c = 0; c < est.labels.size(); ++c) {
        const auto col = est.data.col(static_cast<Eigen::Index>(c));
        const study::AlignedSeries al = study::alignInPercent(est.time, col, est.time, col, settings.percentPoints);
        addUnique(qc.items, est.labels[c]);
        qc.estimate[est.labels[c]][sf.run.variant].push_back(al.estimate);
        qc.reference[est.labels[c]];  // the item, with no reference trial
      }
      continue;
    }
    const io::Table ref = io::readSto(sf.reference);
    for (size_t c = 0; c < est.labels.size(); ++c) {
      const std::string& item = est.labels[c];
      const int rc = ref.column(item);
      if (rc < 0) {  // said, not dropped without a word
        report.notes.push_back(sf.run.name() + ": " + sf.quantity + " item '" + item + "' has no column in its reference " + sf.reference +
                               "; left out of the figures");
        continue;
      }
      if (est.rows() < 2 || ref.rows() < 2)
        throw InputError(inputMessage(est.rows() < 2 ? sf.estimate : sf.reference, "", "at least two rows to draw a series"));
      const study::AlignedSeries al =
          study::alignInPercent(est.time, est.data.col(static_cast<Eigen::Index>(c)), ref.time, ref.data.col(rc), settings.percentPoints);
      addUnique(qc.items, item);
      qc.estimate[item][sf.run.variant].push_back(al.estimate);
      qc.reference[item].try_emplace(trial, al.reference);
    }
  }
  return in;
}

/// The title, the facts at a glance and the variants' colour key.
std::string glanceSection(const StudyFiles& files, const ReportSettings& settings, const ReportInputs& in) {
  size_t dropped = 0;
  for (const auto& s : in.stats) dropped += s.excluded.size();
  std::string body = fmt::format("<h1>{}</h1>\n<p class=\"lead\">Study folder <code>{}</code>; scores <code>{}</code>.</p>\n",
                                 h(settings.title), h(files.folder), h(std::filesystem::path(files.scores).filename().string()));
  body += "<div class=\"facts\">";
  body += fmt::format("<div><b>{}</b>subjects</div><div><b>{}</b>trials</div><div><b>{}</b>variants</div><div><b>{}</b>runs with "
                      "convergence</div><div><b>{}</b>scores tested</div><div><b>{}</b>trial cells dropped (missing/NaN)</div>",
                      in.subjects.size(), in.trials.size(), in.variants.size(), files.convergence.size(), in.stats.size(), dropped);
  body += "</div>\n<p>Variants: ";
  for (size_t i = 0; i < in.variants.size(); ++i)
    body += fmt::format("{}<span style=\"color:{};font-weight:600\">■ {}</span>", i ? " &nbsp; " : "", in.colourOf(in.variants[i]),
                        h(in.variants[i]));
  body += "</p>\n";
  return body;
}

/// Mean ± SD curves over trials per variant against the reference's, one figure per item.
std::string seriesSection(const ReportSettings& settings, const ReportInputs& in, Report& report) {
  std::string body;
  for (const QuantityInfo& q : quantities()) {
    const auto it = in.curves.find(q.name);
    if (it == in.curves.end()) continue;
    const QuantityCurves& qc = it->second;
    bool anyReference = false;
    for (const auto& [item, trials] : qc.reference) anyReference = anyReference || !trials.empty();
    if (anyReference)
      body += fmt::format("<h2>{}</h2>\n<p>Mean ± SD over trials, per variant; the {} mean ± SD in black. Each series resampled onto {} "
                          "points over its own window.</p>\n<div class=\"grid\">\n",
                          h(q.title), h(q.reference), settings.percentPoints);
    else
      body += fmt::format("<h2>{}</h2>\n<p>Mean ± SD over trials, per variant (no {} in this study). Each series resampled onto {} "
                          "points over its own window.</p>\n<div class=\"grid\">\n",
                          h(q.title.substr(0, q.title.find(" against "))), h(q.reference), settings.percentPoints);
    std::vector<double> x(static_cast<size_t>(settings.percentPoints));
    for (int i = 0; i < settings.percentPoints; ++i) x[static_cast<size_t>(i)] = 100.0 * i / (settings.percentPoints - 1);
    for (const std::string& item : qc.items) {
      LinePlot plot;
      plot.title = q.axis + " · " + item;
      plot.xLabel = "Percent of window (%)";
      plot.yLabel = q.axis + " (" + qc.units + ")";
      plot.width = 660;
      plot.height = 330;
      std::vector<Eigen::VectorXd> refs;
      for (const auto& [trial, curve] : qc.reference.at(item)) refs.push_back(curve);
      Eigen::VectorXd m, sd;
      if (refs.empty()) plot.notes.push_back("no " + q.reference + " for this item");
      else {
        meanSd(refs, m, sd);
        PlotSeries rs;
        rs.label = fmt::format("{} (n = {})", q.reference, refs.size());
        rs.colour = "#000000";
        rs.x = x;
        rs.y = toStd(m);
        if (refs.size() > 1) rs.lower = toStd(m - sd), rs.upper = toStd(m + sd);
        rs.strokeWidth = 2.4;
        rs.dashed = true;
        plot.series.push_back(rs);
      }
      for (const std::string& v : in.variants) {
        const auto e = qc.estimate.at(item).find(v);
        if (e == qc.estimate.at(item).end()) continue;
        meanSd(e->second, m, sd);
        PlotSeries ps;
        ps.label = fmt::format("{} (n = {})", v, e->second.size());
        ps.colour = in.colourOf(v);
        ps.x = x;
        ps.y = toStd(m);
        if (e->second.size() > 1) ps.lower = toStd(m - sd), ps.upper = toStd(m + sd);  // one trial: no band
        plot.series.push_back(ps);
      }
      report.curves += static_cast<int>(plot.series.size());
      body += renderLinePlot(plot);
      ++report.figures;
    }
    body += "</div>\n";
  }
  return body;
}

/// One bar chart of a score: mean and 95 % CI per variant, brackets for the significant pairs.
std::string scoreBarChart(const study::ScoreStatistics& s, const std::string& yLabel, const ReportSettings& settings,
                          const ReportInputs& in, Report& report) {
  BarChart chart;
  chart.title = fmt::format("{} · {}", s.key.item, s.key.window);  // the metric is on the y axis
  chart.yLabel = yLabel;
  for (const auto& v : s.summaries) chart.bars.push_back({v.variant, in.colourOf(v.variant), v.mean, v.ciLow, v.ciHigh});
  for (const auto& t : s.pairs)
    if (t.pBonferroni < settings.alpha) {
      const auto ia = std::find(s.variants.begin(), s.variants.end(), t.a) - s.variants.begin();
      const auto ib = std::find(s.variants.begin(), s.variants.end(), t.b) - s.variants.begin();
      chart.brackets.push_back({static_cast<int>(ia), static_cast<int>(ib), stars(t.pBonferroni)});
    }
  const auto& a = s.anova;
  if (a.n < 2) chart.caption = fmt::format("n = {} trial: no ANOVA, no CI", a.n);
  else chart.caption = fmt::format("RM-ANOVA F({:g}, {:g}) = {}, p = {}\npartial η² = {}, n = {} trials", a.df1, a.df2, fmtNum(a.F), fmtP(a.p),
                              fmtNum(a.partialEta2, 2), a.n);
  chart.width = 315;
  chart.height = 330;
  ++report.figures;
  return renderBarChart(chart);
}

/// Bars of RMSE (in BW where the study scored it so) and R² per score.
std::string scoresSection(const ReportSettings& settings, const ReportInputs& in, Report& report) {
  std::map<std::tuple<std::string, std::string, std::string, std::string>, const study::ScoreStatistics*> byKey;
  for (const auto& s : in.stats) byKey[{s.key.quantity, s.key.item, s.key.window, s.key.metric}] = &s;
  std::string bars;
  for (const QuantityInfo& q : quantities()) {
    std::vector<std::string> items;
    for (const auto& s : in.stats)
      if (s.key.quantity == q.name) addUnique(items, s.key.item);
    if (items.empty()) continue;
    const auto c = in.curves.find(q.name);
    const std::string units = c != in.curves.end() ? c->second.units : q.defaultUnits;
    bars += fmt::format("<h3>{}</h3>\n<div class=\"grid bars\">\n", h(q.title));
    for (const std::string& item : items)
      for (const std::string& w : io::scoreWindows()) {
        const auto bw = byKey.find({q.name, item, w, "rmse_bw"});
        const auto rm = byKey.find({q.name, item, w, "rmse"});
        if (bw != byKey.end()) bars += scoreBarChart(*bw->second, "RMSE (BW)", settings, in, report);
        else if (rm != byKey.end()) bars += scoreBarChart(*rm->second, "RMSE (" + units + ")", settings, in, report);
        const auto r2 = byKey.find({q.name, item, w, "r2"});
        if (r2 != byKey.end()) bars += scoreBarChart(*r2->second, "R² (1 − SSres/SStot)", settings, in, report);
      }
    bars += "</div>\n";
  }
  if (bars.empty()) return "";
  return fmt::format("<h2>Scores: RMSE and R² with 95 % CIs</h2>\n<p>Bars: mean over the complete-case trials; whiskers: 95 % CI of "
                     "the mean (t); brackets: Bonferroni-corrected paired t-tests with p &lt; {:g} (* &lt; 0.05, ** &lt; 0.01, *** "
                     "&lt; 0.001). Under each chart the one-way repeated-measures ANOVA over the variants (trials as subjects).</p>\n{}",
                     settings.alpha, bars);
}

/// Iterations per frame of every run, the frames not converged in red, and a table per run.
std::string convergenceSection(const StudyFiles& files, const ReportInputs& in, Report& report) {
  if (files.convergence.empty()) return "";
  std::string body;
  body += "<h2>Per-frame convergence of every run</h2>\n<p>Solver iterations per frame against percent of the run's frames; "
          "frames whose status is not 0 (not converged) are marked in red.</p>\n<div class=\"grid\">\n";
  std::string table = "<table><tr><th class=\"l\">run</th><th>frames</th><th>converged</th><th>not converged</th><th>max "
                      "iterations</th><th>mean iterations</th></tr>\n";
  for (const std::string& v : in.variants) {
    LinePlot plot;
    plot.title = "Convergence · " + v;
    plot.xLabel = "Percent of frames (%)";
    plot.yLabel = "Iterations per frame";
    plot.yFromZero = true;
    plot.width = 660;
    plot.height = 300;
    PlotSeries failed;
    failed.label = "not converged";
    failed.colour = "#D62728";
    failed.markersOnly = true;
    int runs = 0, bad = 0;
    for (const ConvergenceFile& cf : files.convergence) {
      if (cf.run.variant != v) continue;
      const io::Table t = io::readSto(cf.path);
      const int sc = t.requireColumn("status"), ic = t.requireColumn("iterations");
      PlotSeries ps;
      ps.label = cf.run.subject + "/" + cf.run.trial;
      ps.colour = paletteColour(runs);
      ps.strokeWidth = 1.3;
      ps.inLegend = false;
      int nBad = 0;
      double maxIt = 0, sumIt = 0;
      for (Eigen::Index r = 0; r < t.rows(); ++r) {
        const double pct = t.rows() > 1 ? 100.0 * static_cast<double>(r) / static_cast<double>(t.rows() - 1) : 0;
        const double it = t.data(r, ic);
        ps.x.push_back(pct);
        ps.y.push_back(it);
        maxIt = std::max(maxIt, it);
        sumIt += it;
        if (t.data(r, sc) != 0) {
          ++nBad;
          failed.x.push_back(pct);
          failed.y.push_back(it);
        }
      }
      bad += nBad;
      ++runs;
      plot.series.push_back(ps);
      ++report.convergenceLines;
      table += fmt::format("<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td{}>{}</td><td>{:g}</td><td>{:.1f}</td></tr>\n",
                           h(cf.run.name()), t.rows(), t.rows() - nBad, nBad ? " class=\"note\"" : "", nBad, maxIt,
                           t.rows() ? sumIt / static_cast<double>(t.rows()) : 0.0);
    }
    if (runs == 0) continue;
    plot.notes.push_back(fmt::format("{} runs, one line each", runs));
    plot.notes.push_back(fmt::format("{} frames not converged", bad));
    failed.inLegend = true;
    plot.series.push_back(failed);
    body += renderLinePlot(plot);
    ++report.figures;
  }
  body += "</div>\n" + table + "</table>\n";
  return body;
}

/// The RM-ANOVA and post-hoc pairs of every score as a table.
std::string statisticsSection(const ReportSettings& settings, const ReportInputs& in) {
  if (in.stats.empty()) return "";
  std::string body;
  body += "<h2>Repeated-measures ANOVA and post-hoc tests</h2>\n<p>One-way repeated-measures ANOVA over the variants with the "
          "trials as subjects (no sphericity correction); partial η² = SS<sub>variant</sub>/(SS<sub>variant</sub> + "
          "SS<sub>error</sub>), generalized η² = SS<sub>variant</sub>/(SS<sub>variant</sub> + SS<sub>trial</sub> + "
          "SS<sub>error</sub>). Complete cases only: a trial missing any variant's value for a score is dropped from that "
          "score. Paired t-tests between every pair, p × number of pairs (Bonferroni, capped at 1).</p>\n";
  body += "<table><tr><th class=\"l\">quantity</th><th class=\"l\">item</th><th class=\"l\">window</th><th class=\"l\">metric</th>"
          "<th>n</th><th>dropped</th><th>F</th><th>df</th><th>p</th><th>partial η²</th><th>generalized η²</th><th class=\"l\">"
          "significant pairs (p<sub>Bonf</sub>)</th></tr>\n";
  for (const auto& s : in.stats) {
    std::string sig;
    for (const auto& t : s.pairs)
      if (t.pBonferroni < settings.alpha)
        sig += fmt::format("{}{} − {}: {} [{}, {}], p = {}", sig.empty() ? "" : "<br>", h(t.a), h(t.b), fmtNum(t.meanDifference),
                           fmtNum(t.ciLow), fmtNum(t.ciHigh), fmtP(t.pBonferroni));
    const auto& a = s.anova;
    body += fmt::format("<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td>"
                        "<td>{}</td><td>{}</td><td>{:g}, {:g}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"w\">{}</td></tr>\n",
                        h(s.key.quantity), h(s.key.item), h(s.key.window), h(s.key.metric), a.n, s.excluded.size(), fmtNum(a.F, 4),
                        a.df1, a.df2, fmtP(a.p), fmtNum(a.partialEta2), fmtNum(a.generalizedEta2), sig);
  }
  body += "</table>\n";
  return body;
}

/// Versions, the settings files the study wrote, the run headers and what was left out.
std::string settingsSection(const StudyFiles& files, const ReportSettings& settings, const ReportInputs& in, const Report& report) {
  std::string body = "<h2>Settings and versions</h2>\n<table>";
  std::vector<std::pair<std::string, std::string>> versions = settings.versions;
  int sMajor = 0, sMinor = 0, sBuild = 0;
  SimTK_version_simbody(&sMajor, &sMinor, &sBuild);
  versions.emplace_back("Simbody", fmt::format("{}.{}.{}", sMajor, sMinor, sBuild));
  versions.emplace_back("compiler", __VERSION__);
  versions.emplace_back("Boost", std::string(BOOST_LIB_VERSION));
  versions.emplace_back("Eigen", fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION));
  versions.emplace_back("fmt", fmt::format("{}.{}.{}", FMT_VERSION / 10000, FMT_VERSION / 100 % 100, FMT_VERSION % 100));
  for (const auto& [k, v] : versions) body += fmt::format("<tr><th class=\"l\">{}</th><td class=\"l\">{}</td></tr>", h(k), h(v));
  body += "</table>\n";
  for (const std::string& f : files.settings)
    body += fmt::format("<details open><summary>{}</summary><pre>{}</pre></details>\n", h(f), h(readWhole(f)));
  if (!in.runComments.empty()) {
    body += "<details><summary>Header comments of each run's estimate files (the settings they were written with)</summary><pre>";
    for (const auto& [run, lines] : in.runComments) {
      body += h(run) + "\n";
      for (const auto& l : lines) body += "    " + h(l) + "\n";
    }
    body += "</pre></details>\n";
  }
  if (!report.notes.empty()) {
    body += "<h3>Left out</h3><ul>";
    for (const auto& n : report.notes) body += "<li class=\"note\">" + h(n) + "</li>";
    body += "</ul>\n";
  }
  return body;
}

}  // namespace

Report buildReport(const StudyFiles& files, const ReportSettings& settings) {
  Report report;
  report.notes = files.notes;  // the study folder's files left out (study_folder.h)
  const ReportInputs in = readReportInputs(files, settings, report);
  std::string body = glanceSection(files, settings, in);
  body += seriesSection(settings, in, report);
  body += scoresSection(settings, in, report);
  body += convergenceSection(files, in, report);
  body += statisticsSection(settings, in);
  body += settingsSection(files, settings, in, report);
  report.html = fmt::format("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" "
                            "content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<style>{}</style>\n</head>\n<body>\n<main>\n{}"
                            "</main>\n</body>\n</html>\n",
                            h(settings.title), kCss, body);
  return report;
}

}  // namespace myoknee::report
