// `myoknee calibrate --study`: the OpenSim route from the command line — its folder of outputs,
// the same parameters from the same inputs and seed, a different seed giving different ones, and
// bad input (exit 2, the file and what was expected, nothing written). `myoknee calibrate --setup`
// (CEINMS's files) run to completion on a reduced budget, its subject read back and executed.
#include "cli_runner.h"
#include "figures.h"
#include "shared_data.h"

#include "myoknee/calibrate/calibration.h"
#include "myoknee/calibrate/ceinms_problem.h"
#include "myoknee/io/ceinms.h"
#include "myoknee/io/ceinms_calibration.h"
#include "myoknee/io/table.h"
#include "myoknee/muscle/ceinms_subject.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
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

// The CEINMS route from the command line, as docs/validation.md tells users to run it, on a reduced
// budget (2 of the 17 temperature stages CEINMS's settings take to converge; the full run is
// scripts/reproduce_ceinms_calibration): the progress, the report, and the calibrated subject
// read back — our objective at it is the one the report gives, and CEINMS's open-loop offline
// execution of it (myoknee emg-assisted --setup) gives the report's moment errors.
TEST(CliCalibrate, CeinmsSetupOnAReducedBudgetWritesASubjectThatLoadsBack) {
  MYOKNEE_REQUIRE_DATA("ceinms/reference-calibration/ceinmsCalibrationSetup.xml");
  const fs::path dir = test::tempDir("cli-calibrate-ceinms");
  const std::string ref = test::dataPath("ceinms/reference-calibration/");
  const std::string subjectFile = (dir / "calibratedSubject.xml").string();
  const long budget = 2 * 15 * 5 * 147;  // two stages of NS·NT·147 evaluations (and the one at the start)
  const auto r = test::runCli(dir, {"calibrate", "--setup", ref + "ceinmsCalibrationSetup.xml", "--out", subjectFile,
                                    "--max-evaluations", std::to_string(budget)});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("stage 2: 22051 evaluations"), std::string::npos) << r.output;
  const std::string report = test::readText(subjectFile + ".report.txt");
  double before = 0, after = 0, seconds = 0;
  long evaluations = 0;
  int stages = 0;
  char ended[64] = {0};
  ASSERT_EQ(std::sscanf(report.substr(report.find("\nobjective ") + 1).c_str(), "objective %lf -> %lf; %ld evaluations, %d stages, %63[^;]; %lf s",
                        &before, &after, &evaluations, &stages, ended, &seconds),
            6)
      << report.substr(0, 400);
  std::printf("calibrate --setup, budget %ld: objective %.6f -> %.6f, %ld evaluations, %d stages, %s, %.2f s\n", budget, before, after,
              evaluations, stages, ended, seconds);
  MYOKNEE_FIGURE("objective_after", after);
  EXPECT_NEAR(before, 2319.82, 0.005);  // the uncalibrated objective (Calibration.UncalibratedObjectiveMatchesCeinms)
  EXPECT_EQ(evaluations, budget + 1);  // the SA's count includes the evaluation at the start
  EXPECT_EQ(std::string(ended), "evaluation budget spent");
  EXPECT_NEAR(after, 371.565, 0.01);  // achieved 371.5648 (CEINMS's fopt after its first stage: 428.665)

  // Read back: the subject written, with the problem built from the setup's files, gives the
  // objective the report gives (the file holds every value to 17 digits).
  const auto setup = io::readCeinmsCalibrationSetup(ref + "ceinmsCalibrationSetup.xml");
  const auto settings = io::readCeinmsCalibrationSettings(setup.calibrationFile);
  std::vector<std::string> warnings;
  const calibrate::CalibrationProblem problem = calibrate::makeCeinmsCalibrationProblem(
      io::readCeinmsSubject(setup.subjectFile), io::readCeinmsExcitationMap(setup.excitationGeneratorFile), settings.steps.front(),
      settings.trialFiles, warnings);
  const io::CeinmsSubject written = io::readCeinmsSubject(subjectFile);
  ASSERT_EQ(written.mtus.size(), 34u);
  std::vector<calibrate::CalibratedMtu> mtus = problem.start;
  for (auto& m : mtus)
    for (const auto& spec : written.mtus)
      if (spec.name == m.name) m.p = muscle::ceinmsMtuParameters(written, spec);
  calibrate::CalibrationObjective objective(problem);
  const calibrate::CalibrationTerms terms = objective.evaluate(mtus);
  std::printf("our objective at the written subject %.6f\n", terms.objective);
  EXPECT_NEAR(terms.objective, after, 5e-7);  // the report's 6 decimals

  // CEINMS's open-loop offline execution of the written subject on Running1 (a copy of CEINMS's own
  // setup naming it): its torques' RMS error against the ID torques is the report's "after" column.
  std::string exec = test::readText(ref + "setup_cal__Running1__OLoffline.xml");
  exec.replace(exec.find(">calibratedSubject.xml<") + 1, 21, subjectFile);
  for (const std::string f : {"inputData__Running1_.xml", "execution_OLoffline.xml", "excitationGenerator.xml"})
    exec.replace(exec.find(">" + f + "<") + 1, f.size(), ref + f);
  test::writeText(dir / "setup_exec.xml", exec);
  const auto e = test::runCli(dir, {"emg-assisted", "--setup", (dir / "setup_exec.xml").string(), "--out", (dir / "exec").string()});
  ASSERT_EQ(e.exitCode, 0) << e.output;
  const io::Table torques = io::readSto((dir / "exec" / "Torques.sto").string());
  const io::Table id = io::readCeinmsTable(ref + "data/_Running1_/externalTorques.sto");
  ASSERT_EQ(torques.rows(), 78);
  int compared = 0;
  for (const std::string dof : {"R_hip_aa", "R_hip_fe", "R_knee_fe", "R_ankle_fe"}) {
    double sse = 0;
    for (Eigen::Index f = 0; f < torques.rows(); ++f) {
      Eigen::Index row = 0;
      while (row < id.rows() && std::abs(id.time[static_cast<std::size_t>(row)] - torques.time[static_cast<std::size_t>(f)]) > 1e-6) ++row;
      ASSERT_LT(row, id.rows()) << "no ID row at t = " << torques.time[static_cast<std::size_t>(f)];
      sse += std::pow(torques.data(f, torques.requireColumn(dof)) - id.data(row, id.requireColumn(dof + "_moment")), 2);
    }
    const double rmse = std::sqrt(sse / static_cast<double>(torques.rows()));
    const std::string line = "inputData__Running1_\t" + dof + "\t";
    const auto at = report.find(line);
    ASSERT_NE(at, std::string::npos) << line;
    double rb = 0, ra = 0;
    ASSERT_EQ(std::sscanf(report.c_str() + at + line.size(), "%lf\t%lf", &rb, &ra), 2);
    std::printf("Running1 %s: open-loop offline execution of the written subject RMSE %.4f N m, the report's %.4f\n", dof.c_str(), rmse, ra);
    EXPECT_NEAR(rmse, ra, 1e-4) << dof;  // the report's 4 decimals
    ++compared;
  }
  EXPECT_EQ(compared, 4);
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
