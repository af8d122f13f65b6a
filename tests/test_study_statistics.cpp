// Repeated-measures ANOVA, paired t-tests and the score table: values worked by hand (closed forms
// of the F(2, d) and t(2) tails), complete-case handling, bad tables. statsmodels/scipy agreement
// is the ctest StatsmodelsAgreement (tests/fixtures/statsmodels_agreement.py).
#include "myoknee/io/score_table.h"
#include "myoknee/study/statistics.h"

#include "cli_runner.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

namespace fs = std::filesystem;
using myoknee::io::readScoreTable;
using myoknee::test::expectInputError;
using myoknee::test::readText;
using myoknee::test::runCli;
using myoknee::test::tempDir;
using myoknee::test::writeText;

namespace {

/// The number after `prefix` in `csv` (NaN when the prefix is not there).
double valueAfter(const std::string& csv, const std::string& prefix) {
  const size_t at = csv.find(prefix);
  if (at == std::string::npos) return std::nan("");
  return std::stod(csv.substr(at + prefix.size()));
}

// 3 trials × 3 variants: SS_cond = 666/81, SS_subj = 774/81, SS_err = 144/81, F(2, 4) = 9.25.
Eigen::MatrixXd handWorked() {
  Eigen::MatrixXd y(3, 3);
  y << 1, 2, 4, 2, 3, 3, 3, 5, 6;
  return y;
}

}  // namespace

TEST(Statistics, RmAnovaEqualsTheHandWorkedSumsOfSquares) {
  const auto a = myoknee::study::calcRmAnova(handWorked());
  EXPECT_NEAR(a.ssConditions, 666.0 / 81, 1e-13);
  EXPECT_NEAR(a.ssSubjects, 774.0 / 81, 1e-13);
  EXPECT_NEAR(a.ssError, 144.0 / 81, 1e-13);
  EXPECT_EQ(a.df1, 2);
  EXPECT_EQ(a.df2, 4);
  EXPECT_NEAR(a.F, 9.25, 1e-13);
  // F(2, d) upper tail in closed form: (1 + 2F/d)^(−d/2) = 5.625^−2.
  EXPECT_NEAR(a.p, 1 / (5.625 * 5.625), 1e-15);
  EXPECT_NEAR(a.partialEta2, 666.0 / 810, 1e-14);
  EXPECT_NEAR(a.generalizedEta2, 666.0 / 1584, 1e-14);
}

