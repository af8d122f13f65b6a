// myoknee report: one self-contained HTML file from a study's output folder (figures as inline
// SVG, no network needed to view it).
#include "commands.h"

#include "myoknee/io/atomic_file.h"
#include "myoknee/report/html_report.h"
#include "myoknee/report/study_folder.h"
#include "myoknee/version.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <memory>

namespace myoknee::cli {

namespace {

struct ReportArgs {
  std::string folder, out, title = "myoknee study report";
  bool overwrite = false;
};

int runReport(const ReportArgs& a) {
  checkOutputPath(a.out, a.overwrite);
  const report::StudyFiles files = report::findStudyFiles(a.folder);
  report::ReportSettings s;
  s.title = a.title;
  s.versions = {{"myoknee", myoknee::version()}};
  const report::Report r = report::buildReport(files, s);
  for (const auto& n : r.notes) spdlog::warn("{}", n);
  io::AtomicFile file(a.out);
  file.stream() << r.html;
  file.commit();
  fmt::print("{}: {} series files, {} convergence files; {} figures, {} mean curves\nwrote {}\n", a.folder, files.series.size(),
             files.convergence.size(), r.figures, r.curves, a.out);
  return 0;
}

}  // namespace

Command addReport(CLI::App& app) {
  auto args = std::make_shared<ReportArgs>();
  Command c;
  c.app = app.add_subcommand("report", "A self-contained HTML report of a study's output folder (figures as inline SVG)");
  auto* cmd = c.app;
  cmd->add_option("study_out", args->folder, "The study's output folder (scores.csv, <subject>/<trial>/<variant>/...)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", args->out, "Report (.html)")->required();
  cmd->add_option("--title", args->title, "Title of the report")->capture_default_str();
  cmd->add_flag("--overwrite", args->overwrite, "Replace an existing output file");
  c.run = [args] { return runReport(*args); };
  return c;
}

}  // namespace myoknee::cli
