// The DM study (examples/dm_study.xml, scripts/dm_study; issue 25 items 4 and 5) on the two trials
// with DM's in vivo force in the shared data: the inputs made as the script makes them (passive
// flexion, couple-knee, COMAK IK of og1 and og3), the example study file read with only og1 and
// og3, both calibrations on og1 + og3 (the 1-DoF one; the loop with the 12-DoF knee on the seed's
// muscle), then the six variants on both trials, scored against eTibia's F_total.
#include "cli_runner.h"
#include "figures.h"
#include "score_rows.h"
#include "shared_data.h"

#include "myoknee/io/study_file.h"
#include "myoknee/io/table.h"
#include "myoknee/study/subject_calibration.h"
#include "myoknee/study/trial_run.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

namespace fs = std::filesystem;
using namespace myoknee;

namespace {

/// The frames of a run's convergence table that did not converge: "time (status, iterations)".
std::string unconvergedFrames(const study::TrialRunResult& r) {
  std::string out;
  for (const auto& [name, t] : r.tables) {
    if (name != "convergence.sto") continue;
    const Eigen::Index c = t.requireColumn("converged"), s = t.requireColumn("status"), it = t.requireColumn("iterations");
    for (Eigen::Index i = 0; i < t.rows(); ++i)
      if (t.data(i, c) == 0)
        out += fmt::format("{}{:.3f} s (status {:.0f}, {:.0f} iterations)", out.empty() ? "" : ", ", t.time[static_cast<size_t>(i)], t.data(i, s),
                           t.data(i, it));
  }
  return out;
}

void printCalibration(const study::SubjectCalibration& c) {
  std::printf("calibration %s: %zu parameters, %zu muscles; objective %.2f -> %.3f; %zu coordinates at a bound\n", c.variant.c_str(),
              c.problem.parameters.size(), c.problem.start.size(), c.result.before.objective, c.result.after.objective,
              c.result.atBounds.size());
  for (const auto& it : c.iterations)
    std::printf("  iteration %d: objective %.2f -> %.3f; change values %.4f (%s), forces %.4f (%s); COMAK %d of %d frames unconverged\n",
                it.iteration, it.objectiveStart, it.objectiveEnd, it.parameterChange, it.parameterChanged.c_str(), it.forceChange,
                it.forceChanged.c_str(), it.comakUnconverged, it.comakFrames);
  for (size_t t = 0; t < c.problem.trials.size(); ++t)
    for (size_t k = 0; k < c.problem.dofs.size(); ++k)
      std::printf("  %s %s moment RMSE %.2f -> %.2f N m\n", c.problem.trials[t].name.c_str(), c.problem.dofs[k].c_str(),
                  c.result.before.rmse[t][static_cast<Eigen::Index>(k)], c.result.after.rmse[t][static_cast<Eigen::Index>(k)]);
  std::string bounds;
  for (const auto& b : c.result.atBounds) bounds += b + "; ";
  std::printf("  at a bound: %s\n", bounds.c_str());
  for (const auto& w : c.warnings) std::printf("  warning: %s\n", w.c_str());
}

// F_total RMSE [BW] and unconverged frames per trial/variant (what the test prints; docs/validation.md,
// "The DM study").
const std::map<std::string, double> kExpectedRmse = {
    {"og1/emg_assisted_comak_12dof_calibrated", 0.416},
    {"og1/emg_assisted_comak_12dof", 0.794},
    {"og1/so_comak_12dof", 0.537},
    {"og1/emg_assisted_1dof_calibrated", 0.575},
    {"og1/emg_assisted_1dof", 1.152},
    {"og1/so_1dof", 0.655},
    {"og3/emg_assisted_comak_12dof_calibrated", 0.420},
    {"og3/emg_assisted_comak_12dof", 0.340},
    {"og3/so_comak_12dof", 0.523},
    {"og3/emg_assisted_1dof_calibrated", 0.757},
    {"og3/emg_assisted_1dof", 0.563},
    {"og3/so_1dof", 0.858},
};
const std::map<std::string, int> kExpectedUnconverged = {
    {"og1/emg_assisted_comak_12dof_calibrated", 2},
    {"og1/emg_assisted_comak_12dof", 0},
    {"og1/so_comak_12dof", 0},
    {"og1/emg_assisted_1dof_calibrated", 0},
    {"og1/emg_assisted_1dof", 0},
    {"og1/so_1dof", 0},
    {"og3/emg_assisted_comak_12dof_calibrated", 0},
    {"og3/emg_assisted_comak_12dof", 0},
    {"og3/so_comak_12dof", 0},
    {"og3/emg_assisted_1dof_calibrated", 0},
    {"og3/emg_assisted_1dof", 0},
    {"og3/so_1dof", 0},
};

TEST(CliDmStudy, FiveModelsCalibratedOnOg1Og3AgainstInVivo) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  MYOKNEE_REQUIRE_DATA("dm/etibia/DM_ngait_og3_etibia.sto");
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/emg_to_muscle_map.csv");
  const fs::path dir = test::tempDir("cli-dm-study");
  const fs::path in = dir / "inputs";
  const std::string dm = test::dataPath("dm/DM.osim"), functions = (in / "pf" / "dm_secondary_coordinate_functions.xml").string();

