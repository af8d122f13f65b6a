// The study file (io/study_file.cpp): the example study, bad input named, a COMAK variant's side,
// muscle_model, comak_settings read with the study; the window from the force plates (window,
// window_index, window_at, window_threshold, window_min_duration, the foot bodies) and the window
// a trial of it gets (study::trialWindow → mechanics/gait_events.h), on DM's overground trials og1
// and og3.
#include "cli_runner.h"
#include "ps_study.h"
#include "shared_data.h"

#include "myoknee/error.h"
#include "myoknee/io/study_file.h"
#include "myoknee/io/trc.h"
#include "myoknee/study/study_runner.h"
#include "myoknee/study/trial_inputs.h"
#include "myoknee/study/trial_run.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace myoknee {
namespace {

namespace fs = std::filesystem;
using test::dataPath;
using test::psStudy;
using test::psTrial;

/// A coordinates file over the .trc's frame times (the window takes only the coordinates' times).
io::Table coordinatesOver(const std::string& trc) {
  const io::MarkerTable m = io::readTrc(test::dataPath(trc));
  io::Table q;
  q.time = m.time;
  q.labels = {"knee_flex_r"};
  q.data = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(q.time.size()), 1);
  return q;
}

/// A trial `name` on DM's ExternalLoads of `trial` (e.g. og1).
std::string dmTrial(const std::string& name, const std::string& trial, const std::string& attributes) {
  return "    <Trial name=\"" + name + "\" coordinates=\"./q.sto\" external_loads=\"dm/trials/DM_ngait_" + trial + "_external_loads.xml\" " +
         attributes + "/>\n";
}

std::string dmStudy(const std::string& trials) {
  return "<Study name=\"dm\" root=\"" + test::sharedDataDir().string() + "\">\n"
         "  <Variant name=\"so\" solver=\"static_optimization\"/>\n"
         "  <Subject name=\"dm\" model=\"dm/DM.osim\" body_weight=\"686.3\" knee_joint=\"knee_r\">\n" + trials + "  </Subject>\n</Study>\n";
}

