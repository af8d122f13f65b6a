// myoknee passive-flexion on DM (a short sweep): outputs, their units and the FunctionSet; a
// second run does not overwrite; bad arguments exit 2 and write nothing.
#include "cli_runner.h"
#include "shared_data.h"

#include "myoknee/io/function_set.h"
#include "myoknee/io/table.h"

#include <gtest/gtest.h>

namespace fs = std::filesystem;
using namespace myoknee;
using namespace myoknee::test;

TEST(CliPassiveFlexion, DMShortSweepWritesKinematicsForcesStatusAndSplines) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const fs::path dir = tempDir("cli-passive-flexion");
  const fs::path out = dir / "out";
  const std::string model = dataPath("dm/DM.osim");
  const RunResult r = runCli(dir, {"passive-flexion", "--model", model, "--out", out.string(), "--start", "20", "--end", "30",
                                   "--step", "5", "--prefix", "dm"});
  std::printf("%s\n", r.output.c_str());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("step 3/3"), std::string::npos);
  const io::Table k = io::readSto((out / "dm_passive_flexion_kinematics.sto").string());
  EXPECT_TRUE(k.inDegrees);
  ASSERT_EQ(k.rows(), 3);
  EXPECT_NEAR(k.data(2, k.requireColumn("knee_flex_r")), 30.0, 1e-9);
  k.requireColumn("pf_tilt_r");
  const io::Table s = io::readSto((out / "dm_passive_flexion_status.sto").string());
  EXPECT_EQ(s.data.col(s.requireColumn("converged")).sum(), 3.0);
  const io::Table l = io::readSto((out / "dm_passive_flexion_ligaments.sto").string());
  EXPECT_EQ(l.labels.size(), 149u);
  const io::Table c = io::readSto((out / "dm_passive_flexion_contact.sto").string());
  EXPECT_EQ(c.labels.size(), 24u);
  const auto fn = io::readFunctionSet((out / "dm_secondary_coordinate_functions.xml").string());
  ASSERT_EQ(fn.size(), 11u);
  // Named as COMAK names them (coordinate paths); readers take the path or the bare name.
  EXPECT_EQ(fn.front().name, "/jointset/knee_r/knee_add_r");
  const io::NamedFunction* tilt = io::findFunction(fn, "pf_tilt_r");
  ASSERT_NE(tilt, nullptr);
  EXPECT_EQ(tilt->name, "/jointset/pf_r/pf_tilt_r");
  EXPECT_EQ(io::findFunction(fn, "/jointset/pf_r/pf_tilt_r"), tilt);
  EXPECT_EQ(tilt->function.x.size(), 3u);

  const RunResult again = runCli(dir, {"passive-flexion", "--model", model, "--out", out.string(), "--start", "20", "--end",
                                       "30", "--step", "5", "--prefix", "dm"});
  EXPECT_EQ(again.exitCode, 2) << again.output;
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos) << again.output;
}

TEST(CliPassiveFlexion, BadStepExitsTwoAndWritesNothing) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const fs::path dir = tempDir("cli-passive-flexion-bad");
  const fs::path out = dir / "out";
  const RunResult r = runCli(dir, {"passive-flexion", "--model", dataPath("dm/DM.osim"), "--out", out.string(), "--step", "0"});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_FALSE(fs::exists(out / "DM_passive_flexion_kinematics.sto"));
}

TEST(CliPassiveFlexion, AnUnconvergedStepExitsOneAndIsInTheStatusFile) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const fs::path dir = tempDir("cli-passive-flexion-fail");
  const fs::path out = dir / "out";
  const RunResult r = runCli(dir, {"passive-flexion", "--model", dataPath("dm/DM.osim"), "--out", out.string(), "--start",
                                   "40", "--end", "40", "--max-iterations", "1", "--no-settle"});
  std::printf("%s\n", r.output.c_str());
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("max_iterations"), std::string::npos) << r.output;
  const io::Table s = io::readSto((out / "DM_passive_flexion_status.sto").string());
  ASSERT_EQ(s.rows(), 1);
  EXPECT_EQ(s.data(0, s.requireColumn("converged")), 0.0);
  EXPECT_EQ(s.data(0, s.requireColumn("status")), 2.0);
  EXPECT_GT(s.data(0, s.requireColumn("residual_norm")), 1.0);
}
