// myoknee cycle-kinematics on DM's fluoroscopy treadmill trial tmf_slow1 as a user runs it:
// passive flexion → COMAK IK over the first right gait cycle → COMAK (the seed's SO muscle: rigid
// tendon, no passive force; step 0.01 s) → the implant kinematics over the cycle (femur_implant in
// tibia_implant, and --reversed). Figures quoted in docs/validation.md, "Implant kinematics over
// gait cycles". The fluoroscopy curve is held out: no comparison here.
#include "cli_runner.h"
#include "figures.h"
#include "shared_data.h"

#include "myoknee/io/table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace fs = std::filesystem;
using namespace myoknee::test;

TEST(CliCycleKinematics, DmTmfSlow1FirstRightCycleOfComak) {
  MYOKNEE_REQUIRE_DATA("dm/trials/DM_ngait_tmf_slow1_new.trc");
  const fs::path dir = tempDir("cli-cycle-kinematics");
  const std::string model = dataPath("dm/DM.osim"), loads = dataPath("dm/trials/DM_ngait_tmf_slow1_external_loads.xml");
  RunResult r = runCli(dir, {"passive-flexion", "--model", model, "--out", (dir / "pf").string(), "--start", "0", "--end", "90", "--step", "10",
                             "--prefix", "dm"});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = runCli(dir, {"ik", "--model", model, "--markers", dataPath("dm/trials/DM_ngait_tmf_slow1_new.trc"), "--zero-is-gap", "--secondary-functions",
                   (dir / "pf" / "dm_secondary_coordinate_functions.xml").string(), "--secondary-coupled-coordinate",
                   "/jointset/knee_r/knee_flex_r", "--start", "0.65", "--end", "2.35", "--out", (dir / "ik.mot").string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = runCli(dir, {"comak", "--model", model, "--coordinates", (dir / "ik.mot").string(), "--external-loads", loads, "--reserves",
                   dataPath("dm/DM_reserve_actuators.xml"), "--out", (dir / "comak").string(), "--prefix", "slow1", "--start", "0.70", "--end",
                   "2.32", "--step", "0.01", "--muscle-force", "rigid-tendon"});
  ASSERT_EQ(r.exitCode, 0) << r.output;  // 0: every frame converged
  const std::string out = (dir / "cycles.sto").string();
  r = runCli(dir, {"cycle-kinematics", "--model", model, "--coordinates", (dir / "comak" / "slow1_values.sto").string(), "--external-loads", loads,
                   "--convergence", (dir / "comak" / "slow1_convergence.sto").string(), "--out", out});
  std::printf("%s\n", r.output.c_str());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("159 frames within the cycles, all converged"), std::string::npos);
  const myoknee::io::Table t = myoknee::io::readSto(out);
  ASSERT_EQ(t.rows(), 101);
  EXPECT_EQ(t.timeLabel, "percent");
  EXPECT_EQ(t.header.at("cycles"), "1");
  EXPECT_EQ(t.header.at("child_frame"), "/bodyset/femur_r/femur_implant");
  EXPECT_EQ(t.header.at("parent_frame"), "/bodyset/tibia_r/tibia_implant");
  // The cycle: upstream cuts slow1's first right cycle at about 0.715–2.304 s (shared data README).
  EXPECT_EQ(t.header.at("cycle_times").rfind("0.715", 0), 0u) << t.header.at("cycle_times");
  auto at = [&](const char* c, int p) { return t.data(p, t.requireColumn(std::string(c) + "_mean")); };
  // The femur's frame about 42 mm above the tibia's (ty), the AP (tx) and transverse (ry) rotation.
  EXPECT_NEAR(MYOKNEE_FIGURE("ty_mm_at_45", at("ty", 45)), 42.00, 0.05);
  EXPECT_NEAR(MYOKNEE_FIGURE("tx_mm_at_15", at("tx", 15)), -6.14, 0.05);
  EXPECT_NEAR(MYOKNEE_FIGURE("tx_mm_at_45", at("tx", 45)), -8.05, 0.05);
  EXPECT_NEAR(MYOKNEE_FIGURE("tx_mm_at_75", at("tx", 75)), 4.62, 0.05);
  EXPECT_NEAR(MYOKNEE_FIGURE("ry_deg_at_45", at("ry", 45)), -1.49, 0.05);
  EXPECT_NEAR(MYOKNEE_FIGURE("ry_deg_at_75", at("ry", 75)), 3.18, 0.05);
  EXPECT_NEAR(MYOKNEE_FIGURE("rz_deg_at_75", at("rz", 75)), -52.28, 0.1);  // flexion in swing
  double rxMax = 0;
  for (int p = 0; p < 101; ++p) rxMax = std::max(rxMax, std::abs(at("rx", p)));
  EXPECT_NEAR(MYOKNEE_FIGURE("rx_deg_largest", rxMax), 0.62, 0.05);  // varus–valgus stays within ±0.7°

  // --reversed: tibia_implant in femur_implant, the inverse pose (|t| the same; ty −41 mm at the strike).
  const std::string rev = (dir / "cycles_reversed.sto").string();
  r = runCli(dir, {"cycle-kinematics", "--model", model, "--coordinates", (dir / "comak" / "slow1_values.sto").string(), "--external-loads", loads,
                   "--reversed", "--out", rev});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const myoknee::io::Table u = myoknee::io::readSto(rev);
  EXPECT_EQ(u.header.at("child_frame"), "/bodyset/tibia_r/tibia_implant");
  double worst = 0;
  for (int p = 0; p < 101; ++p) {
    auto norm = [&](const myoknee::io::Table& x) {
      return std::hypot(x.data(p, x.requireColumn("tx_mean")), x.data(p, x.requireColumn("ty_mean")), x.data(p, x.requireColumn("tz_mean")));
    };
    worst = std::max(worst, std::abs(norm(t) - norm(u)));
  }
  EXPECT_LT(worst, 0.01);  // mm (0.007 reached): the inverse of interpolated poses vs interpolated inverses
  EXPECT_NEAR(u.data(0, u.requireColumn("ty_mean")), -41.01, 0.05);
  // An existing output is not overwritten.
  r = runCli(dir, {"cycle-kinematics", "--model", model, "--coordinates", (dir / "comak" / "slow1_values.sto").string(), "--external-loads", loads,
                   "--out", out});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  fs::remove_all(dir);
}
