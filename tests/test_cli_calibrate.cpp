// `myoknee calibrate --study`: the OpenSim route from the command line — its folder of outputs,
// the same parameters from the same inputs and seed, a different seed giving different ones, and
// bad input (exit 2, the file and what was expected, nothing written).
#include "cli_runner.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace myoknee {
namespace {

namespace fs = std::filesystem;

const std::string kStudy = std::string(MYOKNEE_SOURCE_DIR) + "/examples/study.xml";

TEST(CliCalibrate, StudySubjectWritesTheFolderAndIsReproducible) {
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss1_etibia.sto");
  const fs::path dir = test::tempDir("cli-calibrate-study");
  const std::string root = test::sharedDataDir().string();
  auto run = [&](const std::string& out, const std::string& seed) {
    return test::runCli(dir, {"calibrate", "--study", kStudy, "--root", root, "--subject", "ps", "--out", (dir / out).string(),
                              "--max-evaluations", "20000", "--seed", seed});
  };
  const auto a = run("a", "1");
  ASSERT_EQ(a.exitCode, 0) << a.output;
  EXPECT_NE(a.output.find("stage 1: "), std::string::npos) << a.output;  // progress per temperature stage
  for (const char* f : {"calibrated_subject.xml", "calibrated.osim", "calibration_report.txt"}) EXPECT_TRUE(fs::exists(dir / "a" / f)) << f;
  const std::string report = test::readText(dir / "a" / "calibration_report.txt");
  EXPECT_NE(report.find("210 parameters, 40 muscles"), std::string::npos) << report.substr(0, 400);
  EXPECT_NE(report.find("# tibiofemoral contact-force peaks per trial"), std::string::npos);
  const auto b = run("b", "1");
  ASSERT_EQ(b.exitCode, 0) << b.output;
  EXPECT_EQ(test::readText(dir / "a" / "calibrated_subject.xml"), test::readText(dir / "b" / "calibrated_subject.xml"));
  EXPECT_EQ(test::readText(dir / "a" / "calibrated.osim"), test::readText(dir / "b" / "calibrated.osim"));
  const auto c = run("c", "2");
  ASSERT_EQ(c.exitCode, 0) << c.output;
  EXPECT_NE(test::readText(dir / "a" / "calibrated_subject.xml"), test::readText(dir / "c" / "calibrated_subject.xml"));
  // An existing folder is not replaced without --overwrite.
  const auto again = run("a", "1");
  EXPECT_EQ(again.exitCode, 2) << again.output;
  EXPECT_NE(again.output.find("pass --overwrite"), std::string::npos) << again.output;
}

TEST(CliCalibrate, StudyBadInputExitsTwoAndWritesNothing) {
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss1_etibia.sto");
  const fs::path dir = test::tempDir("cli-calibrate-bad");
  const std::string root = test::sharedDataDir().string();
  const std::string out = (dir / "out").string();
  // A study whose subject runs no calibrated variant and names no calibration trials.
  std::string text = test::readText(kStudy);
  const std::string calibrated = " emg_assisted_1dof_calibrated\" calibration_trials=\"ss1 ss3\"";
  ASSERT_NE(text.find(calibrated), std::string::npos);
  text.replace(text.find(calibrated), calibrated.size(), "\"");
  text.replace(text.find("\"./ps_emg_map.csv\""), 18, "\"" + std::string(MYOKNEE_SOURCE_DIR) + "/examples/ps_emg_map.csv\"");
  test::writeText(dir / "nocal.xml", text);
  struct Case {
    std::vector<std::string> args;
    std::vector<std::string> pieces;
  };
  const Case cases[] = {
      {{"calibrate", "--study", kStudy, "--root", root, "--subject", "nobody", "--out", out}, {"study.xml", "--subject", "'nobody'"}},
      {{"calibrate", "--study", kStudy, "--root", root, "--subject", "ps"}, {"--study needs --out"}},
      {{"calibrate", "--study", kStudy, "--setup", kStudy, "--subject", "ps", "--out", out}, {"either --setup", "or --study"}},
      {{"calibrate", "--study", kStudy, "--root", root, "--out", out}, {"--study needs --subject"}},
      {{"calibrate", "--study", kStudy, "--root", root, "--subject", "ps", "--variant", "so_1dof", "--out", out},
       {"study.xml", "an emg_assisted or comak variant"}},
      {{"calibrate", "--study", (dir / "nocal.xml").string(), "--root", root, "--subject", "ps", "--variant", "emg_assisted_1dof", "--out", out},
       {"subject ps", "calibration_trials"}},
  };
  for (const auto& c : cases) {
    const auto r = test::runCliVector(dir, c.args);
    EXPECT_EQ(r.exitCode, 2) << r.output;
    for (const auto& p : c.pieces) EXPECT_NE(r.output.find(p), std::string::npos) << "missing '" << p << "' in: " << r.output;
    EXPECT_FALSE(fs::exists(out)) << r.output;
  }
}

}  // namespace
}  // namespace myoknee

namespace myoknee {
namespace {

// The evaluation budget is a budget (issue 29: --max-evaluations 300 ran 11,026 evaluations, a
// whole temperature stage of 5·15·147 and the first, because it was checked between stages only).
TEST(CliCalibrate, MaxEvaluationsIsNeverExceeded) {
  MYOKNEE_REQUIRE_DATA("ceinms/reference-calibration/ceinmsCalibrationSetup.xml");
  const fs::path dir = test::tempDir("cli-calibrate-budget");
  const auto r = test::runCli(dir, {"calibrate", "--setup", test::dataPath("ceinms/reference-calibration/ceinmsCalibrationSetup.xml"), "--out",
                                    (dir / "calibrated.xml").string(), "--max-evaluations", "300"});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string report = test::readText(dir / "calibrated.xml.report.txt");
  EXPECT_NE(report.find("; 300 evaluations, 1 stages, evaluation budget spent;"), std::string::npos) << report.substr(0, 300);
  EXPECT_NE(r.output.find("stage 1: 300 evaluations"), std::string::npos) << r.output;
  const auto bad = test::runCli(dir, {"calibrate", "--setup", test::dataPath("ceinms/reference-calibration/ceinmsCalibrationSetup.xml"), "--out",
                                      (dir / "b.xml").string(), "--max-evaluations", "-5"});
  EXPECT_EQ(bad.exitCode, 2) << bad.output;
  EXPECT_NE(bad.output.find("--max-evaluations: expected a number > 0, got '-5'"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "b.xml"));
}

}  // namespace
}  // namespace myoknee