TEST(Statistics, PairedTTestEqualsTheClosedFormOfTwoDegreesOfFreedom) {
  const Eigen::MatrixXd y = handWorked();
  const auto t = myoknee::study::calcPairedTest(y.col(0), y.col(2), 3);
  // d = −3, −1, −3: mean −7/3, s_d = √(4/3), t = −3.5 on 2 df; two-sided p = 1 − |t|/√(2 + t²).
  EXPECT_NEAR(t.meanDifference, -7.0 / 3, 1e-15);
  EXPECT_NEAR(t.sdDifference, std::sqrt(4.0 / 3), 1e-15);
  EXPECT_NEAR(t.t, -3.5, 1e-14);
  EXPECT_EQ(t.df, 2);
  const double p = 1 - 3.5 / std::sqrt(2 + 3.5 * 3.5);
  EXPECT_NEAR(t.p, p, 1e-15);
  EXPECT_NEAR(t.pBonferroni, 3 * p, 1e-15);
  // t(2) quantile in closed form: t_P = (2P − 1)/√(2P(1 − P)), P = 0.975.
  const double q = (2 * 0.975 - 1) / std::sqrt(2 * 0.975 * 0.025);
  EXPECT_NEAR(t.ciLow, -7.0 / 3 - q * std::sqrt(4.0 / 3) / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(t.ciHigh, -7.0 / 3 + q * std::sqrt(4.0 / 3) / std::sqrt(3.0), 1e-12);
  // Two variants: F equals t².
  Eigen::MatrixXd two(3, 2);
  two << y.col(0), y.col(2);
  EXPECT_NEAR(myoknee::study::calcRmAnova(two).F, 3.5 * 3.5, 1e-12);
  EXPECT_NEAR(myoknee::study::calcRmAnova(two).p, p, 1e-14);
}

// The statistics do not depend on the scale of the scores, also where squares overflow or
// underflow a double (issue 29: values near 1e160 gave t = −0 and p = 1 for a p of about 0.5).
TEST(Statistics, ScaleOfTheScoresChangesNoStatistic) {
  Eigen::MatrixXd y(5, 3);
  y << 1.0, 1.3, 0.7,  //
      1.2, 1.1, 1.3,   //
      0.9, 1.4, 0.6,   //
      1.1, 1.0, 1.3,   //
      1.0, 1.2, 0.95;
  const auto a = myoknee::study::calcRmAnova(y);
  const auto t = myoknee::study::calcPairedTest(y.col(0), y.col(2), 3);
  const auto m = myoknee::study::calcSummary(y.col(1));
  std::printf("unscaled: F = %.6g, p = %.6g; t = %.6g, p = %.6g\n", a.F, a.p, t.t, t.p);
  EXPECT_NEAR(t.p, 0.5301776477578163, 1e-13);  // scipy.stats.ttest_rel; a p near 0.5, the case that overflowed
  for (double scale : {1e160, -1e160, 1e300, 1e-160, 1e-300, 3.7e-310}) {
    const auto as = myoknee::study::calcRmAnova(scale * y);
    const auto ts = myoknee::study::calcPairedTest(scale * y.col(0), scale * y.col(2), 3);
    const auto ms = myoknee::study::calcSummary(scale * y.col(1));
    const double tol = std::abs(scale) < 1e-300 ? 1e-10 : 1e-13;  // subnormal inputs carry fewer digits
    EXPECT_NEAR(as.F, a.F, tol * a.F) << scale;
    EXPECT_NEAR(as.p, a.p, tol) << scale;
    EXPECT_NEAR(as.partialEta2, a.partialEta2, tol) << scale;
    EXPECT_NEAR(as.generalizedEta2, a.generalizedEta2, tol) << scale;
    EXPECT_NEAR(std::abs(ts.t), std::abs(t.t), tol * std::abs(t.t)) << scale;
    EXPECT_NEAR(ts.p, t.p, tol) << scale;
    EXPECT_NEAR(ts.meanDifference / scale, t.meanDifference, tol) << scale;
    EXPECT_NEAR(ts.sdDifference / std::abs(scale), t.sdDifference, tol) << scale;
    EXPECT_NEAR(ms.mean / scale, m.mean, tol) << scale;
    EXPECT_NEAR(ms.sd / std::abs(scale), m.sd, tol) << scale;
  }
  // Values a few ulps from the largest double: a − b itself would overflow.
  const double big = 0.45 * std::numeric_limits<double>::max();  // the inputs fit, a − b (up to 1.1 of the largest double) would not
  const auto tb = myoknee::study::calcPairedTest(big * y.col(0), -big * y.col(2), 1);
  EXPECT_TRUE(std::isfinite(tb.t));
  EXPECT_GT(tb.t, 10);
}

TEST(Statistics, CompleteCasesOnlyAndTheDroppedTrialsAreListed) {
  const fs::path dir = tempDir("statistics-complete-cases");
  // Trial s/t4 misses variant b (a failed run), s/t5 has NaN for c: both are dropped; the rest is
  // the hand-worked table.
  writeText(dir / "scores.csv",
            "subject,trial,variant,quantity,item,window,metric,value\n"
            "s,t1,a,contact_force,total,whole,rmse_bw,1\ns,t1,b,contact_force,total,whole,rmse_bw,2\n"
            "s,t1,c,contact_force,total,whole,rmse_bw,4\ns,t2,a,contact_force,total,whole,rmse_bw,2\n"
            "s,t2,b,contact_force,total,whole,rmse_bw,3\ns,t2,c,contact_force,total,whole,rmse_bw,3\n"
            "s,t4,a,contact_force,total,whole,rmse_bw,9\ns,t4,c,contact_force,total,whole,rmse_bw,9\n"
            "s,t5,a,contact_force,total,whole,rmse_bw,0\ns,t5,b,contact_force,total,whole,rmse_bw,0\n"
            "s,t5,c,contact_force,total,whole,rmse_bw,nan\n"
            "s,t3,a,contact_force,total,whole,rmse_bw,3\ns,t3,b,contact_force,total,whole,rmse_bw,5\n"
            "s,t3,c,contact_force,total,whole,rmse_bw,6\n");
  const auto stats = myoknee::study::calcStatistics(readScoreTable((dir / "scores.csv").string()));
  ASSERT_EQ(stats.size(), 1u);
  const auto& s = stats[0];
  EXPECT_EQ(s.variants, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(s.trials, (std::vector<std::string>{"s/t1", "s/t2", "s/t3"}));
  EXPECT_EQ(s.excluded, (std::vector<std::string>{"s/t4", "s/t5"}));
  EXPECT_NEAR(s.anova.F, 9.25, 1e-13);
  ASSERT_EQ(s.pairs.size(), 3u);
  EXPECT_EQ(s.pairs[1].a, "a");
  EXPECT_EQ(s.pairs[1].b, "c");
  EXPECT_NEAR(s.pairs[1].t, -3.5, 1e-14);
  ASSERT_EQ(s.summaries.size(), 3u);
  EXPECT_NEAR(s.summaries[0].mean, 2, 1e-15);
  EXPECT_NEAR(s.summaries[0].sd, 1, 1e-15);
  const std::string csv = myoknee::study::statisticsToCsv(stats);
  EXPECT_NEAR(valueAfter(csv, "contact_force,total,whole,rmse_bw,anova,,,3,2,,,,,"), 9.25, 1e-13) << csv;
  EXPECT_NE(csv.find(",s/t4;s/t5\n"), std::string::npos) << csv;
}

TEST(Statistics, TooFewTrialsGiveNaNNotAnError) {
  Eigen::MatrixXd one(1, 3);
  one << 1, 2, 3;
  const auto a = myoknee::study::calcRmAnova(one);
  EXPECT_TRUE(std::isnan(a.F));
  EXPECT_TRUE(std::isnan(a.p));
  const auto t = myoknee::study::calcPairedTest(one.col(0), one.col(1), 3);
  EXPECT_TRUE(std::isnan(t.p));
  EXPECT_EQ(t.meanDifference, -1);
}

TEST(ScoreTable, BadTablesNameTheFileLineAndWhatWasExpected) {
  const fs::path dir = tempDir("score-table-bad");
  const std::string header = "subject,trial,variant,quantity,item,window,metric,value\n";
  auto check = [&](const std::string& name, const std::string& content, const std::vector<std::string>& pieces) {
    writeText(dir / name, content);
    const std::string path = (dir / name).string();
    std::vector<std::string> all = pieces;
    all.push_back(path);
    expectInputError([&] { readScoreTable(path); }, all);
  };
  check("header.csv", "subject,trial,value\n", {"line 1", "expected the header"});
  check("fields.csv", header + "s,t,v,moment,knee,whole,rmse\n", {"line 2", "expected 8 comma-separated fields"});
  check("quantity.csv", header + "s,t,v,force,knee,whole,rmse,1\n", {"line 2", "quantity", "'force'"});
  check("window.csv", header + "s,t,v,moment,knee,stance,rmse,1\n", {"line 2", "window", "'stance'"});
  check("metric.csv", header + "s,t,v,moment,knee,whole,mae,1\n", {"line 2", "metric", "'mae'"});
  check("value.csv", header + "s,t,v,moment,knee,whole,rmse,1.2.3\n", {"line 2", "value: a number"});
  check("inf.csv", header + "s,t,v,moment,knee,whole,rmse,inf\n", {"line 2", "finite"});
  check("empty-name.csv", header + "s,,v,moment,knee,whole,rmse,1\n", {"line 2", "empty trial"});
  check("repeat.csv", header + "s,t,v,moment,knee,whole,rmse,1\ns,t,v,moment,knee,whole,rmse,2\n", {"line 3", "as line 2"});
  check("empty.csv", "", {"empty file"});
}

TEST(ScoreTable, WriteReadsBackWithNaN) {
  const fs::path dir = tempDir("score-table-write");
  myoknee::io::ScoreTable t;
  t.rows.push_back({"ps", "ss1", "so_1dof", "contact_force", "total", "whole", "rmse_bw", 0.1 + 0.2, 0});
  t.rows.push_back({"ps", "ss1", "so_1dof", "contact_force", "total", "whole", "r2", std::nan(""), 0});
  myoknee::io::writeScoreTable(t, (dir / "s.csv").string());
  const auto back = readScoreTable((dir / "s.csv").string());
  ASSERT_EQ(back.rows.size(), 2u);
  EXPECT_EQ(back.rows[0].value, 0.1 + 0.2);
  EXPECT_TRUE(std::isnan(back.rows[1].value));
  EXPECT_EQ(back.rows[1].line, 3);
}

TEST(CliStats, WritesTheTableAndRejectsABadOneWithNothingWritten) {
  const fs::path dir = tempDir("cli-stats");
  std::string csv = "subject,trial,variant,quantity,item,window,metric,value\n";
  const double y[3][3] = {{1, 2, 4}, {2, 3, 3}, {3, 5, 6}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      csv += "s,t" + std::to_string(i) + "," + std::string(1, char('a' + j)) + ",moment,knee_angle_l,whole,rmse," +
             std::to_string(y[i][j]) + "\n";
  writeText(dir / "scores.csv", csv);
  const std::string out = (dir / "stats.csv").string();
  auto r = runCli(dir, {"stats", (dir / "scores.csv").string(), "--out", out});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NEAR(valueAfter(readText(out), "moment,knee_angle_l,whole,rmse,anova,,,3,0,,,,,"), 9.25, 1e-13) << readText(out);
  EXPECT_NE(r.output.find("F(2, 4) = 9.25"), std::string::npos) << r.output;
  // Existing output is kept without --overwrite.
  r = runCli(dir, {"stats", (dir / "scores.csv").string(), "--out", out});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("--overwrite"), std::string::npos) << r.output;
  // A bad table: exit 2, its file and line named, nothing written.
  writeText(dir / "bad.csv", csv + "s,t9,a,moment,knee_angle_l,whole,rmse,x\n");
  const std::string out2 = (dir / "stats2.csv").string();
  r = runCli(dir, {"stats", (dir / "bad.csv").string(), "--out", out2});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("bad.csv: line 11: value: a number"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out2));
}
