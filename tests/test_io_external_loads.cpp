// Tests of the ExternalLoads reader (OpenSim 3 and 4 formats) and its column checks.
#include "myoknee/error.h"
#include "myoknee/io/external_loads.h"

#include "shared_data.h"

#include <gtest/gtest.h>

#include <fstream>

using myoknee::test::writeText;

namespace {

using myoknee::InputError;
using myoknee::io::ExternalLoads;
using myoknee::io::readExternalLoads;
namespace fs = std::filesystem;
// The labels of a force's three columns, for readable comparisons.
std::vector<std::string> labelsOf(const ExternalLoads& l, const std::array<int, 3>& c) {
  std::vector<std::string> out;
  for (int i : c) out.push_back(i >= 0 ? l.data.labels[i] : "-");
  return out;
}

// Expects readExternalLoads to throw an InputError whose message contains every piece.
void expectError(const std::string& xml, const std::vector<std::string>& pieces,
                 const std::optional<std::string>& grf = std::nullopt) {
  try {
    readExternalLoads(xml, grf);
    FAIL() << "expected InputError for " << xml;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const auto& p : pieces) EXPECT_NE(msg.find(p), std::string::npos) << "missing \"" << p << "\" in: " << msg;
  }
}

// A small version=1 force file with one plate: force, point and torque columns.
const char* kPlateSto =
    "plate.mot\nversion=1\nnRows=3\nnColumns=10\ninDegrees=no\nendheader\n"
    "time\tp1_vx\tp1_vy\tp1_vz\tp1_px\tp1_py\tp1_pz\tp1_torque_x\tp1_torque_y\tp1_torque_z\n"
    "0.0\t1\t2\t3\t0.1\t0\t0.2\t0\t5\t0\n"
    "0.1\t1\t2\t3\t0.1\t0\t0.2\t0\t5\t0\n"
    "0.2\t1\t2\t3\t0.1\t0\t0.2\t0\t5\t0\n";

std::string externalForce(const std::string& name, const std::string& torque = "p1_torque",
                          const std::string& extra = "") {
  return "<ExternalForce name=\"" + name + "\">" + extra +
         "<applied_to_body>calcn_r</applied_to_body>"
         "<force_expressed_in_body>ground</force_expressed_in_body>"
         "<point_expressed_in_body>ground</point_expressed_in_body>"
         "<force_identifier>p1_v</force_identifier><point_identifier>p1_p</point_identifier>"
         "<torque_identifier>" + torque + "</torque_identifier></ExternalForce>";
}

// ---------------------------------------------------------------------------------------------
// Hand-written files

TEST(IoExternalLoads, RootElementWithoutOpenSimDocument) {
  const auto dir = myoknee::test::tempDir("loads-root");
  writeText(dir / "plate.mot", kPlateSto);
  const std::string xml = (dir / "loads.xml").string();
  writeText(xml, "<ExternalLoads name=\"el\"><objects>" + externalForce("right") +
                     "</objects><datafile>plate.mot</datafile></ExternalLoads>");
  const ExternalLoads l = readExternalLoads(xml);
  EXPECT_EQ(l.name, "el");
  EXPECT_EQ(l.version, 0);
  ASSERT_EQ(l.forces.size(), 1u);
  const auto& f = l.forces[0];
  EXPECT_EQ(f.name, "right");
  EXPECT_EQ(f.appliedToBody, "calcn_r");
  EXPECT_TRUE(f.hasPoint());
  EXPECT_TRUE(f.hasTorque());
  EXPECT_EQ(labelsOf(l, f.forceColumns), (std::vector<std::string>{"p1_vx", "p1_vy", "p1_vz"}));
  EXPECT_EQ(labelsOf(l, f.pointColumns), (std::vector<std::string>{"p1_px", "p1_py", "p1_pz"}));
  // "p1_torque" names columns p1_torque_x/_y/_z (OpenSim 3 style identifiers).
  EXPECT_EQ(labelsOf(l, f.torqueColumns), (std::vector<std::string>{"p1_torque_x", "p1_torque_y", "p1_torque_z"}));
  EXPECT_EQ(l.data.rows(), 3);
  EXPECT_EQ(l.data.data(1, f.torqueColumns[1]), 5.0);
  EXPECT_TRUE(l.warnings.empty());
  EXPECT_EQ(l.lowpassCutoffForLoadKinematics, -1);
}

