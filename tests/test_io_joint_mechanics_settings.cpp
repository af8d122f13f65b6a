// JointMechanicsTool settings files (OpenSim 4.6 and 4.0 layouts): every element mapped or named as
// not applying; unknown elements and values myoknee cannot honour are errors.
#include "myoknee/io/joint_mechanics_settings.h"

#include "shared_data.h"

#include <gtest/gtest.h>

using namespace myoknee;

namespace {

bool hasNote(const io::JointMechanicsToolSettings& s, const std::string& piece) {
  for (const auto& n : s.notes)
    if (n.find(piece) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(JointMechanicsSettings, ReadsTheSeedAuthorsSettings) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/reference-comak/inputs/joint_mechanics_settings.xml");
  const io::JointMechanicsToolSettings s =
      io::readJointMechanicsSettings(test::dataPath("dm-bouncy/reference-comak/inputs/joint_mechanics_settings.xml"));
  EXPECT_EQ(s.statesFile, "./results/comak/walking_states.sto");  // input_states_file (4.6)
  EXPECT_EQ(s.resultsBasename, "walking");
  EXPECT_DOUBLE_EQ(s.stopTime, 0.8);
  EXPECT_TRUE(s.normalizeToCycle);
  EXPECT_TRUE(s.contacts.all);
  EXPECT_TRUE(s.ligaments.none());
  EXPECT_TRUE(s.muscles.none());
  EXPECT_EQ(s.outputFrame, "/bodyset/tibia_proximal_r");
  EXPECT_FALSE(s.writeVtpFiles);
  // What does not apply is named: the states file, normalisation, the ForceReporter.
  EXPECT_TRUE(hasNote(s, "input_states_file is not read"));
  EXPECT_TRUE(hasNote(s, "normalize_to_cycle is not applied"));
  EXPECT_TRUE(hasNote(s, "ForceReporter"));
  EXPECT_TRUE(hasNote(s, "line "));
}

TEST(JointMechanicsSettings, ReadsJamWalkingsOpenSim40Layout) {
  MYOKNEE_REQUIRE_DATA("jam-walking/reference/inputs/joint_mechanics_settings.xml");
  const io::JointMechanicsToolSettings s =
      io::readJointMechanicsSettings(test::dataPath("jam-walking/reference/inputs/joint_mechanics_settings.xml"));
  EXPECT_EQ(s.statesFile, "../results/comak/walking_states.sto");  // states_file (4.0)
  EXPECT_TRUE(s.contacts.all);
  EXPECT_TRUE(s.ligaments.all);
  EXPECT_EQ(s.outputFrame, "ground");  // output_frame / output_origin
  EXPECT_TRUE(s.writeVtpFiles);
  EXPECT_TRUE(hasNote(s, "write_h5_file"));
  EXPECT_TRUE(hasNote(s, "attached_geometry_bodies"));
  EXPECT_TRUE(hasNote(s, "muscles:"));
}

TEST(JointMechanicsSettings, ListsSelectComponentsByName) {
  const auto dir = test::tempDir("jm-settings");
  test::writeText(dir / "list.xml",
                  "<OpenSimDocument><JointMechanicsTool>\n<contacts>/forceset/tf_contact_Med /forceset/pf_contact</contacts>\n"
                  "<ligaments>/forceset/MCLd1</ligaments>\n<ligament_outputs>all</ligament_outputs>\n"
                  "<output_position_frame>/bodyset/tibia_proximal_r</output_position_frame>\n</JointMechanicsTool></OpenSimDocument>");
  const io::JointMechanicsToolSettings s = io::readJointMechanicsSettings((dir / "list.xml").string());
  EXPECT_FALSE(s.contacts.all);
  EXPECT_EQ(s.contacts.names, (std::vector<std::string>{"tf_contact_Med", "pf_contact"}));
  EXPECT_EQ(s.ligaments.names, (std::vector<std::string>{"MCLd1"}));
  EXPECT_EQ(s.outputFrame, "/bodyset/tibia_proximal_r");  // orientation follows the position frame
  // contact_outputs none: no contact table.
  test::writeText(dir / "none.xml", "<OpenSimDocument><JointMechanicsTool><contact_outputs>none</contact_outputs></JointMechanicsTool></OpenSimDocument>");
  EXPECT_TRUE(io::readJointMechanicsSettings((dir / "none.xml").string()).contacts.none());
}

TEST(JointMechanicsSettings, UnknownElementsAndUnsupportedValuesAreErrors) {
  const auto dir = test::tempDir("jm-settings-bad");
  const auto bad = [&](const std::string& name, const std::string& body, std::vector<std::string> pieces) {
    test::writeText(dir / name, "<OpenSimDocument><JointMechanicsTool>\n<contacts>all</contacts>\n" + body + "\n</JointMechanicsTool></OpenSimDocument>");
    pieces.insert(pieces.begin(), name);
    test::expectInputError([&] { io::readJointMechanicsSettings((dir / name).string()); }, pieces);
  };
  bad("unknown.xml", "<contact_outputz>all</contact_outputz>", {"contact_outputz", "line 3", "unknown element of JointMechanicsTool"});
  bad("outputs.xml", "<contact_outputs>total_contact_force</contact_outputs>", {"contact_outputs", "'all' or 'none'"});
  bad("properties.xml", "<contact_mesh_properties>thickness</contact_mesh_properties>", {"contact_mesh_properties", "'none'"});
  bad("frames.xml", "<output_position_frame>ground</output_position_frame><output_orientation_frame>/bodyset/tibia_r</output_orientation_frame>",
      {"the same frame for position and orientation", "/bodyset/tibia_r"});
  bad("analysis.xml", "<AnalysisSet><objects><Kinematics name=\"k\"/></objects></AnalysisSet>", {"Kinematics", "only a ForceReporter"});
  bad("bool.xml", "<write_vtp_files>maybe</write_vtp_files>", {"write_vtp_files", "true or false"});
  test::writeText(dir / "other.xml", "<OpenSimDocument><COMAKTool/></OpenSimDocument>");
  test::expectInputError([&] { io::readJointMechanicsSettings((dir / "other.xml").string()); }, {"other.xml", "JointMechanicsTool"});
}