  // The inputs, as scripts/dm_study makes them (every trial's IK: the study file names them all).
  fs::create_directories(in);
  test::RunResult r = test::runCli(dir, {"passive-flexion", "--model", dm, "--out", (in / "pf").string(), "--start", "0", "--end", "90",
                                         "--step", "10", "--prefix", "dm"});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = test::runCli(dir, {"couple-knee", "--model", dm, "--functions", functions, "--out", (in / "DM_1dof.osim").string(), "--lock", "pf_l_r3",
                         "pf_l_tx", "pf_l_ty", "--reserves", test::dataPath("dm/DM_reserve_actuators.xml"), "--reserves-out",
                         (in / "DM_1dof_reserves.xml").string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  for (const auto& [trial, range] : std::map<std::string, std::pair<const char*, const char*>>{
           {"og1", {"2.30", "3.23"}}, {"og3", {"2.37", "3.40"}}, {"og4", {"2.98", "3.96"}}, {"og5", {"2.08", "3.09"}}, {"og6", {"2.87", "3.86"}}}) {
    r = test::runCli(dir, {"ik", "--model", dm, "--markers", test::dataPath("dm/trials/DM_ngait_" + trial + "_new.trc"), "--zero-is-gap",
                           "--secondary-functions", functions, "--secondary-coupled-coordinate", "/jointset/knee_r/knee_flex_r", "--start",
                           range.first, "--end", range.second, "--out", (in / (trial + "_ik.mot")).string()});
    ASSERT_EQ(r.exitCode, 0) << r.output;
  }
  fs::copy_file(fs::path(MYOKNEE_SOURCE_DIR) / "examples" / "dm_study.xml", dir / "dm_study.xml");
  study::StudySpec s = io::readStudyFile((dir / "dm_study.xml").string(), test::sharedDataDir().string());
  study::SubjectSpec subject = s.subjects.at(0);
  std::vector<study::TrialSpec> trials;
  for (const auto& t : subject.trials)
    if (t.name == "og1" || t.name == "og3") trials.push_back(t);
  subject.trials = trials;
  ASSERT_EQ(subject.trials.size(), 2u);

  // Both calibrations on og1 + og3.
  const study::SubjectCalibration c1 = study::calibrateSubject(subject, s.variant("emg_assisted_1dof_calibrated"), {});
  printCalibration(c1);
  const study::SubjectCalibration c12 = study::calibrateSubject(subject, s.variant("emg_assisted_comak_12dof_calibrated"), {});
  printCalibration(c12);
  MYOKNEE_FIGURE("calibration_1dof_parameters", static_cast<double>(c1.problem.parameters.size()));
  MYOKNEE_FIGURE("calibration_1dof_objective_before", c1.result.before.objective);
  MYOKNEE_FIGURE("calibration_1dof_objective_after", c1.result.after.objective);
  MYOKNEE_FIGURE("calibration_1dof_at_bounds", static_cast<double>(c1.result.atBounds.size()));
  MYOKNEE_FIGURE("calibration_12dof_parameters", static_cast<double>(c12.problem.parameters.size()));
  MYOKNEE_FIGURE("calibration_12dof_iterations", static_cast<double>(c12.iterations.size()));
  MYOKNEE_FIGURE("calibration_12dof_objective_before", c12.iterations.front().objectiveStart);
  MYOKNEE_FIGURE("calibration_12dof_objective_after", c12.result.after.objective);
  MYOKNEE_FIGURE("calibration_12dof_at_bounds", static_cast<double>(c12.result.atBounds.size()));
  EXPECT_EQ(c1.problem.parameters.size(), 237u);
  EXPECT_NEAR(c1.result.before.objective, 565.51, 0.05);
  EXPECT_NEAR(c1.result.after.objective, 84.09, 0.05);
  // The loop meets 5 % at its seventh: values 0.98 %, forces 3.7 % (tibpost_r). Before issue 27's COMAK
  // speed-up (solutions 1e-9 apart) it met it at its sixth and the 1-DoF annealing ended at 83.53: the
  // annealing's path is as sensitive to the last bits of its inputs as docs/validation.md says.
  ASSERT_EQ(c12.iterations.size(), 7u);
  EXPECT_TRUE(c12.converged);
  EXPECT_NEAR(c12.iterations.front().objectiveStart, 403.08, 0.05);
  EXPECT_NEAR(c12.iterations.front().objectiveEnd, 81.53, 0.05);
  EXPECT_NEAR(c12.result.after.objective, 80.560, 0.01);
  EXPECT_NEAR(c12.iterations.back().parameterChange, 0.0098, 0.001);
  EXPECT_NEAR(c12.iterations.back().forceChange, 0.0367, 0.002);

  // The six variants on both trials against F_total.
  std::map<std::string, double> rmse;
  for (const auto& t : subject.trials)
    for (const auto& name : subject.variants) {
      const study::VariantSpec& v = s.variant(name);
      const io::CeinmsSubject* calibrated =
          !v.calibrated ? nullptr : v.solver == study::Solver::Comak ? &c12.calibrated : &c1.calibrated;
      const study::TrialRunResult run = study::runTrialVariant(subject, t, v, calibrated);
      const double e = test::score(run.scores, "contact_force", "total", "whole", "rmse_bw");
      std::printf("%s %s: %s, %d of %d frames unconverged%s%s; F_total RMSE %.3f BW (first peak %.3f, second %.3f)\n", t.name.c_str(),
                  name.c_str(), run.status.c_str(), run.unconverged, run.frames, run.unconverged ? ": " : "", unconvergedFrames(run).c_str(), e,
                  test::score(run.scores, "contact_force", "total", "first_peak", "rmse_bw"),
                  test::score(run.scores, "contact_force", "total", "second_peak", "rmse_bw"));
      rmse[t.name + "/" + name] = e;
      const auto expected = kExpectedRmse.find(t.name + "/" + name);
      ASSERT_NE(expected, kExpectedRmse.end());
      EXPECT_NEAR(e, expected->second, 0.005) << t.name << " " << name;
      EXPECT_EQ(run.unconverged, kExpectedUnconverged.at(t.name + "/" + name)) << t.name << " " << name << ": " << unconvergedFrames(run);
      MYOKNEE_FIGURE(t.name + "_" + name + "_rmse_bw", e);
      MYOKNEE_FIGURE(t.name + "_" + name + "_unconverged", run.unconverged);
    }
}

}  // namespace
