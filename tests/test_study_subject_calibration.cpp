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
#include "myoknee/study/trial_inputs.h"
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
  const auto loads = study::trialLoads(ss1, study::readTrialFiles(ps, ss1, false), *model, warnings);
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
  EXPECT_NEAR(r.after.objective, 290.04, 0.5);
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
  const std::vector<io::CeinmsMtuSpec> back = study::readSubjectCalibration((dir / "calibration").string()).mtus;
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
  const double expected[2][3] = {{0.283, 0.312, 0.331}, {0.250, 0.321, 0.331}};  // calibrated: total, medial, lateral [BW]
  const int expectedUnconverged[2] = {0, 0};  // frames of 132 / 130 (1 and 3 line searches failed with the dense QP)
  const char* items[3] = {"total", "medial", "lateral"};
  for (int t = 0; t < 2; ++t) {
    const study::TrialSpec& trial = ps.trials.at(static_cast<size_t>(t));
    const auto calibrated = study::runTrialVariant(ps, trial, cal, &c.calibrated);
    const auto uncalibrated = study::runTrialVariant(ps, trial, s.variant("emg_assisted_1dof"));
    const auto so = study::runTrialVariant(ps, trial, s.variant("so_1dof"));
    EXPECT_EQ(calibrated.unconverged, expectedUnconverged[t]);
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
      MYOKNEE_FIGURE(trial.name + "_" + items[k] + "_so_rmse_bw", sb);
      EXPECT_NEAR(bw, expected[t][k], 0.003) << trial.name << " " << items[k];
      EXPECT_LT(bw, 0.35 * un);  // 0.12–0.31 of the uncalibrated RMSE
      // "Beats SO" (validation.md), with this calibration's seed 1: the total knee contact force of
      // both trials (ss1 0.283 against SO's 0.309 BW, ss3 0.250 against 0.485); not every
      // compartment (ss1 medial and ss3 lateral lose), nor every seed (4 and 5 lose).
      if (k == 0) EXPECT_LT(bw, sb) << trial.name << ": the calibrated EMG-assisted total contact-force RMSE is not below SO's";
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
    const auto o = study::runTrialVariant(ps, ps.trials[t], cal, &c.calibrated);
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

namespace myoknee {
namespace {

/// Peak of a column of a run's table [N].
double peakOf(const study::TrialRunResult& r, const std::string& table, const std::string& column) {
  for (const auto& [name, t] : r.tables)
    if (name == table) return t.data.col(t.requireColumn(column)).cwiseAbs().maxCoeff();
  ADD_FAILURE() << "no table " << table;
  return std::nan("");
}

/// Mean over the EMG-mapped muscles of an excitation score.
double meanExcitationScore(const study::TrialRunResult& r, const std::string& metric) {
  double sum = 0;
  int n = 0;
  for (const auto& row : r.scores)
    if (row.quantity == "excitation" && row.window == "whole" && row.metric == metric && std::isfinite(row.value)) sum += row.value, ++n;
  return n ? sum / n : std::nan("");
}

// dm-bouncy (P1_lenhart2015, 12-DoF knee): the calibration iterated with COMAK's secondary
// kinematics (the seed's Fig. 1), then the calibrated EMG-assisted COMAK beside the uncalibrated one.
TEST(SubjectCalibration, DmBouncyLoopWithThe12DofKneeThenCalibratedEmgAssistedComak) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_emg.sto");
  const study::StudySpec s = exampleStudy();
  const study::SubjectSpec& dm = s.subjects.at(1);
  const study::VariantSpec& cal = s.variant("emg_assisted_comak_12dof_calibrated");
  const study::SubjectCalibration c = study::calibrateSubject(dm, cal, {});
  std::printf("calibration loop: %zu iterations, %s; %zu parameters, %zu muscles\n", c.iterations.size(),
              c.converged ? "converged" : "NOT converged", c.problem.parameters.size(), c.problem.start.size());
  for (const auto& it : c.iterations) {
    std::printf("  iteration %d: objective %.1f -> %.3f (%ld evaluations); change from the previous: values %.4f (%s), forces %.4f (%s); "
                "COMAK %d of %d frames unconverged\n",
                it.iteration, it.objectiveStart, it.objectiveEnd, it.evaluations, it.parameterChange, it.parameterChanged.c_str(),
                it.forceChange, it.forceChanged.c_str(), it.comakUnconverged, it.comakFrames);
    MYOKNEE_FIGURE("iteration" + std::to_string(it.iteration) + "_objective_after", it.objectiveEnd);
    if (it.iteration > 1) {
      MYOKNEE_FIGURE("iteration" + std::to_string(it.iteration) + "_parameter_change", it.parameterChange);
      MYOKNEE_FIGURE("iteration" + std::to_string(it.iteration) + "_force_change", it.forceChange);
    }
  }
  MYOKNEE_FIGURE("iterations", static_cast<double>(c.iterations.size()));
  for (size_t k = 0; k < c.problem.dofs.size(); ++k)
    std::printf("  %s moment RMSE %.2f -> %.2f N m\n", c.problem.dofs[k].c_str(), c.result.before.rmse[0][static_cast<Eigen::Index>(k)],
                c.result.after.rmse[0][static_cast<Eigen::Index>(k)]);
  // With the proximal term (weight 0.1 of the previous objective) the loop meets the seed's 5 % at
  // its sixth iteration: values 2.2 %, forces 3.8 %. (Before issue 27's COMAK speed-up, whose
  // solutions differ from the old ones by about 1e-9, it met it at its fifth, values 2.9 %, forces
  // 3.5 %, the first annealing ending at 121.72 against 119.71 now; with the dense QP in the hybrid
  // synthesis, in place of the dual solver, it stopped NOT converged at its limit of 8, a force
  // changing by 5.1 %: the loop's path is as sensitive to the last bits as the annealing inside it.)
  ASSERT_EQ(c.iterations.size(), 6u);
  EXPECT_TRUE(c.converged);
  EXPECT_EQ(c.report.find("NOT converged"), std::string::npos);
  EXPECT_NEAR(c.iterations[0].objectiveStart, 1057.2, 0.5);
  EXPECT_NEAR(c.iterations[0].objectiveEnd, 119.71, 0.5);
  EXPECT_NEAR(c.iterations[5].objectiveEnd, 127.39, 0.5);
  EXPECT_NEAR(c.iterations[1].parameterChange, 0.0439, 0.005);
  EXPECT_NEAR(c.iterations[5].parameterChange, 0.0220, 0.002);
  EXPECT_NEAR(c.iterations[5].forceChange, 0.0375, 0.003);
  const int comakUnconverged[6] = {3, 3, 4, 3, 2, 3};
  for (const auto& it : c.iterations)
    EXPECT_EQ(it.comakUnconverged, comakUnconverged[it.iteration - 1]) << "iteration " << it.iteration;
  EXPECT_NEAR(c.result.after.rmse[0][3], 3.56, 0.05);  // knee_flex_r [N m], from 18.0
  EXPECT_NEAR(c.result.after.rmse[0][4], 7.69, 0.05);  // ankle_flex_r, from 61.9

  // The calibrated run beside the uncalibrated EMG-assisted COMAK of the same settings (activation
  // dynamics, rigid tendon) and the study's uncalibrated one (a·F0, no activation dynamics).
  const study::TrialSpec& trial = dm.trials.at(0);
  study::VariantSpec same = cal;
  same.name = "emg_assisted_comak_12dof_same_settings_uncalibrated";
  same.calibrated = false;
  const auto calibrated = study::runTrialVariant(dm, trial, cal, &c.calibrated);
  const auto uncalibratedSame = study::runTrialVariant(dm, trial, same);
  const auto uncalibrated = study::runTrialVariant(dm, trial, s.variant("emg_assisted_comak_12dof"));
  EXPECT_EQ(calibrated.unconverged, 3);  // COMAK's frames (listed in its convergence table)
  EXPECT_NEAR(meanExcitationScore(calibrated, "rmse"), 0.0876, 0.003);
  EXPECT_NEAR(peakOf(calibrated, "contact_force_solution.sto", "medial"), 1481, 5);
  // 1135 N before issue 27's COMAK speed-up: another annealing path (1e-9 apart in its inputs) ends at
  // calibrated muscles that move the lateral peak by 240 N (docs/validation.md says so).
  EXPECT_NEAR(peakOf(calibrated, "contact_force_solution.sto", "lateral"), 894, 5);
  for (const auto* r : {&calibrated, &uncalibratedSame, &uncalibrated}) {
    const double med = peakOf(*r, "contact_force_solution.sto", "medial"), lat = peakOf(*r, "contact_force_solution.sto", "lateral");
    std::printf("%s: %d of %d frames unconverged; EMG RMSE %.3f, R² %.3f (mean over mapped muscles); peak medial %.0f N, lateral %.0f N\n",
                r->variant.c_str(), r->unconverged, r->frames, meanExcitationScore(*r, "rmse"), meanExcitationScore(*r, "r2"), med, lat);
    MYOKNEE_FIGURE(r->variant + "_emg_rmse", meanExcitationScore(*r, "rmse"));
    MYOKNEE_FIGURE(r->variant + "_peak_medial_N", med);
    MYOKNEE_FIGURE(r->variant + "_peak_lateral_N", lat);
    MYOKNEE_FIGURE(r->variant + "_unconverged", r->unconverged);
  }
}

}  // namespace
}  // namespace myoknee

namespace myoknee {
namespace {

// A calibration trial without EMG (no emg file, no c3d) is named in a clear error before any work.
TEST(SubjectCalibration, CalibrationTrialWithoutEmgIsAClearError) {
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss1_etibia.sto");
  const study::StudySpec s = exampleStudy();
  study::SubjectSpec ps = s.subjects.at(0);
  for (auto& t : ps.trials)
    if (t.name == "ss3") t.emg.clear(), t.c3d.clear();
  test::expectInputError([&] { study::calibrateSubject(ps, s.variant("emg_assisted_1dof_calibrated"), {}); },
                         {"subject ps", "calibration trial ss3 has no EMG"});
}

}  // namespace
}  // namespace myoknee
