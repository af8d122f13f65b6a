// myoknee score, run as users run it: a scores table from two small .sto files, and bad input
// (unknown column, no overlap, NaN, bad window) that exits with 2 and writes nothing.
#include "myoknee/io/table.h"
#include "cli_runner.h"
#include "shared_data.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace fs = std::filesystem;
using myoknee::test::readText;
using myoknee::test::RunResult;
using myoknee::test::runCli;
using myoknee::test::tempDir;
using myoknee::test::writeText;

namespace {

// F(t) = 1 + 4t(1 − t) on 0 … 1 s (peak 2 at 0.5 s): the estimate every 0.05 s, the reference
// every 0.1 s, so that aligned in time they agree; N = −F; G = 0.
std::string series(const std::string& name, int perSecond, bool estimate, const std::string& timeLabel = "time") {
  const int n = perSecond + 1;
  std::string s = name + "\nversion=1\nnRows=" + std::to_string(n) + "\nnColumns=" + (estimate ? "4" : "2") +
                  "\ninDegrees=no\nendheader\n" + timeLabel + (estimate ? "\tF\tN\tG\n" : "\tF_total\n");
  for (int k = 0; k < n; ++k) {
    const double t = k / static_cast<double>(perSecond), f = 1 + 4 * t * (1 - t);  // k/20 and 2k/20 the same double
    s += estimate ? fmt::format("{}\t{}\t{}\t0\n", t, f, -f) : fmt::format("{}\t{}\n", timeLabel == "time" ? t : 100 * t, f);
  }
  return s;
}
const std::string kEstimate = series("estimate", 20, true), kReference = series("reference", 10, false);

}  // namespace