TEST(StudyFile, WindowFromTheForcePlates) {
  MYOKNEE_REQUIRE_DATA("dm/trials/DM_ngait_og3_new.trc");
  const fs::path dir = test::tempDir("study-file-plate-window");
  test::writeText(dir / "q.sto", "q\nversion=1\nnRows=2\nnColumns=2\ninDegrees=yes\nendheader\ntime\tknee_flex_r\n0\t0\n1\t0\n");
  auto read = [&](const std::string& trials) {
    test::writeText(dir / "s.xml", dmStudy(trials));
    return io::readStudyFile((dir / "s.xml").string());
  };
  const io::Table og1 = coordinatesOver("dm/trials/DM_ngait_og1_new.trc"), og3 = coordinatesOver("dm/trials/DM_ngait_og3_new.trc");

  // og1: the right stance on plate 1.
  study::StudySpec s = read(dmTrial("og1", "og1", "window=\"stance\""));
  const study::SubjectSpec& dm = s.subjects.at(0);
  auto [start, end] = study::trialWindow(dm, dm.trials.at(0), study::readTrialFiles(dm, dm.trials.at(0), false), og1);
  std::printf("og1 right stance %.4f–%.4f s\n", start, end);
  EXPECT_NEAR(start, 2.4058, 1e-3);
  EXPECT_NEAR(end, 3.1300, 1e-3);
  // ... and no right cycle: the message names the trial, the foot and what a cycle needs.
  study::TrialSpec cycle = dm.trials.at(0);
  cycle.window = "cycle";
  test::expectInputError([&] { study::trialWindow(dm, cycle, study::readTrialFiles(dm, cycle, false), og1); },
                         {"DM_ngait_og1_external_loads.xml", "trial og1, right foot (calcn_r)", "a cycle needs two strikes of the foot"});
  // og3: plates 2 and 3 give two right stances and one cycle; window_index and window_at choose.
  s = read(dmTrial("og3", "og3", "window=\"stance\" window_index=\"2\"") + dmTrial("og3_cycle", "og3", "window=\"cycle\" window_at=\"3.0\"") +
           dmTrial("og3_high", "og3", "window=\"stance\" window_threshold=\"40\" window_min_duration=\"0.01\" right_foot_body=\"calcn_r\""));
  const study::SubjectSpec& dm3 = s.subjects.at(0);
  EXPECT_EQ(dm3.trials[0].windowIndex, 2);
  EXPECT_DOUBLE_EQ(dm3.trials[1].windowAt, 3.0);
  EXPECT_DOUBLE_EQ(dm3.trials[2].windowThreshold, 40);
  EXPECT_DOUBLE_EQ(dm3.trials[2].windowMinDuration, 0.01);
  std::tie(start, end) = study::trialWindow(dm3, dm3.trials[0], study::readTrialFiles(dm3, dm3.trials[0], false), og3);
  std::printf("og3 second right stance %.4f–%.4f s (the coordinates end at %.4f s)\n", start, end, og3.time.back());
  EXPECT_NEAR(start, 3.7375, 1e-3);
  EXPECT_NEAR(end, 4.5600, 5e-3);
  std::tie(start, end) = study::trialWindow(dm3, dm3.trials[1], study::readTrialFiles(dm3, dm3.trials[1], false), og3);
  std::printf("og3 right cycle %.4f–%.4f s\n", start, end);
  EXPECT_NEAR(start, 2.4775, 1e-3);
  EXPECT_NEAR(end, 3.7375, 1e-3);
  std::tie(start, end) = study::trialWindow(dm3, dm3.trials[2], study::readTrialFiles(dm3, dm3.trials[2], false), og3);
  EXPECT_GT(start, 2.4775);  // a higher threshold: a later strike and an earlier off
  EXPECT_LT(end, 3.2967);

  // Bad values: InputError naming the study file and the attribute.
  auto bad = [&](const std::string& attributes, const std::vector<std::string>& pieces) {
    test::writeText(dir / "bad.xml", dmStudy(dmTrial("og1", "og1", attributes)));
    auto all = pieces;
    all.push_back("bad.xml");
    test::expectInputError([&] { io::readStudyFile((dir / "bad.xml").string()); }, all);
  };
  bad("window=\"swing\"", {"window=\"swing\": expected stance or cycle"});
  bad("window=\"stance\" window_index=\"0\"", {"window_index=\"0\": expected a whole number ≥ 1"});
  bad("window=\"stance\" window_index=\"1.5\"", {"window_index=\"1.5\""});
  bad("window=\"stance\" window_at=\"late\"", {"window_at=\"late\": expected a number"});
  bad("window=\"stance\" window_index=\"1\" window_at=\"2\"", {"window_index and window_at exclude each other"});
  bad("window=\"stance\" window_threshold=\"x\"", {"window_threshold=\"x\": expected a number"});
  bad("window=\"stance\" window_min_duration=\"-0.1\"", {"window_min_duration=\"-0.1\": expected a duration ≥ 0 s"});
  bad("window_index=\"2\"", {"window_index goes with window=\"stance\" or \"cycle\""});
  bad("window=\"stance\" right_foot_body=\"\"", {"right_foot_body"});
  // Without a .c3d or plates there is nothing to take a window from.
  test::writeText(dir / "bad.xml", dmStudy("    <Trial name=\"x\" coordinates=\"./q.sto\" window=\"stance\"/>\n"));
  test::expectInputError([&] { io::readStudyFile((dir / "bad.xml").string()); },
                         {"bad.xml", "window takes the gait events of a .c3d (c3d, or a .c3d emg) or the force plates of external_loads"});
  // A .c3d trial's events give its window: the plates' settings do not go with it.
  MYOKNEE_REQUIRE_DATA("ps/c3d/PS_ngait_og_ss1.c3d");
  test::writeText(dir / "bad.xml",
                  dmStudy("    <Trial name=\"x\" c3d=\"ps/c3d/PS_ngait_og_ss1.c3d\" window=\"stance\" window_threshold=\"20\"/>\n"));
  test::expectInputError([&] { io::readStudyFile((dir / "bad.xml").string()); },
                         {"bad.xml", "window_threshold is a setting of a window from the force plates"});
  // Through the tool: exit 2, the attribute named, nothing written.
  test::writeText(dir / "bad.xml", dmStudy(dmTrial("og1", "og1", "window=\"cycle\" window_index=\"-1\"")));
  const auto r = test::runCli(dir, {"study", (dir / "bad.xml").string(), "--out", (dir / "out").string()});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("window_index=\"-1\""), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// A plate window of a trial with EMG is cut to the frames the EMG covers (DM's og1 EMG starts
// 2.7 ms after the plate's strike); a <Model>'s own reserves and calibration_contact_model are read,
// and a calibration_contact_model that names no <Model> is an error naming the attribute.
TEST(StudyFile, EmgCoveredWindowModelReservesAndCalibrationContactModel) {
  MYOKNEE_REQUIRE_DATA("dm/trials/DM_ngait_og1_new.trc");
  const fs::path dir = test::tempDir("study-file-emg-window");
  test::writeText(dir / "q.sto", "q\nversion=1\nnRows=2\nnColumns=2\ninDegrees=yes\nendheader\ntime\tknee_flex_r\n0\t0\n1\t0\n");
  const std::string models = "    <Model name=\"one\" file=\"dm/DM.osim\" reserves=\"dm/DM_reserve_actuators.xml\"/>\n";
  std::string text = dmStudy(models + dmTrial("og1", "og1", "window=\"stance\""));
  text.replace(text.find("knee_joint=\"knee_r\""), 19, "knee_joint=\"knee_r\" calibration_contact_model=\"one\"");
  test::writeText(dir / "s.xml", text);
  const study::StudySpec s = io::readStudyFile((dir / "s.xml").string());
  const study::SubjectSpec& dm = s.subjects.at(0);
  EXPECT_EQ(dm.calibrationContactModel, "one");
  ASSERT_EQ(dm.modelReserves.count("one"), 1u);
  EXPECT_EQ(fs::path(dm.modelReserves.at("one")).filename(), "DM_reserve_actuators.xml");
  const io::Table og1 = coordinatesOver("dm/trials/DM_ngait_og1_new.trc");
  const auto window = study::trialWindow(dm, dm.trials.at(0), study::readTrialFiles(dm, dm.trials.at(0), false), og1);
  io::Table emg;
  emg.time = {2.408333, 2.5, 3.0};
  emg.labels = {"vasmed_r"};
  emg.data = Eigen::MatrixXd::Zero(3, 1);
  std::vector<std::string> warnings;
  const auto cut = study::emgCoveredWindow(dm.trials.at(0), window, emg, 0.015, 1.0 / 120, warnings);
  EXPECT_DOUBLE_EQ(cut.first, 2.408333 + 1.0 / 120);  // a frame after the EMG's first sample (the delay holds it, prepareTrial)
  EXPECT_DOUBLE_EQ(cut.second, 3.015);    // its last sample + the delay (the stance ends at 3.129 s)
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("cut to 2.4167–3.0150 s"), std::string::npos) << warnings[0];
  emg.time = {2.3, 2.5, 3.5};
  warnings.clear();
  EXPECT_EQ(study::emgCoveredWindow(dm.trials.at(0), window, emg, 0.015, 1.0 / 120, warnings), window);  // covered: as it is
  EXPECT_TRUE(warnings.empty());
  study::TrialSpec given = dm.trials.at(0);
  given.window.clear();
  emg.time = {2.408333, 2.5, 3.0};
  EXPECT_EQ(study::emgCoveredWindow(given, {2.4, 3.1}, emg, 0.015, 1.0 / 120, warnings), std::make_pair(2.4, 3.1));  // start/end as given

  text.replace(text.find("calibration_contact_model=\"one\""), 31, "calibration_contact_model=\"two\"");
  test::writeText(dir / "bad.xml", text);
  try {
    io::readStudyFile((dir / "bad.xml").string());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("calibration_contact_model: expected the name of one of the subject's <Model>s (got 'two')"),
              std::string::npos)
        << e.what();
  }
}

