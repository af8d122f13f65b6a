// A study's EMG-assisted COMAK run (examples/study.xml, dm-bouncy, variant emg_assisted_comak_12dof)
// checked against invariants that do not come from the solver's own earlier output:
//  - the equations of motion: from the run's written tables alone (solution kinematics, the
//    optimised actuators' activations) the residual of every primary and secondary coordinate is
//    recomputed with mechanics/equilibrium_residual (ligaments, contact, springs, gravity, external
//    loads, the muscles' tensions a·F0 and the reserves' o·c, minus M q̈ + C), and its acceleration
//    error M_ff⁻¹R lies below COMAK's tolerance (1 rad/s² or m/s²) on every converged frame;
//  - the EMG: its activations track the EMG more closely than plain COMAK's (comak_12dof, the same
//    subject and trial) do;
//  - the bounds: activations in [0.01, 1], reserve controls within ±1000 and their own ranges.
#include "cli_runner.h"
#include "figures.h"
#include "score_rows.h"
#include "shared_data.h"

#include "myoknee/error.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/study_file.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/equilibrium_residual.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/model/model.h"
#include "myoknee/model/tree_dynamics.h"
#include "myoknee/solve/comak.h"
#include "myoknee/study/trial_inputs.h"
#include "myoknee/study/trial_run.h"
#include "myoknee/units.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace myoknee {
namespace {

const io::Table& tableOf(const study::TrialRunResult& r, const std::string& name) {
  for (const auto& [file, t] : r.tables)
    if (file == name) return t;
  throw std::runtime_error("no table " + name + " in the run of " + r.variant);
}

/// The EMG at the frames: the subject's per-muscle excitations linearly interpolated at t − delay.
double emgAt(const io::Table& emg, int column, double t) {
  const auto it = std::lower_bound(emg.time.begin(), emg.time.end(), t);
  if (it == emg.time.begin()) return emg.data(0, column);
  if (it == emg.time.end()) return emg.data(emg.rows() - 1, column);
  const auto i = static_cast<Eigen::Index>(it - emg.time.begin());
  const double t0 = emg.time[static_cast<size_t>(i - 1)], t1 = emg.time[static_cast<size_t>(i)];
  const double w = t1 > t0 ? (t - t0) / (t1 - t0) : 0;
  return (1 - w) * emg.data(i - 1, column) + w * emg.data(i, column);
}

/// Mean over the muscles with EMG of the RMS difference between a run's activations and the EMG.
double meanEmgRmse(const io::Table& activations, const io::Table& emg, double delay, int& muscles) {
  double sum = 0;
  muscles = 0;
  for (size_t c = 0; c < emg.labels.size(); ++c) {
    const int a = activations.column(emg.labels[c]);
    if (a < 0) continue;
    double sse = 0;
    for (Eigen::Index f = 0; f < activations.rows(); ++f)
      sse += std::pow(activations.data(f, a) - emgAt(emg, static_cast<int>(c), activations.time[static_cast<size_t>(f)] - delay), 2);
    sum += std::sqrt(sse / static_cast<double>(activations.rows()));
    ++muscles;
  }
  return muscles ? sum / muscles : std::nan("");
}

TEST(StudyComak, EmgAssistedComakOnDmBouncyMeetsTheEquationsOfMotionTracksTheEmgAndKeepsItsBounds) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_emg.sto");
  const study::StudySpec spec = io::readStudyFile(std::string(MYOKNEE_SOURCE_DIR) + "/examples/study.xml", test::sharedDataDir().string());
  const study::SubjectSpec& dm = spec.subjects.at(1);
  const study::TrialSpec& trial = dm.trials.at(0);
  const study::VariantSpec& variant = spec.variant("emg_assisted_comak_12dof");
  ASSERT_GT(variant.emgWeight, 0);
  const study::TrialRunResult run = study::runTrialVariant(dm, trial, variant);
  const study::TrialRunResult plain = study::runTrialVariant(dm, trial, spec.variant("comak_12dof"));
  std::printf("%s: %s, %d frames, %d unconverged; %s: %s, %d unconverged\n", run.variant.c_str(), run.status.c_str(), run.frames,
              run.unconverged, plain.variant.c_str(), plain.status.c_str(), plain.unconverged);
  ASSERT_NE(run.status, "failed") << run.message;
  ASSERT_NE(plain.status, "failed") << plain.message;