TEST(IoExternalLoads, NestedInsideAToolSetup) {
  const auto dir = myoknee::test::tempDir("loads-nested");
  writeText(dir / "plate.mot", kPlateSto);
  const std::string xml = (dir / "setup.xml").string();
  writeText(xml, "<OpenSimDocument Version=\"40000\"><AnalyzeTool name=\"a\"><ExternalLoads><objects>" +
                     externalForce("right", "p1_torque_") +
                     "</objects><datafile>plate.mot</datafile>"
                     "<lowpass_cutoff_frequency_for_load_kinematics> 6 </lowpass_cutoff_frequency_for_load_kinematics>"
                     "</ExternalLoads></AnalyzeTool></OpenSimDocument>");
  const ExternalLoads l = readExternalLoads(xml);
  EXPECT_EQ(l.version, 40000);
  ASSERT_EQ(l.forces.size(), 1u);
  EXPECT_EQ(labelsOf(l, l.forces[0].torqueColumns),
            (std::vector<std::string>{"p1_torque_x", "p1_torque_y", "p1_torque_z"}));
  EXPECT_EQ(l.lowpassCutoffForLoadKinematics, 6);
}

TEST(IoExternalLoads, MissingColumnNamesXmlForceAndColumn) {
  const auto dir = myoknee::test::tempDir("loads-missing-column");
  writeText(dir / "plate.mot", kPlateSto);
  const std::string xml = (dir / "loads.xml").string();
  writeText(xml, "<OpenSimDocument Version=\"40000\"><ExternalLoads><objects>" + externalForce("left", "p2_torque_") +
                     "</objects><datafile>plate.mot</datafile></ExternalLoads></OpenSimDocument>");
  expectError(xml, {xml, "ExternalForce \"left\"", "<torque_identifier>", "\"p2_torque_x\""});
}

TEST(IoExternalLoads, DisabledForceIsKeptButNotChecked) {
  const auto dir = myoknee::test::tempDir("loads-disabled");
  writeText(dir / "plate.mot", kPlateSto);
  const std::string xml = (dir / "loads.xml").string();
  writeText(xml, "<OpenSimDocument Version=\"20302\"><ExternalLoads><objects>" + externalForce("on") +
                     externalForce("off", "p9_torque", "<isDisabled>true</isDisabled>") +
                     "</objects><datafile>plate.mot</datafile></ExternalLoads></OpenSimDocument>");
  const ExternalLoads l = readExternalLoads(xml);
  ASSERT_EQ(l.forces.size(), 2u);
  EXPECT_TRUE(l.forces[0].enabled);
  EXPECT_FALSE(l.forces[1].enabled);
  EXPECT_EQ(l.forces[1].torqueColumns[0], -1);
}

TEST(IoExternalLoads, EmptyOrMissingDatafileNamesTheElement) {
  const auto dir = myoknee::test::tempDir("loads-no-datafile");
  const std::string xml = (dir / "loads.xml").string();
  writeText(xml, "<OpenSimDocument><ExternalLoads><objects>" + externalForce("a") +
                     "</objects><datafile> </datafile></ExternalLoads></OpenSimDocument>");
  expectError(xml, {xml, "<datafile>", "empty"});
  writeText(xml, "<OpenSimDocument><ExternalLoads><objects>" + externalForce("a") +
                     "</objects><datafile>Unassigned</datafile></ExternalLoads></OpenSimDocument>");
  expectError(xml, {xml, "<datafile>"});
  writeText(xml, "<OpenSimDocument><ExternalLoads><objects>" + externalForce("a") +
                     "</objects></ExternalLoads></OpenSimDocument>");
  expectError(xml, {xml, "<datafile>", "missing"});
  writeText(xml, "<OpenSimDocument><ExternalLoads><objects>" + externalForce("a") +
                     "</objects><datafile>nowhere.mot</datafile></ExternalLoads></OpenSimDocument>");
  expectError(xml, {xml, "<datafile>", "nowhere.mot", "not found"});
}

TEST(IoExternalLoads, GrfOverrideReplacesTheDatafile) {
  const auto dir = myoknee::test::tempDir("loads-override");
  fs::create_directories(dir / "other");
  writeText(dir / "other" / "mine.mot", kPlateSto);
  const std::string xml = (dir / "loads.xml").string();
  writeText(xml, "<OpenSimDocument><ExternalLoads><objects>" + externalForce("a") +
                     "</objects><datafile>gone.mot</datafile></ExternalLoads></OpenSimDocument>");
  const std::string grf = (dir / "other" / "mine.mot").string();
  const ExternalLoads l = readExternalLoads(xml, grf);
  EXPECT_EQ(l.dataFile, grf);
  EXPECT_EQ(l.data.rows(), 3);
  // Without a datafile element at all, the override still serves.
  writeText(xml, "<OpenSimDocument><ExternalLoads><objects>" + externalForce("a") + "</objects></ExternalLoads></OpenSimDocument>");
  EXPECT_EQ(readExternalLoads(xml, grf).dataFile, grf);
  // A missing override file is named.
  expectError(xml, {(dir / "nope.mot").string(), "not found"}, (dir / "nope.mot").string());
}

