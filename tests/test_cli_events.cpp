// myoknee events on DM's trials as a user runs it: the contacts, stances and cycles per foot from
// the plates of the ExternalLoads, as CSV; and `run --window` from the plates.
#include "cli_runner.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

namespace fs = std::filesystem;
using namespace myoknee::test;

namespace {

/// The rows of `csv` whose first three fields are foot,body,window.
std::vector<std::string> rowsOf(const std::string& csv, const std::string& prefix) {
  std::vector<std::string> out;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(prefix, 0) == 0) out.push_back(line);
  return out;
}

}  // namespace

TEST(CliEvents, ListsTheContactsStancesAndCyclesOfEachFoot) {
  MYOKNEE_REQUIRE_DATA("dm/trials/DM_ngait_og3_external_loads.xml");
  const fs::path dir = tempDir("cli-events");
  const std::string csv = (dir / "og3_events.csv").string();
  RunResult r = runCli(dir, {"events", "--external-loads", dataPath("dm/trials/DM_ngait_og3_external_loads.xml"), "--out", csv});
  std::printf("%s\n", r.output.c_str());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string text = readText(csv);
  EXPECT_EQ(text.rfind("foot,body,window,index,start,end,duration,peak_force\n", 0), 0u);
  EXPECT_NE(r.output.find(text), std::string::npos);  // printed as written
  // og3: the right foot on plates 2 and 3 (two stances, one cycle), the left on plate 1.
  EXPECT_EQ(rowsOf(text, "right,calcn_r,stance,").size(), 2u);
  const auto cycles = rowsOf(text, "right,calcn_r,cycle,");
  ASSERT_EQ(cycles.size(), 1u);
  EXPECT_EQ(cycles[0].rfind("right,calcn_r,cycle,1,2.477", 0), 0u) << cycles[0];
  EXPECT_NE(cycles[0].find(",3.737"), std::string::npos) << cycles[0];
  EXPECT_EQ(rowsOf(text, "left,calcn_l,stance,").size(), 1u);
  EXPECT_TRUE(rowsOf(text, "left,calcn_l,cycle,").empty());
  EXPECT_NE(r.output.find("a cycle needs two strikes of the foot on its plates"), std::string::npos);

  // An existing --out is not replaced without --overwrite; a higher threshold moves the strikes.
  r = runCli(dir, {"events", "--external-loads", dataPath("dm/trials/DM_ngait_og3_external_loads.xml"), "--out", csv});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  r = runCli(dir, {"events", "--external-loads", dataPath("dm/trials/DM_ngait_og3_external_loads.xml"), "--foot", "right", "--threshold", "100",
                   "--out", csv, "--overwrite"});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const auto high = rowsOf(readText(csv), "right,calcn_r,cycle,1,");
  ASSERT_EQ(high.size(), 1u);
  EXPECT_GT(std::stod(high[0].substr(std::string("right,calcn_r,cycle,1,").size())), 2.48);
  EXPECT_TRUE(rowsOf(readText(csv), "left,").empty());

  // --start/--end: the windows within, numbered from 1 as a study's window_index counts them.
  r = runCli(dir, {"events", "--external-loads", dataPath("dm/trials/DM_ngait_og3_external_loads.xml"), "--foot", "right", "--start", "3.5"});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(rowsOf(r.output, "right,calcn_r,stance,1,3.737").size(), 1u) << r.output;
  EXPECT_TRUE(rowsOf(r.output, "right,calcn_r,cycle,").empty()) << r.output;
}

TEST(CliEvents, TreadmillGivesEveryCycle) {
  MYOKNEE_REQUIRE_DATA("dm/trials/DM_ngait_tmf_slow1_external_loads.xml");
  const fs::path dir = tempDir("cli-events-treadmill");
  const RunResult r = runCli(dir, {"events", "--external-loads", dataPath("dm/trials/DM_ngait_tmf_slow1_external_loads.xml")});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(rowsOf(r.output, "right,calcn_r,cycle,").size(), 10u) << r.output;
  EXPECT_EQ(rowsOf(r.output, "right,calcn_r,stance,").size(), 10u) << r.output;  // the 11th strike's stance runs past the data
  EXPECT_EQ(rowsOf(r.output, "left,calcn_l,cycle,").size(), 9u) << r.output;
  EXPECT_EQ(rowsOf(r.output, "right,calcn_r,cycle,1,0.715").size(), 1u) << r.output;
}

TEST(CliEvents, AFootWithoutPlatesIsNamed) {
  MYOKNEE_REQUIRE_DATA("ps/grf/PS_ngait_og_ss1_External_Forces.xml");
  const fs::path dir = tempDir("cli-events-ps");
  const std::string xml = dataPath("ps/grf/PS_ngait_og_ss1_External_Forces.xml");
  // Only plate 1 loads the model (calcn_l); the right foot's plates are applied to ground.
  RunResult r = runCli(dir, {"events", "--external-loads", xml, "--foot", "right"});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("an ExternalForce applied to calcn_r"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("PS_ngait_og_ss1_External_Forces.xml"), std::string::npos) << r.output;
  // Both feet: the right one is a warning; the left foot's contact started before the data.
  r = runCli(dir, {"events", "--external-loads", xml});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(rowsOf(r.output, "left,calcn_l,contact,1,,0.70359").size(), 1u) << r.output;
  EXPECT_TRUE(rowsOf(r.output, "left,calcn_l,stance,").empty());
  EXPECT_NE(r.output.find("(before the data)"), std::string::npos) << r.output;
  // A threshold above the foot's peak: it never loads its plate.
  r = runCli(dir, {"events", "--external-loads", xml, "--foot", "left", "--threshold", "5000"});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("left foot (calcn_l): the foot never loads its plates"), std::string::npos) << r.output;

  // run --window from the plates: ss1's left stance has no strike in the GRF file.
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  r = runCli(dir, {"run", "--model", dataPath("ps/models/GC5.osim"), "--coordinates", dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot"),
                   "--external-loads", xml, "--grf", dataPath("ps/grf/PS_ngait_og_ss1_kinetics.mot"), "--body-weight", "735.75", "--knee-joint",
                   "walker_knee_l", "--window", "stance", "--out", (dir / "run").string()});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("left foot (calcn_l): 0 stance windows"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("offs 0.7036"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "run"));
  r = runCli(dir, {"run", "--model", dataPath("ps/models/GC5.osim"), "--coordinates", dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot"),
                   "--external-loads", xml, "--body-weight", "735.75", "--knee-joint", "walker_knee_l", "--window-index", "2", "--out",
                   (dir / "run").string()});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("go with --window"), std::string::npos) << r.output;
}