  // The model as the subject gives it (reserves added), and the trial's motion of the coordinates
  // COMAK does not solve (speeds and accelerations of its splines).
  model::ModelSpec ms = io::readOsim(dm.model);
  io::readActuatorForceSet(dm.reserves, ms);
  const auto model = model::compile(ms);
  const io::Table ik = io::readSto(trial.coordinates);
  std::vector<std::string> warnings;
  const study::TrialFiles files = study::readTrialFiles(dm, trial, true);
  const auto loads = study::trialLoads(trial, files, *model, warnings);
  mechanics::TrialSettings ts;
  ts.lowpassCutoff = variant.lowpass;
  for (double t = trial.start; t <= trial.end + 1e-9; t += variant.comakStep) ts.times.push_back(std::min(t, trial.end));
  ts.inverseDynamics = ts.musclePaths = false;
  const mechanics::Trial motion = mechanics::prepareTrial(*model, ik, loads.get(), nullptr, ts);

  const io::Table& kin = tableOf(run, "solution_kinematics.sto");
  const io::Table& act = tableOf(run, "solution_activations.sto");
  const io::Table& force = tableOf(run, "solution_forces.sto");
  const io::Table& conv = tableOf(run, "convergence.sto");
  ASSERT_EQ(kin.rows(), motion.frames());
  ASSERT_EQ(act.rows(), motion.frames());

  // Rows: the primary coordinates, then the secondary ones (COMAK's defaults for a 12-DoF knee).
  const std::vector<std::string> primaryNames{"hip_flex_r", "hip_add_r", "hip_rot_r", "knee_flex_r", "ankle_flex_r"};
  const std::vector<std::string> secondaryNames = solve::comakDefaultSecondary(*model);
  ASSERT_EQ(secondaryNames.size(), 11u);
  const auto primary = mechanics::coordinatesByName(*model, primaryNames, "test");
  const auto secondary = mechanics::coordinatesByName(*model, secondaryNames, "test");
  std::vector<model::CoordinateId> rows = primary;
  rows.insert(rows.end(), secondary.begin(), secondary.end());
  std::vector<int> rowU;
  for (model::CoordinateId c : rows) rowU.push_back(static_cast<int>(model->coordinate(c).q));

  // The coordinates of the run, SI; the trial's own wherever COMAK does not solve.
  const auto si = [&](model::CoordinateId c) {
    return model->coordinate(c).motionType == model::MotionType::Rotational && kin.inDegrees ? kDegToRad : 1.0;
  };
  Eigen::MatrixXd q(kin.rows(), model->numCoordinates());
  double worstPrescribed = 0;
  for (int c = 0; c < model->numCoordinates(); ++c) {
    const model::CoordinateId id{c};
    const int col = kin.requireColumn(model->coordinate(id).name);
    q.col(c) = kin.data.col(col) * si(id);
    if (std::find(secondary.begin(), secondary.end(), id) == secondary.end())
      worstPrescribed = std::max(worstPrescribed, (q.col(c) - motion.q.col(c)).cwiseAbs().maxCoeff());
  }
  std::printf("coordinates not solved: largest difference from the trial's %.3g\n", worstPrescribed);
  EXPECT_LT(worstPrescribed, 1e-9);  // the same trial (the written table's degrees round trip)

