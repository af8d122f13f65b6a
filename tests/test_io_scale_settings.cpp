// ScaleTool setup files (io/scale_settings.h): the ps setup as OpenSim wrote it, bad inputs, ScaleSet files.
#include "myoknee/io/scale_settings.h"

#include "shared_data.h"

#include "myoknee/error.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace myoknee::io {
namespace {

namespace fs = std::filesystem;

TEST(ScaleSettings, ReadsThePsSetup) {
  MYOKNEE_REQUIRE_DATA("ps/models/SetupScaling.xml");
  const ScaleSettings s = readScaleSettings(test::dataPath("ps/models/SetupScaling.xml"));
  EXPECT_EQ(s.name, "Rajagopalworkshop-scaled");
  EXPECT_DOUBLE_EQ(s.mass, 75.0);
  EXPECT_TRUE(s.modelPath.empty());  // Unassigned
  ASSERT_EQ(s.scalingOrder.size(), 2u);
  EXPECT_EQ(s.scalingOrder[0], ScaleSettings::Step::Measurements);
  EXPECT_EQ(s.scalingOrder[1], ScaleSettings::Step::ManualScale);
  ASSERT_EQ(s.measurements.size(), 5u);
  EXPECT_EQ(s.measurements[2].name, "femur");
  ASSERT_EQ(s.measurements[2].markerPairs.size(), 2u);
  EXPECT_EQ(s.measurements[2].markerPairs[1][1], "RKneeMedial");
  ASSERT_EQ(s.measurements[4].bodies.size(), 6u);
  EXPECT_TRUE(s.measurements[4].bodies[0].axes[0] && s.measurements[4].bodies[0].axes[1] && s.measurements[4].bodies[0].axes[2]);
  ASSERT_EQ(s.manualScales.size(), 2u);
  EXPECT_FALSE(s.manualScales[0].apply);
  EXPECT_DOUBLE_EQ(s.manualScales[0].factors[1], 1.03);
  EXPECT_TRUE(s.preserveMassDistribution);
  EXPECT_DOUBLE_EQ(s.scalerTimeRange[1], 5.8);
  EXPECT_DOUBLE_EQ(s.placerTimeRange[0], 1.0);
  EXPECT_EQ(s.tasks.markers.size(), 49u);
  EXPECT_EQ(fs::path(s.placerMarkerPath).filename(), "Static_for_scaling.trc");
  EXPECT_EQ(s.notes.size(), 3u);  // height, age, notes
}

/// A minimal setup with `inner` inside <ScaleTool>.
std::string setupWith(const std::string& inner) {
  return "<?xml version=\"1.0\"?>\n<OpenSimDocument Version=\"30000\">\n<ScaleTool name=\"t\">\n<mass>70</mass>\n" + inner +
         "\n</ScaleTool>\n</OpenSimDocument>\n";
}

void expectBad(const std::string& name, const std::string& inner, const std::vector<std::string>& pieces) {
  const fs::path dir = test::tempDir("scale-settings-bad");
  const fs::path file = dir / (name + ".xml");
  test::writeText(file, setupWith(inner));
  std::vector<std::string> all = pieces;
  all.push_back(file.filename().string());
  test::expectInputError([&] { readScaleSettings(file.string()); }, all);
}

TEST(ScaleSettings, BadInputsNameTheElementAndLine) {
  expectBad("unknown", "<ModelScaler><wobble>1</wobble></ModelScaler>", {"wobble", "line 5"});
  expectBad("order", "<ModelScaler><scaling_order>measurements guess</scaling_order></ModelScaler>", {"scaling_order", "guess"});
  expectBad("scales", "<ModelScaler><ScaleSet><objects><Scale><scales>1 1</scales><segment>a</segment></Scale></objects></ScaleSet></ModelScaler>",
            {"scales", "three positive numbers"});
  expectBad("pair", "<ModelScaler><MeasurementSet><objects><Measurement name=\"m\"><MarkerPairSet><objects><MarkerPair><markers>A</markers>"
            "</MarkerPair></objects></MarkerPairSet></Measurement></objects></MeasurementSet></ModelScaler>",
            {"two marker names"});
  expectBad("axes", "<ModelScaler><MeasurementSet><objects><Measurement name=\"m\"><BodyScaleSet><objects><BodyScale name=\"b\"><axes>X W</axes>"
            "</BodyScale></objects></BodyScaleSet></Measurement></objects></MeasurementSet></ModelScaler>",
            {"axes", "'W'"});
  expectBad("range", "<ModelScaler><time_range>2 1</time_range></ModelScaler>", {"time_range", "two increasing times"});
  // Plausibility (issue 29: a factor or a mass of 1e300 reached Simbody as a NaN inertia, exit 3).
  expectBad("factor", "<ModelScaler><ScaleSet><objects><Scale><scales>1e300 1 1</scales><segment>a</segment></Scale></objects></ScaleSet></ModelScaler>",
            {"scales (line 5)", "scale factor 1e+300: expected factors from 0.1 to 10"});
  expectBad("tiny", "<ModelScaler><ScaleSet><objects><Scale><scales>1 0.001 1</scales><segment>a</segment></Scale></objects></ScaleSet></ModelScaler>",
            {"scale factor 0.001"});
  // Settings myoknee does not apply are errors, not ignored.
  expectBad("coordfile", "<MarkerPlacer><marker_file>s.trc</marker_file><coordinate_file>q.mot</coordinate_file></MarkerPlacer>",
            {"coordinate_file", "does not read one yet"});
  expectBad("nomarkers", "<MarkerPlacer><apply>true</apply></MarkerPlacer>", {"marker_file"});
  expectBad("placer", "", {"marker_file", "marker placement"});
}

TEST(ScaleSettings, AMassNoSubjectHasIsRefused) {
  const fs::path dir = test::tempDir("scale-settings-mass");
  for (const char* mass : {"1e300", "1001", "inf"}) {
    std::string text = setupWith("");
    text.replace(text.find("<mass>70</mass>"), 15, std::string("<mass>") + mass + "</mass>");
    test::writeText(dir / "m.xml", text);
    test::expectInputError([&] { readScaleSettings((dir / "m.xml").string()); }, {"m.xml", "mass (line 4)", "expected a subject's mass, at most 1000 kg"});
  }
}

TEST(ScaleSettings, ScaleSetRoundTrips) {
  const fs::path dir = test::tempDir("scale-set");
  const std::string file = (dir / "f.xml").string();
  writeScaleSet({"pelvis", "femur_r"}, {model::Vec3(1.1, 1.1, 1.1), model::Vec3(0.9, 1.0, 1.23456789012345)}, file);
  const auto s = readScaleSet(file);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].body, "ground");
  EXPECT_EQ(s[2].body, "femur_r");
  EXPECT_EQ(s[2].factors[2], 1.23456789012345);
}

}  // namespace
}  // namespace myoknee::io