TEST(StudyFile, ReadsTheExampleAndNamesBadInput) {
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss1_etibia.sto");
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_emg.sto");
  const study::StudySpec s = io::readStudyFile(std::string(MYOKNEE_SOURCE_DIR) + "/examples/study.xml", test::sharedDataDir().string());
  ASSERT_EQ(s.subjects.size(), 2u);
  EXPECT_EQ(s.variants.size(), 6u);
  EXPECT_EQ(s.subjects[0].trials.size(), 5u);
  EXPECT_TRUE(s.subjects[0].trials[0].hasContactReference);
  EXPECT_FALSE(s.subjects[0].trials[2].hasContactReference);
  EXPECT_EQ(s.subjects[0].trials[1].c3dFrameAtZero, 513);
  EXPECT_EQ(s.subjects[1].variants,
            (std::vector<std::string>{"comak_12dof", "emg_assisted_comak_12dof", "emg_assisted_comak_12dof_calibrated"}));
  EXPECT_EQ(study::studyTasks(s, "out").size(), 18u);
  EXPECT_TRUE(s.variant("emg_assisted_comak_12dof_calibrated").calibrated);
  EXPECT_EQ(s.variant("emg_assisted_comak_12dof_calibrated").muscleForce, "rigid_tendon");
  EXPECT_EQ(s.subjects[1].calibrationIterations, 8);
  EXPECT_EQ(s.subjects[1].calibrationProximalWeight, 0.1);
  EXPECT_TRUE(s.variant("emg_assisted_1dof_calibrated").calibrated);
  EXPECT_EQ(s.subjects[0].calibrationTrials, (std::vector<std::string>{"ss1", "ss3"}));

  const fs::path dir = test::tempDir("study-file-errors");
  const std::string root = test::sharedDataDir().string();
  auto bad = [&](const std::string& text, const std::vector<std::string>& pieces) {
    test::writeText(dir / "s.xml", text);
    test::expectInputError([&] { io::readStudyFile((dir / "s.xml").string()); }, pieces);
  };
  const std::string good = psStudy(psTrial("ss1", 618, "", true), "so_1dof", root);
  test::writeText(dir / "good.xml", good);
  EXPECT_EQ(io::readStudyFile((dir / "good.xml").string()).subjects.at(0).trials.size(), 1u);
  std::string unknown = good;
  unknown.replace(unknown.find("solver=\"static_optimization\""), 6, "solvr");
  bad(unknown, {"s.xml", "line 2", "unknown attribute 'solvr'"});
  std::string noVariant = good;
  noVariant.replace(noVariant.find("variants=\"so_1dof\""), 18, "variants=\"so_12dof\"");
  bad(noVariant, {"s.xml", "no <Variant name=\"so_12dof\">"});
  std::string noFile = good;
  noFile.replace(noFile.find("PS_ngait_og_ss1_kinematics"), 26, "PS_ngait_og_ss2_kinematics");
  bad(noFile, {"s.xml", "line 5", "PS_ngait_og_ss2_kinematics.mot does not exist"});
  std::string noFrame = good;
  noFrame.replace(noFrame.find("c3d_frame_at_zero=\"618\""), 23, "");
  bad(noFrame, {"s.xml", "needs c3d_frame_at_zero"});
  std::string capped = good;
  capped.replace(capped.find("solver=\"static_optimization\""), 28, "solver=\"static_optimization\" max_iterations=\"3\"");
  bad(capped, {"s.xml", "max_iterations is a setting of solver=\"emg_assisted\""});
  bad(psStudy(psTrial("ss1", 618, "", true), "emg_assisted_1dof", root, "max_iterations=\"2.5\""),
      {"s.xml", "max_iterations: expected a whole number from 1 to 1000000"});
  std::string proximal = good;
  proximal.replace(proximal.find("body_weight="), 12, "calibration_proximal_weight=\"-1\" body_weight=");
  bad(proximal, {"s.xml", "calibration_proximal_weight", "expected a fraction of the objective ≥ 0"});
  proximal.replace(proximal.find("\"-1\""), 4, "\"0.5\"");
  test::writeText(dir / "proximal.xml", proximal);
  EXPECT_EQ(io::readStudyFile((dir / "proximal.xml").string()).subjects.at(0).calibrationProximalWeight, 0.5);

  // A trial whole from its .c3d, and what does not go with one.
  const std::string c3dTrial = "    <Trial name=\"ss1\" c3d=\"ps/c3d/PS_ngait_og_ss1.c3d\" rotate=\"-x,z,y\" plate_feet=\"3=none\" window=\"stance\"/>\n";
  test::writeText(dir / "c3d.xml", psStudy(c3dTrial, "so_1dof", root));
  const study::StudySpec c3dStudy = io::readStudyFile((dir / "c3d.xml").string());
  const study::TrialSpec t = c3dStudy.subjects.at(0).trials.at(0);
  const auto run = study::runTrialVariant(c3dStudy.subjects.at(0), t, c3dStudy.variants.at(0));
  EXPECT_EQ(run.status, "ok") << run.message;
  // The left stance, 0.0583–0.7750 s of the .c3d (first frame 611): 86 frames, one fewer than from
  // the files (87, 0–0.7167 s): the events (float seconds) fall within 1e-6 s of a frame, on the
  // other side of it in the .c3d's own time base.
  EXPECT_EQ(run.frames, 86);
  EXPECT_TRUE(t.coordinates.empty());
  EXPECT_EQ(fs::path(t.c3d).filename(), "PS_ngait_og_ss1.c3d");
  EXPECT_EQ(t.c3dRotation, "-x,z,y");
  EXPECT_EQ(t.plateFeet, (std::vector<std::pair<int, std::string>>{{3, "none"}}));
  EXPECT_EQ(t.window, "stance");
  std::string both = c3dTrial;
  both.replace(both.find("rotate="), 7, "coordinates=\"ps/ik/PS_ngait_og_ss1_kinematics.mot\" rotate=");
  bad(psStudy(both, "so_1dof", root), {"s.xml", "c3d holds the whole trial: coordinates does not go with it"});
  std::string badFeet = c3dTrial;
  badFeet.replace(badFeet.find("3=none"), 6, "3=both");
  bad(psStudy(badFeet, "so_1dof", root), {"s.xml", "plate_feet '3=both'"});
  std::string rotateAlone = good;
  rotateAlone.replace(rotateAlone.find("c3d_frame_at_zero="), 18, "rotate=\"yup\" c3d_frame_at_zero=");
  bad(rotateAlone, {"s.xml", "rotate is a setting of a c3d trial"});
}