  // Tensions from the activations (F = a·F0, the variant's max_isometric muscle force) and the reserves' o·c.
  mechanics::EquilibriumLoads el;
  el.tension = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model->muscles().size()));
  std::vector<std::pair<int, int>> reserveColumn;  // (actuator, column in act)
  int muscleColumns = 0;
  double worstForceTable = 0;
  for (size_t m = 0; m < model->muscles().size(); ++m) {
    const int c = act.column(model->muscles()[m].name);
    if (c < 0) continue;
    ++muscleColumns;
    for (Eigen::Index f = 0; f < act.rows(); ++f)
      worstForceTable = std::max(worstForceTable, std::abs(act.data(f, c) * model->muscles()[m].parameters.maxIsometricForce -
                                                           force.data(f, force.requireColumn(model->muscles()[m].name))));
  }
  for (size_t k = 0; k < model->actuators().size(); ++k) {
    const int c = act.column(model->actuators()[k].name);
    if (c >= 0) reserveColumn.emplace_back(static_cast<int>(k), c);
  }
  EXPECT_EQ(muscleColumns + static_cast<int>(reserveColumn.size()), static_cast<int>(act.labels.size()));
  EXPECT_GT(reserveColumn.size(), 0u);
  EXPECT_LT(worstForceTable, 1e-6);  // the forces table is a·F0

  mechanics::ResidualOptions options;
  options.temporalCoherence = false;
  mechanics::ResidualWorkspace ws(*model, secondary, rows);
  model::Data data(*model);
  Eigen::VectorXd R(static_cast<Eigen::Index>(rows.size()));
  Eigen::MatrixXd M(R.size(), R.size());
  double worst = 0;
  int checked = 0, above = 0;
  // Frame f (≥ 1) as the run solved it: the run's coordinates, the trial's speeds and
  // accelerations but the secondary speeds from the difference with the frame before (their
  // accelerations 0), the positions' kinematics and the external loads at the frame.
  const auto setFrame = [&](Eigen::Index f) {
    const double dt = motion.time[static_cast<size_t>(f)] - motion.time[static_cast<size_t>(f - 1)];
    data.q = q.row(f).transpose();
    data.qdot = motion.qdot.row(f).transpose();
    data.qddot = motion.qddot.row(f).transpose();
    for (model::CoordinateId c : secondary) {
      data.qdot[c.value] = (q(f, c.value) - q(f - 1, c.value)) / dt;
      data.qddot[c.value] = 0;
    }
    el.external.clear();
    mechanics::calcPositionKinematics(*model, data);
    if (loads) loads->calcLoads(*model, data, motion.time[static_cast<size_t>(f)], el.external);
  };

  const int statusColumn = conv.requireColumn("status");
  // Frame 0 is left out: its secondary speeds are taken from the settle before it, which the run
  // does not write. Every later frame's speed is its difference from the frame before.
  for (Eigen::Index f = 1; f < kin.rows(); ++f) {
    if (conv.data(f, statusColumn) != 0) continue;  // counted as unconverged by the run, not hidden
    setFrame(f);
    for (size_t m = 0; m < model->muscles().size(); ++m) {
      const int c = act.column(model->muscles()[m].name);
      el.tension[static_cast<Eigen::Index>(m)] = c < 0 ? 0.0 : act.data(f, c) * model->muscles()[m].parameters.maxIsometricForce;
    }
    mechanics::calcEquilibriumResidual(*model, data, el, options, ws, R);
    for (const auto& [k, c] : reserveColumn) {
      const auto row = std::find(rows.begin(), rows.end(), model->actuators()[static_cast<size_t>(k)].coordinate) - rows.begin();
      ASSERT_LT(row, static_cast<long>(rows.size()));
      R[row] += model->actuators()[static_cast<size_t>(k)].optimalForce * act.data(f, c);
    }
    model::calcMassMatrixBlock(model->matter(), data.state, rowU, data.tree, M);
    const Eigen::VectorXd udot = M.partialPivLu().solve(R);
    const double e = udot.cwiseAbs().maxCoeff();
    worst = std::max(worst, e);
    above += e >= 1.0;
    ++checked;
  }
  std::printf("equations of motion recomputed from the written solution on %d converged frames: largest ü error %.3g; %d at or above "
              "the tolerance 1\n", checked, worst, above);
  MYOKNEE_FIGURE("frames_checked", checked);
  MYOKNEE_FIGURE("largest_udot_error", worst);
  EXPECT_EQ(checked, run.frames - 1 - run.unconverged);
  EXPECT_EQ(above, 0);
  EXPECT_LT(worst, 1.0);                // COMAK's tolerance
  EXPECT_NEAR(worst, 0.593, 0.06);      // achieved
  // The check sees a missing force: without the muscles' tensions the middle frame is far from balanced.
  {
    const Eigen::Index f = kin.rows() / 2;
    setFrame(f);
    el.tension.setZero();
    mechanics::calcEquilibriumResidual(*model, data, el, options, ws, R);
    model::calcMassMatrixBlock(model->matter(), data.state, rowU, data.tree, M);
    const double withoutMuscles = M.partialPivLu().solve(R).cwiseAbs().maxCoeff();
    std::printf("control: frame %ld without the muscles' tensions, largest ü error %.3g\n", static_cast<long>(f), withoutMuscles);
    EXPECT_GT(withoutMuscles, 100.0);
  }

  // The EMG: activations of the muscles with EMG against it at the frames (the variant's delay),
  // EMG-assisted and plain.
  const io::Table emg = study::trialExcitations(trial, files, *model, warnings);
  int n = 0, nPlain = 0;
  const double rmse = meanEmgRmse(act, emg, variant.electromechanicalDelay, n);
  const double rmsePlain = meanEmgRmse(tableOf(plain, "solution_activations.sto"), emg, variant.electromechanicalDelay, nPlain);
  std::printf("activations against the EMG, mean RMSE over %d muscles: EMG-assisted %.4f, plain COMAK %.4f\n", n, rmse, rmsePlain);
  MYOKNEE_FIGURE("emg_muscles", n);
  MYOKNEE_FIGURE("emg_rmse", rmse);
  MYOKNEE_FIGURE("emg_rmse_plain", rmsePlain);
  EXPECT_EQ(n, 23);
  EXPECT_EQ(nPlain, n);
  EXPECT_LT(rmse, rmsePlain);
  EXPECT_NEAR(rmse, 0.0780, 0.003);       // achieved
  EXPECT_NEAR(rmsePlain, 0.1525, 0.003);

  // Bounds: COMAK's activation bounds and the reserves' (±1000 within each actuator's own controls).
  const solve::ComakSettings defaults;
  double lowest = INFINITY, highest = -INFINITY, worstReserve = 0;
  int outside = 0;
  for (size_t m = 0; m < model->muscles().size(); ++m) {
    const int c = act.column(model->muscles()[m].name);
    if (c < 0) continue;
    lowest = std::min(lowest, act.data.col(c).minCoeff());
    highest = std::max(highest, act.data.col(c).maxCoeff());
    outside += static_cast<int>((act.data.col(c).array() < defaults.defaultLowerBound - 1e-9 ||
                                 act.data.col(c).array() > defaults.defaultUpperBound + 1e-9).count());
  }
  for (const auto& [k, c] : reserveColumn) {
    const model::CoordinateActuator& a = model->actuators()[static_cast<size_t>(k)];
    const double lo = std::max(a.minControl, -defaults.reserveBound), hi = std::min(a.maxControl, defaults.reserveBound);
    worstReserve = std::max(worstReserve, act.data.col(c).cwiseAbs().maxCoeff());
    outside += static_cast<int>((act.data.col(c).array() < lo - 1e-9 || act.data.col(c).array() > hi + 1e-9).count());
  }
  std::printf("activations within [%.4f, %.4f], largest |reserve control| %.3g; %d values outside their bounds\n", lowest, highest,
              worstReserve, outside);
  MYOKNEE_FIGURE("largest_activation", highest);
  MYOKNEE_FIGURE("largest_reserve_control", worstReserve);
  EXPECT_EQ(outside, 0);
  EXPECT_NEAR(highest, 0.655, 0.01);
  EXPECT_LT(worstReserve, 1e-4);  // 8.4e-6: the muscles and passive structures carry the moments
}