TEST(IoExternalLoads, WindowsPathResolvesBesideTheXmlWithAWarning) {
  const auto dir = myoknee::test::tempDir("loads-windows");
  writeText(dir / "plate.mot", kPlateSto);
  const std::string xml = (dir / "loads.xml").string();
  writeText(xml, "<OpenSimDocument Version=\"20302\"><ExternalLoads><objects>" + externalForce("a") +
                     "</objects><datafile>D:\\data\\trial 1\\plate.mot</datafile>"
                     "<external_loads_model_kinematics_file>D:\\data\\ik.mot</external_loads_model_kinematics_file>"
                     "</ExternalLoads></OpenSimDocument>");
  const ExternalLoads l = readExternalLoads(xml);
  EXPECT_EQ(fs::path(l.dataFile), (dir / "plate.mot").lexically_normal());
  ASSERT_EQ(l.warnings.size(), 1u);
  EXPECT_NE(l.warnings[0].find("D:\\data\\trial 1\\plate.mot"), std::string::npos) << l.warnings[0];
  EXPECT_EQ(l.kinematicsFile, "D:\\data\\ik.mot");
}

TEST(IoExternalLoads, BadXmlAndForceWithoutIdentifiers) {
  const auto dir = myoknee::test::tempDir("loads-bad");
  const std::string xml = (dir / "loads.xml").string();
  writeText(xml, "<OpenSimDocument><ExternalLoads><objects>");
  expectError(xml, {xml, "line 1", "not well-formed XML"});
  writeText(xml, "<OpenSimDocument><Model/></OpenSimDocument>");
  expectError(xml, {xml, "<ExternalLoads>"});
  writeText(xml, "<ExternalLoads><objects><ExternalForce name=\"z\"><applied_to_body>b</applied_to_body>"
                 "<force_identifier>Unassigned</force_identifier></ExternalForce></objects></ExternalLoads>");
  expectError(xml, {xml, "ExternalForce \"z\"", "force_identifier"});
  expectError((dir / "absent.xml").string(), {(dir / "absent.xml").string(), "not found"});
}

// ---------------------------------------------------------------------------------------------
// Shared data

TEST(IoExternalLoadsData, JamWalkingOpenSim4) {
  MYOKNEE_REQUIRE_DATA("jam-walking/motion/overground_17_ext_loads.xml");
  const ExternalLoads l = readExternalLoads(myoknee::test::dataPath("jam-walking/motion/overground_17_ext_loads.xml"));
  EXPECT_EQ(l.version, 40000);
  ASSERT_EQ(l.forces.size(), 3u);
  EXPECT_EQ(l.forces[0].appliedToBody, "calcn_l");
  EXPECT_EQ(l.forces[1].appliedToBody, "calcn_r");
  EXPECT_EQ(l.forces[2].appliedToBody, "calcn_l");
  EXPECT_EQ(labelsOf(l, l.forces[1].torqueColumns),
            (std::vector<std::string>{"ground_torque_2_x", "ground_torque_2_y", "ground_torque_2_z"}));
  EXPECT_EQ(l.data.rows(), 5150);
  EXPECT_TRUE(l.kinematicsFile.empty());
  EXPECT_EQ(l.lowpassCutoffForLoadKinematics, -1);
  EXPECT_TRUE(l.warnings.empty());
}

TEST(IoExternalLoadsData, DmOvergroundTorqueColumnsOutOfFileOrder) {
  MYOKNEE_REQUIRE_DATA("dm/trials/DM_ngait_og1_external_loads.xml");
  const ExternalLoads l = readExternalLoads(myoknee::test::dataPath("dm/trials/DM_ngait_og1_external_loads.xml"));
  ASSERT_EQ(l.forces.size(), 3u);
  EXPECT_EQ(l.forces[0].appliedToBody, "calcn_r");
  EXPECT_EQ(l.forces[1].appliedToBody, "calcn_l");
  // The file stores ground_torque_1_z before _x and _y: columns are matched by name, in x y z order.
  EXPECT_EQ(labelsOf(l, l.forces[0].torqueColumns),
            (std::vector<std::string>{"ground_torque_1_x", "ground_torque_1_y", "ground_torque_1_z"}));
  EXPECT_EQ(l.data.rows(), 3809);
  EXPECT_NEAR(l.data.time.front(), 0.750833, 1e-12);
}