// side: the knee whose names a COMAK variant's defaults take (issue 26 item 3; model/knee_side.h).
TEST(StudyFile, SideOfAComakVariant) {
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss1_etibia.sto");
  const fs::path dir = test::tempDir("study-file-side");
  const std::string root = test::sharedDataDir().string();
  const std::string base = psStudy(psTrial("ss1", 618, "", true), "so_1dof", root);
  const auto withVariant = [&](const std::string& variant) {
    std::string s = base;
    s.insert(s.find("  <Subject"), "  " + variant + "\n");
    test::writeText(dir / "s.xml", s);
    return (dir / "s.xml").string();
  };
  const study::StudySpec s = io::readStudyFile(withVariant("<Variant name=\"comak_left\" solver=\"comak\" side=\"left\"/>"));
  EXPECT_EQ(s.variant("comak_left").side, "left");
  EXPECT_EQ(s.variant("so_1dof").side, "");
  test::expectInputError([&] { io::readStudyFile(withVariant("<Variant name=\"c\" solver=\"comak\" side=\"up\"/>")); },
                         {"s.xml", "side: expected left or right"});
  test::expectInputError([&] { io::readStudyFile(withVariant("<Variant name=\"c\" solver=\"static_optimization\" side=\"left\"/>")); },
                         {"s.xml", "side is a setting of solver=\"comak\""});
}