// A committed result folder read back (for --resume and --merge): what writeTrialResult wrote, and
// InputError naming run.txt and its line for a summary no run writes (before: std::stoi's
// std::invalid_argument escaped for frames=abc).
TEST(StudyTrialResult, ReadsWhatWasWrittenAndRejectsABadRunSummary) {
  const std::filesystem::path dir = test::tempDir("trial-result");
  study::TrialRunResult r;
  r.status = "unconverged";
  r.frames = 12;
  r.unconverged = 3;
  r.message = "3 frames not converged";
  r.scores.push_back(io::ScoreRow{"ps", "ss1", "so_1dof", "contact_force", "total", "whole", "rmse_bw", 0.25});
  study::writeTrialResult(r, (dir / "run").string());
  const study::TrialRunResult back = study::readTrialResult((dir / "run").string());
  EXPECT_EQ(back.status, "unconverged");
  EXPECT_EQ(back.frames, 12);
  EXPECT_EQ(back.unconverged, 3);
  EXPECT_EQ(back.message, r.message);
  ASSERT_EQ(back.scores.size(), 1u);
  EXPECT_EQ(back.scores[0].value, 0.25);
  EXPECT_FALSE(back.version.empty());
  const std::string scores = test::readText(dir / "run" / "scores.csv");
  for (const auto& [text, says] : std::vector<std::pair<std::string, std::string>>{
           {"status=ok\nframes=abc\n", "line 2"},
           {"status=ok\nframes=4\nunconverged=99999999999\n", "line 3"},
           {"status=ok\nframes=-1\n", "line 2"},
           {"status=done\nframes=4\n", "line 1"},
           {"frames=4\nunconverged=0\n", "a status= line"},
           {"status=unconverged\nframes=2\nunconverged=3\n", "at most frames=2"}}) {
    const std::filesystem::path bad = dir / "bad";
    std::filesystem::create_directories(bad);
    test::writeText(bad / "run.txt", text);
    test::writeText(bad / "scores.csv", scores);
    try {
      (void)study::readTrialResult(bad.string());
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("run.txt"), std::string::npos) << what;
      EXPECT_NE(what.find(says), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace myoknee