TEST(CliScore, WritesAndPrintsTheTable) {
  const fs::path dir = tempDir("cli-score");
  writeText(dir / "e.sto", kEstimate);
  writeText(dir / "r.sto", kReference);
  const std::string out = (dir / "scores.csv").string();
  const RunResult r = runCli(dir, {"score", "--estimate", (dir / "e.sto").string(), "--reference", (dir / "r.sto").string(),
                                   "--columns", "F:F_total", "--peak-windows", "0-50,50-100", "--out", out});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  // Aligned in time on the reference's 11 samples the estimate equals the reference; both peak
  // at 2 (50 %), the estimate's own peak beside the reference's.
  const std::string csv = readText(out);
  EXPECT_NE(csv.find("error_at_peak,estimate_peak,estimate_peak_percent\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("F,F_total,all,11,0,1,1,2,0.5,50,2,0,2,50\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("F,F_total,0-50,6,"), std::string::npos) << csv;
  EXPECT_NE(r.output.find("est peak"), std::string::npos) << r.output;
  std::printf("%s", r.output.c_str());
  // Existing output is not replaced without --overwrite.
  const RunResult again = runCli(dir, {"score", "--estimate", (dir / "e.sto").string(), "--reference", (dir / "r.sto").string(),
                                       "--columns", "F:F_total", "--out", out});
  EXPECT_EQ(again.exitCode, 2) << again.output;
}

// Issue 15.1: against a percent-based reference the default aligns in percent; --align time
// warns and, with fewer than 10 samples aligned (none here; 2 with eTibia), refuses.
TEST(CliScore, PercentReferenceAlignsInPercentOrIsRefused) {
  const fs::path dir = tempDir("cli-score-percent");
  writeText(dir / "e.sto", kEstimate);
  writeText(dir / "p.sto", series("percent_reference", 10, false, "percent"));
  const std::string e = (dir / "e.sto").string(), p = (dir / "p.sto").string();
  const RunResult r = runCli(dir, {"score", "--estimate", e, "--reference", p, "--columns", "F:F_total", "--out", (dir / "a.csv").string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("aligned in percent (auto)"), std::string::npos) << r.output;
  EXPECT_NE(readText(dir / "a.csv").find("F,F_total,all,101,"), std::string::npos);
  const RunResult time = runCli(dir, {"score", "--estimate", e, "--reference", p, "--columns", "F:F_total", "--align", "time",
                                      "--out", (dir / "t.csv").string()});
  EXPECT_EQ(time.exitCode, 2) << time.output;
  EXPECT_NE(time.output.find("WARNING: the reference's first column is 'percent'"), std::string::npos) << time.output;
  EXPECT_NE(time.output.find("at least 10 reference samples; 0 align"), std::string::npos) << time.output;
  EXPECT_NE(time.output.find("align in percent"), std::string::npos) << time.output;
  EXPECT_FALSE(fs::exists(dir / "t.csv"));
}

// The ps eTibia file (first column percent, 101 rows) against an estimate in seconds.
TEST(CliScore, EtibiaReferenceIsAlignedInPercent) {
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss1_etibia.sto");
  const fs::path dir = tempDir("cli-score-etibia");
  const std::string ref = myoknee::test::dataPath("ps/etibia/PS_ngait_og_ss1_etibia.sto");
  const myoknee::io::Table t = myoknee::io::readSto(ref);
  // The same force as an estimate over a 0.7 s stance starting at 0.45 s.
  myoknee::io::Table est = t;
  for (double& time : est.time) time = 0.45 + 0.007 * time;
  est.timeLabel = "time";
  myoknee::io::writeSto(est, (dir / "jcf.sto").string());
  const RunResult r = runCli(dir, {"score", "--estimate", (dir / "jcf.sto").string(), "--reference", ref, "--columns", "F_total",
                                   "--out", (dir / "s.csv").string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("aligned in percent (auto)"), std::string::npos) << r.output;
  EXPECT_NE(readText(dir / "s.csv").find("F_total,F_total,all,101,"), std::string::npos) << readText(dir / "s.csv");
}

// Sign flip and magnitude per column, a time window, and the message when --columns is needed.
TEST(CliScore, SignFlipAbsWindowAndColumnsMessage) {
  const fs::path dir = tempDir("cli-score-columns");
  writeText(dir / "e.sto", kEstimate);
  writeText(dir / "r.sto", kReference);
  const std::string e = (dir / "e.sto").string(), ref = (dir / "r.sto").string();
  const RunResult r = runCli(dir, {"score", "--estimate", e, "--reference", ref, "--columns=-N:F_total,abs(N):F_total", "--out",
                                   (dir / "s.csv").string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string csv = readText(dir / "s.csv");
  EXPECT_NE(csv.find("-N,F_total,all,11,0,1,1,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("abs(N),F_total,all,11,0,1,1,"), std::string::npos) << csv;
  // 0.2 … 0.8 s: 7 reference samples are too few; 0 … 0.9 s gives 10.
  const RunResult narrow = runCli(dir, {"score", "--estimate", e, "--reference", ref, "--columns", "F:F_total", "--start", "0.2",
                                        "--end", "0.8", "--out", (dir / "n.csv").string()});
  EXPECT_EQ(narrow.exitCode, 2) << narrow.output;
  EXPECT_NE(narrow.output.find("7 align"), std::string::npos) << narrow.output;
  const RunResult window = runCli(dir, {"score", "--estimate", e, "--reference", ref, "--columns", "F:F_total", "--start", "0",
                                        "--end", "0.9", "--out", (dir / "w.csv").string()});
  ASSERT_EQ(window.exitCode, 0) << window.output;
  EXPECT_NE(readText(dir / "w.csv").find("F,F_total,all,10,0,1,1,2,0.5,"), std::string::npos) << readText(dir / "w.csv");
  const RunResult none = runCli(dir, {"score", "--estimate", e, "--reference", ref, "--out", (dir / "x.csv").string()});
  EXPECT_EQ(none.exitCode, 2) << none.output;
  EXPECT_NE(none.output.find("no column label is in both files, so --columns EST:REF"), std::string::npos) << none.output;
  EXPECT_NE(none.output.find("reference columns in " + ref + ": F_total"), std::string::npos) << none.output;
}

TEST(CliScore, BadInputExitsWithTwoAndWritesNothing) {
  const fs::path dir = tempDir("cli-score-bad");
  writeText(dir / "e.sto", kEstimate);
  writeText(dir / "r.sto", kReference);
  writeText(dir / "late.sto",
            "late\nversion=1\nnRows=2\nnColumns=2\ninDegrees=no\nendheader\ntime\tF_total\n5\t1\n6\t2\n");
  writeText(dir / "nan.sto", "nan\nversion=1\nnRows=2\nnColumns=2\ninDegrees=no\nendheader\ntime\tF_total\n0\tNaN\n1\t2\n");
  const std::string e = (dir / "e.sto").string(), out = (dir / "scores.csv").string();
  struct Case {
    std::string reference, columns, extra, expect;
  };
  const Case cases[] = {{(dir / "r.sto").string(), "F:nope", "", "nope"},
                        {(dir / "late.sto").string(), "F:F_total", "", "overlapping"},
                        {(dir / "nan.sto").string(), "F:F_total", "", "nan.sto"},
                        {(dir / "r.sto").string(), "F:F_total", "70-20", "--peak-windows"}};
  for (const Case& c : cases) {
    const RunResult r = c.extra.empty()
                            ? runCli(dir, {"score", "--estimate", e, "--reference", c.reference, "--columns", c.columns, "--out", out})
                            : runCli(dir, {"score", "--estimate", e, "--reference", c.reference, "--columns", c.columns,
                                           "--peak-windows", c.extra, "--out", out});
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out)) << "nothing is written for bad input";
  }
}