// muscle_model: one setting for the three solvers' muscle (the seed's: rigid tendon, no passive
// force, activation dynamics unless written), and what does not go with it.
TEST(StudyFile, MuscleModelSeedSetsEachSolversMuscle) {
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss1_etibia.sto");
  const fs::path dir = test::tempDir("study-file-muscle-model");
  const std::string root = test::sharedDataDir().string();
  auto read = [&](const std::string& variants) {
    std::string text = psStudy(psTrial("ss1", 618, "", true), "so_1dof", root);
    text.replace(text.find("  <Subject"), 0, variants);
    test::writeText(dir / "s.xml", text);
    return io::readStudyFile((dir / "s.xml").string());
  };
  const study::StudySpec s = read(
      "  <Variant name=\"so_seed\" solver=\"static_optimization\" muscle_model=\"seed\"/>\n"
      "  <Variant name=\"emg_seed\" solver=\"emg_assisted\" muscle_model=\"seed\"/>\n"
      "  <Variant name=\"emg_seed_static\" solver=\"emg_assisted\" muscle_model=\"seed\" activation_dynamics=\"false\"/>\n"
      "  <Variant name=\"comak_seed\" solver=\"comak\" muscle_model=\"seed\"/>\n"
      "  <Variant name=\"comak_seed_static\" solver=\"comak\" muscle_model=\"seed\" activation_dynamics=\"false\"/>\n");
  EXPECT_EQ(s.variant("so_1dof").muscleModel, "default");
  EXPECT_EQ(s.variant("so_1dof").convention, "opensim33");
  EXPECT_TRUE(s.variant("emg_assisted_1dof").activationDynamics);  // CEINMS's, as before
  EXPECT_EQ(s.variant("so_seed").convention, "tendon");
  EXPECT_FALSE(s.variant("so_seed").activationDynamics);
  EXPECT_EQ(s.variant("emg_seed").muscleModel, "seed");
  EXPECT_TRUE(s.variant("emg_seed").activationDynamics);
  EXPECT_FALSE(s.variant("emg_seed_static").activationDynamics);
  EXPECT_EQ(s.variant("comak_seed").muscleForce, "rigid_tendon");
  EXPECT_FALSE(s.variant("comak_seed").passiveMuscleForce);
  EXPECT_TRUE(s.variant("comak_seed").activationDynamics);
  EXPECT_FALSE(s.variant("comak_seed_static").activationDynamics);
  auto bad = [&](const std::string& variant, const std::vector<std::string>& pieces) {
    test::expectInputError([&] { read(variant); }, pieces);
  };
  bad("  <Variant name=\"x\" solver=\"emg_assisted\" muscle_model=\"hill\"/>\n", {"s.xml", "muscle_model=\"hill\": expected default or seed"});
  bad("  <Variant name=\"x\" solver=\"static_optimization\" muscle_model=\"seed\" convention=\"opensim33\"/>\n",
      {"s.xml", "convention=\"opensim33\" does not go with muscle_model=\"seed\""});
  bad("  <Variant name=\"x\" solver=\"comak\" muscle_model=\"seed\" muscle_force=\"rigid_tendon\"/>\n",
      {"s.xml", "muscle_force and passive_muscle_force do not go with it"});
  bad("  <Variant name=\"x\" solver=\"static_optimization\" muscle_model=\"seed\" activation_dynamics=\"true\"/>\n",
      {"s.xml", "static optimisation has none"});
}

