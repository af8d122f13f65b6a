// The study file's window from the force plates (io/study_file.cpp: window, window_index,
// window_at, window_threshold, window_min_duration, the foot bodies) and the window a trial of it
// gets (study::trialWindow → mechanics/gait_events.h), on DM's overground trials og1 and og3.
#include "cli_runner.h"
#include "shared_data.h"

#include "myoknee/error.h"
#include "myoknee/io/study_file.h"
#include "myoknee/io/trc.h"
#include "myoknee/study/trial_inputs.h"
#include "myoknee/study/trial_run.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace myoknee {
namespace {

namespace fs = std::filesystem;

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

}  // namespace
}  // namespace myoknee
