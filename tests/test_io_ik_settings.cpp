// IK setup and task set files: the real COMAK settings, a plain InverseKinematicsTool, bad input.
#include "myoknee/error.h"
#include "myoknee/io/ik_settings.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <fstream>

using namespace myoknee;

namespace {

std::string write(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  const auto p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

}  // namespace

TEST(IkSettings, ReadsComakSettings) {
  MYOKNEE_REQUIRE_DATA("jam-walking/reference/inputs/comak_inverse_kinematics_settings.xml");
  const std::string path = test::dataPath("jam-walking/reference/inputs/comak_inverse_kinematics_settings.xml");
  const io::IKSettings s = io::readIKSettings(path);
  EXPECT_EQ(s.tool, "COMAKInverseKinematicsTool");
  EXPECT_EQ(s.markerFile, "../../../models/lenhart2015/motion_data/overground_17.trc");
  EXPECT_EQ(s.markerPath, (std::filesystem::path(path).parent_path() / s.markerFile).lexically_normal().string());
  EXPECT_TRUE(s.coordinateFile.empty());  // "Unassigned"
  ASSERT_TRUE(s.timeRange);
  EXPECT_DOUBLE_EQ((*s.timeRange)[1], 2.36);
  EXPECT_DOUBLE_EQ(s.accuracy, 1e-5);
  EXPECT_TRUE(std::isinf(s.constraintWeight));
  EXPECT_EQ(s.tasks.markers.size(), 46u);
  EXPECT_EQ(s.tasks.markers[0].name, "R_HJC");
  EXPECT_EQ(s.tasks.markers[0].weight, 0.0);
  EXPECT_EQ(s.tasks.markers[2].name, "S2");
  EXPECT_EQ(s.tasks.markers[2].weight, 10.0);
  EXPECT_EQ(s.secondaryCoupledCoordinate, "knee_flex_r");
  EXPECT_EQ(s.secondaryCoordinates.size(), 11u);
  EXPECT_EQ(s.resultsPrefix, "walking");
  EXPECT_TRUE(s.performInverseKinematics);
  EXPECT_EQ(s.secondaryConstraintFunctionPath,
            (std::filesystem::path(path).parent_path() / "../results/comak-inverse-kinematics/secondary_coordinate_constraint_functions.xml")
                .lexically_normal().string());
  // Every setting not applied is named, with its line: COMAK's forward simulation (replaced by
  // passive-flexion), the constrained model file, the accuracy, the visualizer.
  auto noted = [&](const std::string& element) {
    for (const auto& n : s.notes)
      if (n.find(element) != std::string::npos && n.find("(line ") != std::string::npos) return true;
    return false;
  };
  for (const char* e : {"perform_secondary_constraint_sim", "secondary_constraint_sim_sweep_time", "secondary_coupled_coordinate_stop_value",
                        "constraint_function_num_interpolation_points", "constrained_model_file", "ik_accuracy", "use_visualizer", "verbose"})
    EXPECT_TRUE(noted(e)) << e;
  EXPECT_FALSE(noted("ik_constraint_weight"));  // Inf: applied (couplers exact)
  EXPECT_FALSE(noted("report_marker_locations"));  // false: nothing to write
  EXPECT_EQ(s.notes.size(), 13u);
}

TEST(IkSettings, AnUnknownElementIsAnErrorNamingIt) {
  const auto dir = test::tempDir("ik-settings-unknown");
  const std::string p = write(dir, "comak_ik.xml", R"(<OpenSimDocument Version="40000"><COMAKInverseKinematicsTool>
      <secondary_coupled_coordinate>/jointset/knee_r/knee_flex_r</secondary_coupled_coordinate>
      <secondary_sweep_speed>3</secondary_sweep_speed></COMAKInverseKinematicsTool></OpenSimDocument>)");
  try {
    io::readIKSettings(p);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("secondary_sweep_speed"), std::string::npos) << m;
    EXPECT_NE(m.find("line 3"), std::string::npos) << m;
    EXPECT_NE(m.find("unknown element of COMAKInverseKinematicsTool"), std::string::npos) << m;
  }
  // A COMAK-only element in a plain InverseKinematicsTool is unknown there.
  const std::string q = write(dir, "ik.xml", R"(<OpenSimDocument><InverseKinematicsTool><secondary_coordinates>a</secondary_coordinates></InverseKinematicsTool></OpenSimDocument>)");
  EXPECT_THROW(io::readIKSettings(q), InputError);
}