TEST(IoExternalLoadsData, DmBouncyMomentIdentifiers) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_grf_Setup.xml");
  const ExternalLoads l = readExternalLoads(myoknee::test::dataPath("dm-bouncy/trial/DM_bouncy1_1_grf_Setup.xml"));
  ASSERT_EQ(l.forces.size(), 3u);
  EXPECT_EQ(l.forces[0].name, "left");
  EXPECT_EQ(l.forces[0].appliedToBody, "calcn_l");
  EXPECT_EQ(l.forces[2].appliedToBody, "calcn_r");
  EXPECT_TRUE(l.forces[0].dataSourceName.empty());
  EXPECT_EQ(labelsOf(l, l.forces[0].torqueColumns),
            (std::vector<std::string>{"ground_moment_1_mx", "ground_moment_1_my", "ground_moment_1_mz"}));
  EXPECT_EQ(l.data.rows(), 97);
}

TEST(IoExternalLoadsData, PsOpenSim3WithWindowsPaths) {
  for (const char* trial : {"ss1", "ss3", "ss8", "ss9", "ss11"}) {
    const std::string rel = std::string("ps/grf/PS_ngait_og_") + trial + "_External_Forces.xml";
    MYOKNEE_REQUIRE_DATA(rel);
    SCOPED_TRACE(rel);
    const ExternalLoads l = readExternalLoads(myoknee::test::dataPath(rel));
    EXPECT_EQ(l.version, 20302);
    EXPECT_EQ(fs::path(l.dataFile).filename().string(), std::string("PS_ngait_og_") + trial + "_kinetics.mot");
    EXPECT_EQ(fs::path(l.dataFile).parent_path(), fs::path(myoknee::test::dataPath("ps/grf")));
    EXPECT_EQ(l.warnings.size(), 1u);
    EXPECT_NE(l.kinematicsFile.find(std::string("PS_ngait_og_") + trial + "_kinematics.mot"), std::string::npos);
    EXPECT_EQ(l.lowpassCutoffForLoadKinematics, 6);
    ASSERT_EQ(l.forces.size(), 3u);
    EXPECT_EQ(l.forces[0].name, "GRF1");
    EXPECT_EQ(l.forces[0].appliedToBody, "calcn_l");
    EXPECT_EQ(l.forces[1].appliedToBody, "ground");
    EXPECT_TRUE(l.forces[0].enabled);
    EXPECT_TRUE(l.forces[0].dataSourceName.empty());  // "Unassigned"
    EXPECT_EQ(labelsOf(l, l.forces[0].forceColumns),
              (std::vector<std::string>{"1_ground_force_vx", "1_ground_force_vy", "1_ground_force_vz"}));
    EXPECT_EQ(labelsOf(l, l.forces[0].torqueColumns),
              (std::vector<std::string>{"1_ground_torque_x", "1_ground_torque_y", "1_ground_torque_z"}));
  }
}

TEST(IoExternalLoadsData, PsKineticsRowCount) {
  MYOKNEE_REQUIRE_DATA("ps/grf/PS_ngait_og_ss1_External_Forces.xml");
  const ExternalLoads l = readExternalLoads(myoknee::test::dataPath("ps/grf/PS_ngait_og_ss1_External_Forces.xml"));
  EXPECT_EQ(l.data.rows(), 1320);
  EXPECT_EQ(l.data.name, "PS_ngait_og_ss1_kinetics.mot");
}

}  // namespace

TEST(WriteExternalLoads, RoundTripThroughTheReader) {
  using namespace myoknee::io;
  const auto dir = myoknee::test::tempDir("extloads-write");
  ExternalLoads loads;
  ExternalForceSpec f;
  f.name = "right";
  f.appliedToBody = "calcn_r";
  f.forceIdentifier = "ground_force_v";
  f.pointIdentifier = "ground_force_p";
  f.torqueIdentifier = "ground_torque_";
  loads.forces = {f};
  loads.data.name = "grf";
  loads.data.labels = {"ground_force_vx", "ground_force_vy", "ground_force_vz", "ground_force_px", "ground_force_py",
                       "ground_force_pz", "ground_torque_x", "ground_torque_y", "ground_torque_z"};
  loads.data.time = {0.0, 0.01};
  loads.data.data = Eigen::MatrixXd::Constant(2, 9, 1.5);
  writeSto(loads.data, (dir / "grf.mot").string());
  writeExternalLoads(loads, (dir / "loads.xml").string(), "grf.mot");
  const ExternalLoads back = readExternalLoads((dir / "loads.xml").string());
  ASSERT_EQ(back.forces.size(), 1u);
  EXPECT_EQ(back.forces[0].appliedToBody, "calcn_r");
  EXPECT_EQ(back.forces[0].torqueColumns[2], 8);
  EXPECT_EQ(back.data.rows(), 2);
}