// comak_settings: the COMAKTool settings file is read with the study (a bad one is bad input in the
// study file; one COMAK cannot run is stopped by study::checkStudySettings before any run); the file's is_emg_assisted and use_activation_dynamics are the defaults of emg_weight
// and activation_dynamics; it goes with solver="comak" only, not with calibrated, and its
// force_set_file must exist when the subject gives no reserves.
TEST(StudyFile, ComakSettingsAreReadWithTheStudy) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/reference-comak/inputs/comak_settings.xml");
  const fs::path dir = test::tempDir("study-file-comak-settings");
  const std::string settings = dataPath("dm-bouncy/reference-comak/inputs/comak_settings.xml");
  auto study = [&](const std::string& variant, const std::string& subjectExtra) {
    return "<Study name=\"s\" root=\"" + test::sharedDataDir().string() + "\">\n  " + variant +
           "\n  <Subject name=\"dm\" model=\"dm-bouncy/model/P1_lenhart2015.osim\" " + subjectExtra +
           " emg_map=\"dm-bouncy/trial/emg_to_muscle_map.csv\" body_weight=\"686.5\" knee_joint=\"knee_r\" calibration_trials=\"bouncy1\" "
           "calibration_dofs=\"knee_flex_r\">\n"
           "    <Trial name=\"bouncy1\" coordinates=\"dm-bouncy/trial/DM_bouncy1_1_IK.mot\" emg=\"dm-bouncy/trial/DM_bouncy1_1_emg.sto\"/>\n"
           "  </Subject>\n</Study>\n";
  };
  auto read = [&](const std::string& name, const std::string& text) {
    test::writeText(dir / name, text);
    return io::readStudyFile((dir / name).string());
  };
  const std::string reserves = "reserves=\"dm-bouncy/model/lenhart2015_reserve_actuators.xml\"";
  const study::StudySpec s = read("good.xml", study("<Variant name=\"c\" solver=\"comak\" comak_settings=\"" + settings + "\"/>", reserves));
  const study::VariantSpec& v = s.variants.at(0);
  EXPECT_EQ(v.comakSettings, settings);
  ASSERT_NE(v.comakTool, nullptr);
  EXPECT_EQ(v.comakTool->secondary.size(), 11u);
  EXPECT_EQ(v.emgWeight, 0);  // is_emg_assisted false
  EXPECT_FALSE(v.activationDynamics);

  // The file's is_emg_assisted and use_activation_dynamics as defaults; attributes written win.
  std::string text = test::readText(settings);
  text.replace(text.find("<COMAKTool>"), 11, "<COMAKTool>\n<use_activation_dynamics>true</use_activation_dynamics>");
  text.replace(text.find("<is_emg_assisted>false<"), 23, "<is_emg_assisted>true<");
  test::writeText(dir / "emg_settings.xml", text);
  const std::string emgVariant = "<Variant name=\"c\" solver=\"comak\" comak_settings=\"./emg_settings.xml\"";
  const study::VariantSpec e = read("emg.xml", study(emgVariant + " c1=\"-0.6\"/>", reserves)).variants.at(0);
  EXPECT_EQ(e.comakSettings, (dir / "emg_settings.xml").string());  // ./: beside the study file
  EXPECT_EQ(e.emgWeight, 1);
  EXPECT_TRUE(e.activationDynamics);
  EXPECT_TRUE(e.usesEmg());
  EXPECT_DOUBLE_EQ(e.c1, -0.6);  // c1 goes with the file's activation dynamics
  const study::VariantSpec w = read("written.xml", study(emgVariant + " emg_weight=\"0\" activation_dynamics=\"false\"/>", reserves)).variants.at(0);
  EXPECT_EQ(w.emgWeight, 0);
  EXPECT_FALSE(w.activationDynamics);
  EXPECT_TRUE(w.written("emg_weight"));
  EXPECT_FALSE(w.written("lowpass"));
  // The seed authors' file has use_muscle_physiology: passive_muscle_force goes with it, unless
  // muscle_force="max_isometric" is written.
  const std::string seedVariant = "<Variant name=\"c\" solver=\"comak\" comak_settings=\"" + settings + "\"";
  EXPECT_TRUE(read("passive.xml", study(seedVariant + " passive_muscle_force=\"true\"/>", reserves)).variants.at(0).passiveMuscleForce);

  auto bad = [&](const std::string& text, const std::vector<std::string>& pieces) {
    test::writeText(dir / "bad.xml", text);
    test::expectInputError([&] { io::readStudyFile((dir / "bad.xml").string()); }, pieces);
  };
  bad(study("<Variant name=\"c\" solver=\"static_optimization\" comak_settings=\"" + settings + "\"/>", reserves),
      {"bad.xml", "(line 2)", "comak_settings is a setting of solver=\"comak\""});
  bad(study(seedVariant + " muscle_force=\"max_isometric\" passive_muscle_force=\"true\"/>", reserves),
      {"bad.xml", "passive_muscle_force needs muscle_force=\"rigid_tendon\" (or use_muscle_physiology in comak_settings)"});
  bad(study("<Variant name=\"c\" solver=\"comak\" calibrated=\"true\" comak_settings=\"" + settings + "\"/>", reserves),
      {"bad.xml", "comak_settings does not go with calibrated=\"true\""});
  // The seed authors' file names JAM's force set (Bindings/Java/…), which is not beside it.
  bad(study("<Variant name=\"c\" solver=\"comak\" comak_settings=\"" + settings + "\"/>", ""),
      {"bad.xml", "the subject gives no reserves and the force_set_file of " + settings, "lenhart2015_reserve_actuators.xml, does not exist"});
  // What COMAK cannot run (replace_force_set true with a force_set_file) is not the reader's to
  // judge: the file reads, and the study's check stops it before any run computes.
  std::string replace = test::readText(settings);
  replace.replace(replace.find("<replace_force_set>false<"), 25, "<replace_force_set>true<");
  test::writeText(dir / "replace.xml", replace);
  const study::StudySpec r = read("replace_study.xml", study("<Variant name=\"c\" solver=\"comak\" comak_settings=\"./replace.xml\"/>", reserves));
  ASSERT_NE(r.variants.at(0).comakTool, nullptr);
  EXPECT_TRUE(r.variants.at(0).comakTool->replaceForceSet);
  const std::vector<std::string> pieces{"replace_study.xml", "<Variant name=\"c\">",
                                        "comak_settings=\"./replace.xml\": " + (dir / "replace.xml").string(), "replace_force_set",
                                        "not supported"};
  test::expectInputError([&] { study::checkStudySettings(r); }, pieces);
  study::StudyRunOptions o;
  o.out = (dir / "replace_out").string();
  test::expectInputError([&] { study::runStudy(r, o); }, pieces);
  EXPECT_FALSE(fs::exists(dir / "replace_out"));
  study::checkStudySettings(s);  // the seed authors' file maps
}

}  // namespace
}  // namespace myoknee
