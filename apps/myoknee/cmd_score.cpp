// myoknee score: RMSE and R² of estimated columns against reference columns, over the whole
// aligned window and per peak window; writes a CSV table and prints it (warnings on stderr).
#include "commands.h"

#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/table.h"
#include "myoknee/study/score.h"

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <memory>

namespace myoknee::cli {

namespace {

struct ScoreArgs {
  std::string estimate, reference, columns, align = "auto", peakWindows, out;
  double scale = 1, start = -std::numeric_limits<double>::infinity(), end = std::numeric_limits<double>::infinity();
  bool overwrite = false;
};

/// The labels of a table for a message: the first eight, then how many more.
std::string someLabels(const io::Table& t) {
  std::string out;
  for (std::size_t i = 0; i < t.labels.size() && i < 8; ++i) out += (i ? ", " : "") + t.labels[i];
  if (t.labels.size() > 8) out += fmt::format(", … ({} in all)", t.labels.size());
  return out;
}

/// "est:ref,est2:ref2" (a label alone pairs with the same label); empty: every label in both.
std::vector<std::pair<std::string, std::string>> parseColumns(const std::string& text, const io::Table& e, const io::Table& r) {
  std::vector<std::pair<std::string, std::string>> out;
  if (text.empty()) {
    for (const auto& l : e.labels)
      if (r.column(l) >= 0) out.emplace_back(l, l);
    if (out.empty())
      throw InputError(inputMessage(e.source, "",
                                    fmt::format("no column label is in both files, so --columns EST:REF,... must pair them "
                                                "(e.g. --columns=-{}:{}, '-' flips the sign, abs(EST) takes the magnitude); "
                                                "estimate columns: {}; reference columns in {}: {}",
                                                e.labels.empty() ? "EST" : e.labels.front(), r.labels.empty() ? "REF" : r.labels.front(),
                                                someLabels(e), r.source, someLabels(r))));
    return out;
  }
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, comma - start);
    const size_t colon = item.rfind(':');
    const std::string est = item.substr(0, colon), ref = colon == std::string::npos ? est : item.substr(colon + 1);
    if (est.empty() || ref.empty()) throw InputError(inputMessage("--columns", "'" + item + "'", "EST:REF column labels"));
    out.emplace_back(est, ref);
    start = comma + 1;
  }
  return out;
}

/// An estimate column spec "-NAME" (sign flipped, e.g. COMAK's contact_force_y, compressive
/// negative) or "abs(NAME)" becomes a column of that label in `e`; a plain label is left alone.
void addTransformedColumn(io::Table& e, const std::string& spec) {
  if (e.column(spec) >= 0) return;
  const bool negate = spec.size() > 1 && spec[0] == '-';
  const bool absolute = spec.size() > 5 && spec.rfind("abs(", 0) == 0 && spec.back() == ')';
  if (!negate && !absolute) return;  // scoreColumns names the missing column
  const std::string name = negate ? spec.substr(1) : spec.substr(4, spec.size() - 5);
  const int c = e.requireColumn(name);
  e.labels.push_back(spec);
  e.data.conservativeResize(Eigen::NoChange, e.data.cols() + 1);
  e.data.col(e.data.cols() - 1) = negate ? Eigen::VectorXd(-e.data.col(c)) : Eigen::VectorXd(e.data.col(c).cwiseAbs());
}

int runScore(const ScoreArgs& a) {
  checkOutputPath(a.out, a.overwrite);
  io::Table e = io::readSto(a.estimate), r = io::readSto(a.reference);
  study::ScoreSettings s;
  s.minSamples = 10;
  const bool percentColumn = study::hasPercentColumn(r) || study::hasPercentColumn(e);
  std::string align = a.align;
  if (align == "auto") align = percentColumn ? "percent" : "time";
  if (align == "time") s.alignment = study::Alignment::Time;
  else if (align == "percent") s.alignment = study::Alignment::Percent;
  else throw InputError(inputMessage("--align", "'" + a.align + "'", "auto, time or percent"));
  if (align == "time" && percentColumn)
    std::cerr << fmt::format("WARNING: the {}'s first column is '{}', not time, but --align time matches it with seconds; "
                             "--align percent (the default here) compares the cycles\n",
                             study::hasPercentColumn(r) ? "reference" : "estimate",
                             study::hasPercentColumn(r) ? r.timeLabel : e.timeLabel);
  if (!a.peakWindows.empty()) s.peakWindows = study::parsePeakWindows(a.peakWindows, "--peak-windows");
  if (!std::isfinite(a.scale) || a.scale == 0) throw InputError(inputMessage("--scale", "", "a finite non-zero factor"));
  s.estimateScale = a.scale;
  // --start/--end: the estimate's rows in that time window (the reference's too when it is in time).
  if (!(a.start < a.end)) throw InputError(inputMessage("--start/--end", fmt::format("{} … {}", a.start, a.end), "start < end"));
  const bool windowed = std::isfinite(a.start) || std::isfinite(a.end);
  if (windowed) {
    e = rowsBetween(e, a.start, a.end);
    if (!study::hasPercentColumn(r) && s.alignment == study::Alignment::Time) r = rowsBetween(r, a.start, a.end);
  }

  const auto columns = parseColumns(a.columns, e, r);
  for (const auto& [est, ref] : columns) addTransformedColumn(e, est);
  const auto scores = study::scoreColumns(e, r, columns, s);
  io::AtomicFile file(a.out);
  file.stream() << study::scoresToCsv(scores);
  file.commit();
  fmt::print("{} vs {} (aligned in {}{}, estimate × {:g}{})\n{}", a.estimate, a.reference, align,
             a.align == "auto" ? " (auto)" : "", a.scale,
             windowed ? fmt::format(", estimate rows {:g} … {:g} s", e.time.front(), e.time.back()) : std::string(),
             study::scoresToText(scores));
  fmt::print("wrote {}\n", a.out);
  return 0;
}

}  // namespace

Command addScore(CLI::App& app) {
  auto args = std::make_shared<ScoreArgs>();
  Command c;
  c.app = app.add_subcommand("score", "RMSE and R² of estimated series against measured ones (whole window and peaks)");
  auto* cmd = c.app;
  cmd->add_option("--estimate", args->estimate, "Estimated series (.sto/.mot)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--reference", args->reference, "Measured series (.sto/.mot)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--columns", args->columns, "Pairs EST:REF, comma-separated (default: every label in both files); -EST flips the sign, abs(EST) the magnitude");
  cmd->add_option("--align", args->align,
                  "auto (percent when a file's first column is percent, as eTibia's, else time), time (interpolate onto the "
                  "reference times over the overlap) or percent (both onto 0..100 %, 101 points)")
      ->capture_default_str();
  cmd->add_option("--start", args->start, "Score the estimate from this time (s; the reference too when it is in time)");
  cmd->add_option("--end", args->end, "Score the estimate up to this time (s)");
  cmd->add_option("--peak-windows", args->peakWindows, "Peak windows in percent, e.g. 0-50,50-100");
  cmd->add_option("--scale", args->scale, "Factor applied to the estimate (e.g. 1/body weight in N)")->capture_default_str();
  cmd->add_option("--out", args->out, "Scores table (.csv)")->required();
  cmd->add_flag("--overwrite", args->overwrite, "Replace an existing output file");
  c.run = [args] { return runScore(*args); };
  return c;
}

}  // namespace myoknee::cli