TEST(IkSettings, SecondaryCouplersAcceptPathsAndNamesAndCheckTheJoint) {
  const auto dir = test::tempDir("ik-settings-couplers");
  auto spec = [] {
    model::ModelSpec m;
    m.name = "toy";
    for (const char* c : {"knee_flex_r", "knee_add_r", "knee_tx_r"}) m.coordinates.push_back({c, "knee_r"});
    m.coordinates.push_back({"pf_flex_r", "pf_r"});
    return m;
  };
  const std::string spline = "<x>0 1 2</x><y>0 0.1 0.3</y>";
  const std::string fns = write(dir, "f.xml", "<OpenSimDocument><FunctionSet><objects><SimmSpline name=\"/jointset/knee_r/knee_add_r\">" + spline +
                                "</SimmSpline><SimmSpline name=\"pf_flex_r\">" + spline + "</SimmSpline></objects></FunctionSet></OpenSimDocument>");
  model::ModelSpec all = spec();
  io::addSecondaryCouplers(fns, "/jointset/knee_r/knee_flex_r", all);
  ASSERT_EQ(all.couplers.size(), 2u);
  EXPECT_EQ(all.couplers[0].dependentCoordinate, "knee_add_r");
  EXPECT_EQ(all.couplers[1].dependentCoordinate, "pf_flex_r");
  EXPECT_EQ(all.couplers[1].independentCoordinates, std::vector<std::string>{"knee_flex_r"});
  // Only the listed coordinates; one listed without a function is an error naming both spellings.
  model::ModelSpec listed = spec();
  io::addSecondaryCouplers(fns, "knee_flex_r", listed, {"/jointset/pf_r/pf_flex_r"});
  ASSERT_EQ(listed.couplers.size(), 1u);
  EXPECT_EQ(listed.couplers[0].dependentCoordinate, "pf_flex_r");
  model::ModelSpec missing = spec();
  try {
    io::addSecondaryCouplers(fns, "knee_flex_r", missing, {"knee_tx_r"});
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/jointset/knee_r/knee_tx_r"), std::string::npos) << e.what();
  }
  // A path through the wrong joint, an unknown independent coordinate.
  const std::string wrong = write(dir, "w.xml", "<OpenSimDocument><FunctionSet><objects><SimmSpline name=\"/jointset/pf_r/knee_add_r\">" + spline +
                                  "</SimmSpline></objects></FunctionSet></OpenSimDocument>");
  model::ModelSpec w = spec();
  EXPECT_THROW(io::addSecondaryCouplers(wrong, "knee_flex_r", w), InputError);
  model::ModelSpec u = spec();
  EXPECT_THROW(io::addSecondaryCouplers(fns, "hip_flex_r", u), InputError);
}

TEST(IkSettings, ReadsPlainToolWithCoordinateTasksAndTaskFile) {
  const auto dir = test::tempDir("ik-settings");
  write(dir, "tasks.xml", R"(<OpenSimDocument Version="40000"><IKTaskSet name="t"><objects>
      <IKMarkerTask name="A"><apply>true</apply><weight>2</weight></IKMarkerTask>
      <IKCoordinateTask name="knee"><apply>false</apply><weight>3</weight><value_type>manual_value</value_type><value>12.5</value></IKCoordinateTask>
      <IKCoordinateTask name="hip"><value_type>from_file</value_type></IKCoordinateTask>
    </objects></IKTaskSet></OpenSimDocument>)");
  const std::string setup = write(dir, "setup.xml", R"(<OpenSimDocument Version="40000"><InverseKinematicsTool name="ik">
      <model_file>m.osim</model_file><marker_file>/abs/t.trc</marker_file><coordinate_file>q.mot</coordinate_file>
      <output_motion_file>out.mot</output_motion_file><time_range> 0.5 1.5</time_range><accuracy>1e-6</accuracy>
      <constraint_weight>20</constraint_weight><IKTaskSet file="tasks.xml"/></InverseKinematicsTool></OpenSimDocument>)");
  const io::IKSettings s = io::readIKSettings(setup);
  EXPECT_EQ(s.modelPath, (dir / "m.osim").lexically_normal().string());
  EXPECT_EQ(s.markerPath, "/abs/t.trc");
  EXPECT_EQ(s.outputMotionPath, (dir / "out.mot").lexically_normal().string());
  EXPECT_DOUBLE_EQ(s.accuracy, 1e-6);
  EXPECT_DOUBLE_EQ(s.constraintWeight, 20);
  ASSERT_EQ(s.tasks.markers.size(), 1u);
  EXPECT_EQ(s.tasks.markers[0].weight, 2.0);
  ASSERT_EQ(s.tasks.coordinates.size(), 2u);
  EXPECT_FALSE(s.tasks.coordinates[0].apply);
  EXPECT_EQ(s.tasks.coordinates[0].valueType, io::IKCoordinateTask::ValueType::ManualValue);
  EXPECT_DOUBLE_EQ(s.tasks.coordinates[0].value, 12.5);
  EXPECT_EQ(s.tasks.coordinates[1].valueType, io::IKCoordinateTask::ValueType::FromFile);
  EXPECT_EQ(s.tasks.coordinates[1].weight, 1.0);
}

TEST(IkSettings, BadInputNamesTheProblem) {
  const auto dir = test::tempDir("ik-settings-bad");
  auto expectError = [&](const std::string& body, const std::string& needle) {
    const std::string p = write(dir, "bad.xml", "<OpenSimDocument>" + body + "</OpenSimDocument>");
    try {
      io::readIKSettings(p);
      ADD_FAILURE() << "expected InputError for " << body;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectError("<Model/>", "InverseKinematicsTool");
  expectError("<InverseKinematicsTool><time_range>2 1</time_range></InverseKinematicsTool>", "time_range");
  expectError("<InverseKinematicsTool><accuracy>-1</accuracy></InverseKinematicsTool>", "accuracy");
  expectError("<InverseKinematicsTool><IKTaskSet><objects><IKMarkerTask name=\"A\"><weight>x</weight></IKMarkerTask></objects></IKTaskSet></InverseKinematicsTool>", "weight");
  expectError("<InverseKinematicsTool><IKTaskSet><objects><IKMarkerTask><weight>1</weight></IKMarkerTask></objects></IKTaskSet></InverseKinematicsTool>", "name");
  expectError("<InverseKinematicsTool><IKTaskSet><objects><IKCoordinateTask name=\"q\"><value_type>guess</value_type></IKCoordinateTask></objects></IKTaskSet></InverseKinematicsTool>", "value_type");
  EXPECT_THROW(io::readIKSettings((dir / "missing.xml").string()), InputError);
}
