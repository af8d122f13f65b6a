// Calibration on an OpenSim model (study/subject_calibration.h, calibrate/model_problem.h): the knee
// contact map against the joint reaction, and ps (GC5, 1-DoF knee) calibrated on ss1 + ss3, then
// the calibrated EMG-assisted solution scored against eTibia beside the uncalibrated one and SO.
#include "figures.h"
#include "score_rows.h"
#include "shared_data.h"

#include "myoknee/io/osim.h"
#include "myoknee/io/study_file.h"
#include "myoknee/mechanics/joint_reaction.h"
#include "myoknee/mechanics/knee_compartments.h"
#include "myoknee/model/model.h"
#include "myoknee/study/subject_calibration.h"
#include "myoknee/study/trial_run.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

namespace myoknee {
namespace {

namespace fs = std::filesystem;

study::StudySpec exampleStudy() {
  return io::readStudyFile(std::string(MYOKNEE_SOURCE_DIR) + "/examples/study.xml", test::sharedDataDir().string());
}

using test::score;

// The map F = offset + G·T is the joint reaction's Winby split at any tensions T (it is exact, not
// a linearisation): random tensions per frame against runJointReactionTrial + kneeContactTable.
TEST(KneeCompartmentMap, PsSs1EqualsTheJointReactionSplitAtRandomTensions) {
  MYOKNEE_REQUIRE_DATA("ps/grf/PS_ngait_og_ss1_kinetics.mot");
  const study::StudySpec s = exampleStudy();
  const study::SubjectSpec& ps = s.subjects.at(0);
  const study::TrialSpec& ss1 = ps.trials.at(0);
  const auto model = model::compile(io::readOsim(ps.model), model::CompileOptions::withoutContact());
  std::vector<std::string> warnings;
  const auto loads = study::trialLoads(ss1, *model, warnings);
  const io::Table q = io::readSto(ss1.coordinates);
  mechanics::TrialSettings ts;
  ts.inverseDynamics = ts.musclePaths = false;
  const mechanics::Trial trial = mechanics::prepareTrial(*model, q, loads.get(), nullptr, ts);
  const mechanics::KneeCompartmentMap map = mechanics::calcKneeCompartmentMap(*model, trial, ps.kneeJoint, {});

  std::vector<std::string> names;
  for (const auto& m : model->muscles()) names.push_back(m.name);
  io::Table forces = io::makeTable("random tensions", names, trial.time);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 800);
  for (Eigen::Index f = 0; f < forces.rows(); ++f)
    for (Eigen::Index j = 0; j < forces.data.cols(); ++j) forces.data(f, j) = u(rng);
  mechanics::JointReactionTrialSettings js;
  js.joints = {ps.kneeJoint};
  const auto r = mechanics::runJointReactionTrial(*model, q, loads.get(), forces, js);
  const io::Table k = mechanics::kneeContactTable(*model, r, {}, ps.bodyWeight);
  const int med = k.requireColumn(ps.kneeJoint + "_F_medial"), lat = k.requireColumn(ps.kneeJoint + "_F_lateral");
  double worst = 0, largest = 0;
  for (Eigen::Index f = 0; f < forces.rows(); ++f) {
    const Eigen::VectorXd T = forces.data.row(f).transpose();
    worst = std::max({worst, std::abs(map.medialOffset[f] + map.medialGain.row(f).dot(T) - k.data(f, med)),
                      std::abs(map.lateralOffset[f] + map.lateralGain.row(f).dot(T) - k.data(f, lat))});
    largest = std::max({largest, std::abs(k.data(f, med)), std::abs(k.data(f, lat))});
  }
  std::printf("ps ss1, %ld frames, %ld muscles at random tensions 0–800 N: compartment forces up to %.0f N, map error %.2e N\n",
              static_cast<long>(forces.rows()), static_cast<long>(forces.data.cols()), largest, worst);
  MYOKNEE_FIGURE("map_error_N", worst);
  EXPECT_LT(worst, 1e-9);  // N: round-off (1e-11 achieved) of forces up to 5 kN
}

// ps calibrated on ss1 + ss3 (the seed's objective with φ = ϕ = 0.05 /N), then each trial's
// calibrated EMG-assisted contact force against eTibia, beside the uncalibrated EMG-assisted and SO.
TEST(SubjectCalibration, PsOnSs1Ss3ThenCalibratedEmgAssistedAgainstEtibia) {
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss3_etibia.sto");
  const study::StudySpec s = exampleStudy();
  const study::SubjectSpec& ps = s.subjects.at(0);
  const study::VariantSpec& cal = s.variant("emg_assisted_1dof_calibrated");
  const study::SubjectCalibration c = study::calibrateSubject(ps, cal, {});
  const auto& r = c.result;
  std::printf("calibration: %zu parameters, %zu muscles; objective %.1f -> %.3f in %ld evaluations (%.1f s)\n", c.problem.parameters.size(),
              c.problem.start.size(), r.before.objective, r.after.objective, r.sa.evaluations, r.seconds);
  MYOKNEE_FIGURE("objective_before", r.before.objective);
  MYOKNEE_FIGURE("objective_after", r.after.objective);
  MYOKNEE_FIGURE("parameters", static_cast<double>(c.problem.parameters.size()));
  MYOKNEE_FIGURE("at_bounds", static_cast<double>(r.atBounds.size()));
  EXPECT_EQ(c.problem.parameters.size(), 210u);
  EXPECT_NEAR(r.after.objective, 299.43, 0.5);
  EXPECT_NEAR(r.before.objective, 10946.4, 0.5);
  for (size_t t = 0; t < c.problem.trials.size(); ++t) {
    const std::string& n = c.problem.trials[t].name;
    for (size_t k = 0; k < c.problem.dofs.size(); ++k) {
      std::printf("  %s %s moment RMSE %.2f -> %.2f N m\n", n.c_str(), c.problem.dofs[k].c_str(), r.before.rmse[t][static_cast<Eigen::Index>(k)],
                  r.after.rmse[t][static_cast<Eigen::Index>(k)]);
      MYOKNEE_FIGURE(n + "_" + c.problem.dofs[k] + "_rmse_after", r.after.rmse[t][static_cast<Eigen::Index>(k)]);
      EXPECT_LT(r.after.rmse[t][static_cast<Eigen::Index>(k)], 0.3 * r.before.rmse[t][static_cast<Eigen::Index>(k)]);
    }
    std::printf("  %s open-loop peaks medial %.0f -> %.0f N, lateral %.0f -> %.0f N\n", n.c_str(), r.before.peakMedial[t], r.after.peakMedial[t],
                r.before.peakLateral[t], r.after.peakLateral[t]);
    MYOKNEE_FIGURE(n + "_peak_medial_after", r.after.peakMedial[t]);
    MYOKNEE_FIGURE(n + "_peak_lateral_after", r.after.peakLateral[t]);
  }

  // Written and read back: the CEINMS subject (what the EMG-assisted runs take) and the .osim.
  const fs::path dir = test::tempDir("subject-calibration-ps");
  study::writeSubjectCalibration(c, ps, (dir / "calibration").string());
  const std::vector<io::CeinmsMtuSpec> back = study::readSubjectCalibration((dir / "calibration").string());
  ASSERT_EQ(back.size(), c.calibrated.mtus.size());
  const model::ModelSpec osim = io::readOsim((dir / "calibration" / "calibrated.osim").string());
  int checked = 0;
  for (const auto& m : back) {
    const auto& mine = *std::find_if(c.calibrated.mtus.begin(), c.calibrated.mtus.end(), [&](const auto& x) { return x.name == m.name; });
    EXPECT_EQ(m.strengthCoefficient, mine.strengthCoefficient) << m.name;  // %.17g round trip
    EXPECT_EQ(m.c1, mine.c1) << m.name;
    for (const auto& om : osim.muscles)
      if (om.name == m.name) {
        EXPECT_DOUBLE_EQ(om.parameters.maxIsometricForce, m.maxIsometricForce * m.strengthCoefficient) << m.name;
        EXPECT_DOUBLE_EQ(om.parameters.optimalFibreLength, m.optimalFibreLength) << m.name;
        EXPECT_DOUBLE_EQ(om.parameters.tendonSlackLength, m.tendonSlackLength) << m.name;
        ++checked;
      }
  }
  EXPECT_EQ(checked, static_cast<int>(back.size()));

  // Scores on the calibration trials; SO and uncalibrated EMG-assisted beside (validation.md).
  const double expected[2][3] = {{0.339, 0.340, 0.431}, {0.366, 0.368, 0.324}};  // calibrated: total, medial, lateral [BW]
  const char* items[3] = {"total", "medial", "lateral"};
  for (int t = 0; t < 2; ++t) {
    const study::TrialSpec& trial = ps.trials.at(static_cast<size_t>(t));
    const auto calibrated = study::runTrialVariant(ps, trial, cal, &c.calibrated.mtus);
    const auto uncalibrated = study::runTrialVariant(ps, trial, s.variant("emg_assisted_1dof"));
    const auto so = study::runTrialVariant(ps, trial, s.variant("so_1dof"));
    EXPECT_EQ(calibrated.unconverged, 0);
    for (int k = 0; k < 3; ++k) {
      const double bw = score(calibrated.scores, "contact_force", items[k], "whole", "rmse_bw");
      const double r2 = score(calibrated.scores, "contact_force", items[k], "whole", "r2");
      const double un = score(uncalibrated.scores, "contact_force", items[k], "whole", "rmse_bw");
      const double sb = score(so.scores, "contact_force", items[k], "whole", "rmse_bw");
      std::printf("%s %s contact RMSE: calibrated EMG-assisted %.3f BW (R² %.3f; peaks %.0f / %.0f N, measured %.0f / %.0f), uncalibrated %.3f, SO %.3f\n",
                  trial.name.c_str(), items[k], bw, r2, score(calibrated.scores, "contact_force", items[k], "first_peak", "peak_estimate"),
                  score(calibrated.scores, "contact_force", items[k], "second_peak", "peak_estimate"),
                  score(calibrated.scores, "contact_force", items[k], "first_peak", "peak_reference"),
                  score(calibrated.scores, "contact_force", items[k], "second_peak", "peak_reference"), un, sb);
      MYOKNEE_FIGURE(trial.name + "_" + items[k] + "_rmse_bw", bw);
      MYOKNEE_FIGURE(trial.name + "_" + items[k] + "_r2", r2);
      MYOKNEE_FIGURE(trial.name + "_" + items[k] + "_uncalibrated_rmse_bw", un);
      EXPECT_NEAR(bw, expected[t][k], 0.003) << trial.name << " " << items[k];
      EXPECT_LT(bw, 0.35 * un);  // 0.12–0.31 of the uncalibrated RMSE
    }
    for (const char* dof : {"hip_flexion_l", "knee_angle_l", "ankle_angle_l"}) {
      const double m = score(calibrated.scores, "moment", dof, "whole", "rmse");
      std::printf("%s %s moment RMSE: calibrated %.2f N m, uncalibrated %.2f\n", trial.name.c_str(), dof, m,
                  score(uncalibrated.scores, "moment", dof, "whole", "rmse"));
      MYOKNEE_FIGURE(trial.name + "_" + dof + "_moment_rmse", m);
    }
  }
  // The trials outside the calibration (ss8, ss9, ss11; no eTibia) run end to end on the calibrated
  // muscles; a frame that does not converge is counted, not hidden.
  for (size_t t = 2; t < ps.trials.size(); ++t) {
    const auto o = study::runTrialVariant(ps, ps.trials[t], cal, &c.calibrated.mtus);
    std::printf("%s calibrated EMG-assisted: %s, %d frames, %d unconverged; knee moment RMSE %.2f N m\n", ps.trials[t].name.c_str(),
                o.status.c_str(), o.frames, o.unconverged, score(o.scores, "moment", "knee_angle_l", "whole", "rmse"));
    MYOKNEE_FIGURE(ps.trials[t].name + "_unconverged", o.unconverged);
    EXPECT_GT(o.frames, 100);
    EXPECT_NE(o.status, "failed") << o.message;
    EXPECT_LE(o.unconverged, 2);
  }
}

}  // namespace
}  // namespace myoknee
