// myoknee stats: repeated-measures ANOVA over the variants of a study's score table (trials as
// subjects) and Bonferroni-corrected paired t-tests, per score; writes a CSV table and prints a
// summary.
#include "commands.h"

#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/score_table.h"
#include "myoknee/study/statistics.h"

#include <fmt/format.h>

#include <cmath>
#include <memory>

namespace myoknee::cli {

namespace {

struct StatsArgs {
  std::string scores, out;
  double confidence = 0.95;
  bool overwrite = false;
};

int runStats(const StatsArgs& a) {
  checkOutputPath(a.out, a.overwrite);
  if (!(a.confidence > 0 && a.confidence < 1))
    throw InputError(inputMessage("--confidence", "", "a level between 0 and 1 (got " + fmt::format("{}", a.confidence) + ")"));
  const io::ScoreTable table = io::readScoreTable(a.scores);
  if (table.rows.empty()) throw InputError(inputMessage(a.scores, "", "no score rows after the header"));
  study::StatisticsSettings s;
  s.confidence = a.confidence;
  const auto stats = study::calcStatistics(table, s);
  io::AtomicFile file(a.out);
  file.stream() << study::statisticsToCsv(stats);
  file.commit();
  fmt::print("{}: {} scores; repeated-measures ANOVA over the variants (trials as subjects, complete cases), "
             "Bonferroni-corrected paired t-tests (pairs with p < 0.05 listed)\n{}",
             a.scores, stats.size(), study::statisticsToText(stats));
  fmt::print("wrote {}\n", a.out);
  return 0;
}

}  // namespace

Command addStats(CLI::App& app) {
  auto args = std::make_shared<StatsArgs>();
  Command c;
  c.app = app.add_subcommand("stats", "Repeated-measures ANOVA and Bonferroni paired t-tests of a study's score table");
  auto* cmd = c.app;
  cmd->add_option("scores", args->scores, "Score table (scores.csv: subject,trial,variant,quantity,item,window,metric,value)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "Statistics table (.csv)")->required();
  cmd->add_option("--confidence", args->confidence, "Level of the confidence intervals")->capture_default_str();
  cmd->add_flag("--overwrite", args->overwrite, "Replace an existing output file");
  c.run = [args] { return runStats(*args); };
  return c;
}

}  // namespace myoknee::cli
