// myoknee jcf on ps ss1 with the OpenSim 3.3 static-optimisation forces: outputs, header, bad input.
#include "cli_runner.h"
#include "myoknee/io/table.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <regex>

#include <cmath>
#include <cstdio>

namespace fs = std::filesystem;
using myoknee::test::dataPath;
using myoknee::test::readText;
using myoknee::test::RunResult;
using myoknee::test::runCli;
using myoknee::test::tempDir;

namespace {

/// `extra` is one more option ("--lowpass=6", the default, changes nothing); `weight` the body-weight option.
RunResult runJcf(const fs::path& dir, const std::string& forces, const std::string& out, const std::string& extra = "--lowpass=6",
                 const std::string& weight = "--body-weight-from-model") {
  return runCli(dir, {"jcf", "--model", dataPath("ps/models/GC5.osim"), "--coordinates", dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot"),
                      "--forces", forces, "--external-loads", dataPath("ps/grf/PS_ngait_og_ss1_External_Forces.xml"), "--out", out, extra, weight});
}

TEST(Cli, JcfOnPsWritesReactionLoadsAndKneeContact) {
  MYOKNEE_REQUIRE_DATA("ps/reference-opensim/PS_ngait_og_ss1_StaticOptimization_force.sto");
  const fs::path dir = tempDir("cli-jcf");
  const std::string forces = dataPath("ps/reference-opensim/PS_ngait_og_ss1_StaticOptimization_force.sto");
  const RunResult r = runJcf(dir, forces, (dir / "out").string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const auto loads = myoknee::io::readSto((dir / "out" / "JointReaction_ReactionLoads.sto").string());
  EXPECT_GE(loads.column("walker_knee_l_on_tibia_l_in_tibia_l_fy"), 0);
  EXPECT_GE(loads.column("back_on_torso_in_torso_pz"), 0);
  // The forces file has a column for every muscle and actuator: no actuator is taken as 0.
  EXPECT_EQ(r.output.find("has no column"), std::string::npos) << r.output;
  // The written knee reaction is the library's, against OpenSim 3.3's (JointReaction.PsReference…:
  // fz 0.728 N RMSE, the other components 0.034 N at most).
  const auto ref = myoknee::io::readSto(dataPath("ps/reference-opensim/PS_ngait_og_ss1_JointReaction_ReactionLoads.sto"));
  ASSERT_EQ(loads.rows(), ref.rows());
  for (const char* c : {"fx", "fy", "fz"}) {
    const std::string label = std::string("walker_knee_l_on_tibia_l_in_tibia_l_") + c;
    const double rmse = std::sqrt((loads.data.col(loads.requireColumn(label)) - ref.data.col(ref.requireColumn(label))).squaredNorm() / ref.rows());
    std::printf("myoknee jcf ss1 %s vs OpenSim 3.3: RMSE %.3f N\n", label.c_str(), rmse);
    EXPECT_LT(rmse, c[1] == 'z' ? 1.5 : 0.08) << label;
  }
  const auto contact = myoknee::io::readSto((dir / "out" / "knee_contact_forces.sto").string());
  const int total = contact.requireColumn("walker_knee_l_F_total"), totalBw = contact.requireColumn("walker_knee_l_F_total_BW");
  // GC5 is 75 kg: the BW column is the total over 75 g (to the file's digits).
  EXPECT_NEAR(contact.data(40, total) / contact.data(40, totalBw), 75.0 * 9.80665, 1e-4 * 75.0 * 9.80665);
  const std::string text = readText(dir / "out" / "knee_contact_forces.sto");
  EXPECT_NE(text.find("method=Winby2009 medial_distance=0.02 m lateral_distance=0.02 m"), std::string::npos) << text.substr(0, 800);
  // Again without --overwrite: refused; with it: replaced.
  EXPECT_EQ(runJcf(dir, forces, (dir / "out").string()).exitCode, 2);
  EXPECT_EQ(runJcf(dir, forces, (dir / "out").string(), "--overwrite").exitCode, 0);
}

// Issue 15.2: a forces file without the muscles that were not solved (as emg-assisted writes
// them) is taken with those muscles at 0 N and one warning naming them; times outside the
// coordinates are refused; the body weight defaults to the model's mass × g.
TEST(Cli, JcfTakesMissingMusclesAsZeroAndRejectsTimesOutsideTheCoordinates) {
  MYOKNEE_REQUIRE_DATA("ps/reference-opensim/PS_ngait_og_ss1_StaticOptimization_force.sto");
  const fs::path dir = tempDir("cli-jcf-bad");
  auto forces = myoknee::io::readSto(dataPath("ps/reference-opensim/PS_ngait_og_ss1_StaticOptimization_force.sto"));
  const int c = forces.requireColumn("vasmed_l");
  forces.labels[static_cast<size_t>(c)] = "vasmed_l_renamed";
  myoknee::io::writeSto(forces, (dir / "missing.sto").string());
  const int c2 = forces.requireColumn("recfem_l");
  forces.labels[static_cast<size_t>(c2)] = "recfem_l_renamed";
  myoknee::io::writeSto(forces, (dir / "missing2.sto").string());
  forces.labels[static_cast<size_t>(c2)] = "recfem_l";
  forces.labels[static_cast<size_t>(c)] = "vasmed_l";
  for (double& t : forces.time) t += 5;
  myoknee::io::writeSto(forces, (dir / "late.sto").string());

  const RunResult missing = runJcf(dir, (dir / "missing.sto").string(), (dir / "a").string());
  EXPECT_EQ(missing.exitCode, 0) << missing.output;
  EXPECT_NE(missing.output.find("1 muscles have no column in " + (dir / "missing.sto").string() + " (not solved?): taken as 0 N (vasmed_l)"),
            std::string::npos) << missing.output;
  EXPECT_TRUE(fs::exists(dir / "a" / "JointReaction_ReactionLoads.sto"));
  const RunResult missing2 = runJcf(dir, (dir / "missing2.sto").string(), (dir / "a2").string());
  EXPECT_EQ(missing2.exitCode, 0) << missing2.output;
  EXPECT_NE(missing2.output.find("2 muscles have no column"), std::string::npos) << missing2.output;
  EXPECT_NE(missing2.output.find("recfem_l, vasmed_l"), std::string::npos) << missing2.output;
  const RunResult late = runJcf(dir, (dir / "late.sto").string(), (dir / "b").string());
  EXPECT_EQ(late.exitCode, 2) << late.output;
  EXPECT_NE(late.output.find("times within the coordinates"), std::string::npos) << late.output;
  EXPECT_FALSE(fs::exists(dir / "b"));
  const RunResult noWeight = runJcf(dir, dataPath("ps/reference-opensim/PS_ngait_og_ss1_StaticOptimization_force.sto"),
                                    (dir / "c").string(), "--in-frame=ground", "--lowpass=6");
  EXPECT_EQ(noWeight.exitCode, 0) << noWeight.output;
  EXPECT_NE(readText(dir / "c" / "JointReaction_ReactionLoads.sto").find("body weight 735.50 N (model mass 75.00 kg × |g| 9.807 m/s², the default)"),
            std::string::npos) << noWeight.output;
}

// --joints walker_knee_l writes that knee only (no walker_knee_r contact columns); --start/--end
// keep the forces' rows in the window; the largest unexplained generalized force is named with
// its coordinate.
TEST(Cli, JcfJointsTimeRangeAndTheWorstResidualsCoordinate) {
  MYOKNEE_REQUIRE_DATA("ps/reference-opensim/PS_ngait_og_ss1_StaticOptimization_force.sto");
  const fs::path dir = tempDir("cli-jcf-joints");
  const std::string forces = dataPath("ps/reference-opensim/PS_ngait_og_ss1_StaticOptimization_force.sto");
  const RunResult r = runCli(dir, {"jcf", "--model", dataPath("ps/models/GC5.osim"), "--coordinates", dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot"),
                                   "--forces", forces, "--external-loads", dataPath("ps/grf/PS_ngait_og_ss1_External_Forces.xml"), "--joints",
                                   "walker_knee_l", "--start", "0.1", "--end", "0.3", "--out", (dir / "out").string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  std::printf("%s", r.output.c_str());
  const auto contact = myoknee::io::readSto((dir / "out" / "knee_contact_forces.sto").string());
  EXPECT_GE(contact.column("walker_knee_l_F_total"), 0);
  for (const auto& l : contact.labels) EXPECT_EQ(l.find("walker_knee_r"), std::string::npos) << l;
  const auto loads = myoknee::io::readSto((dir / "out" / "JointReaction_ReactionLoads.sto").string());
  EXPECT_EQ(loads.labels.size(), 9u);
  EXPECT_GE(loads.time.front(), 0.1 - 1e-9);
  EXPECT_LE(loads.time.back(), 0.3 + 1e-9);
  EXPECT_EQ(loads.rows(), 24);  // the forces file's rows in 0.1–0.3 s (120 Hz)
  const std::regex worst("largest unexplained generalized force [0-9.e+-]+ (N|N·m) on [a-z_0-9]+ at [0-9.]+ s");
  EXPECT_TRUE(std::regex_search(r.output, worst)) << r.output;
  EXPECT_TRUE(std::regex_search(readText(dir / "out" / "JointReaction_ReactionLoads.sto"), worst));
}

}  // namespace
