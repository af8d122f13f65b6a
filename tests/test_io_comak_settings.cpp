// COMAKTool settings files: every element mapped or named as not applying; unknown ones are errors.
#include "myoknee/io/comak_settings.h"

#include "shared_data.h"

#include <gtest/gtest.h>

using namespace myoknee;

TEST(ComakSettings, ReadsTheSeedAuthorsSettings) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/reference-comak/inputs/comak_settings.xml");
  const io::ComakToolSettings s = io::readComakSettings(test::dataPath("dm-bouncy/reference-comak/inputs/comak_settings.xml"));
  EXPECT_EQ(s.resultsPrefix, "walking");
  EXPECT_DOUBLE_EQ(s.timeStep, 0.01);
  EXPECT_DOUBLE_EQ(s.lowpassCutoff, 6);
  EXPECT_DOUBLE_EQ(s.stopTime, 0.8);
  ASSERT_EQ(s.primary.size(), 5u);
  EXPECT_EQ(s.primary[3], "knee_flex_r");  // /jointset/knee_r/knee_flex_r
  EXPECT_EQ(s.prescribed.size(), 36u);
  ASSERT_EQ(s.secondary.size(), 11u);
  EXPECT_EQ(s.secondary[0].coordinate, "knee_add_r");
  EXPECT_DOUBLE_EQ(s.secondary[0].maxChange, 0.01);
  EXPECT_DOUBLE_EQ(s.secondary[8].maxChange, 0.005);  // pf_tx_r
  EXPECT_TRUE(s.useMusclePhysiology);
  EXPECT_DOUBLE_EQ(s.contactEnergyWeight, 1);
  EXPECT_DOUBLE_EQ(s.nonMuscleActuatorWeight, 1000);
  EXPECT_EQ(s.maxIterations, 25);
  // The elements that do not apply are named, each once, with the IPOPT options in one note.
  int ipopt = 0;
  for (const auto& n : s.notes) ipopt += n.find("ipopt_") != std::string::npos ? 1 : 0;
  EXPECT_EQ(ipopt, 1);
  EXPECT_GE(s.notes.size(), 8u);
}

TEST(ComakSettings, ReadsCostFunctionParametersAsFunctions) {
  MYOKNEE_REQUIRE_DATA("jam-walking/reference/inputs/comak_settings_muscle_weights.xml");
  const io::ComakToolSettings s = io::readComakSettings(test::dataPath("jam-walking/reference/inputs/comak_settings_muscle_weights.xml"));
  ASSERT_FALSE(s.costParameters.empty());
  EXPECT_EQ(s.costParameters[0].actuator, "gasmed_r");
  ASSERT_TRUE(s.costParameters[0].weight.has_value());
  EXPECT_EQ(s.costParameters[0].weight->kind, model::FunctionSpec::Kind::Constant);
  EXPECT_DOUBLE_EQ(s.costParameters[0].weight->value, 4);
  // The 2020 comak_damping is read and named as not applied.
  bool damping = false;
  for (const auto& n : s.notes) damping = damping || n.find("comak_damping") != std::string::npos;
  EXPECT_TRUE(damping);
}

TEST(ComakSettings, ReadsMyokneesActivationDynamicsElements) {
  const auto dir = test::tempDir("comak-settings-dynamics");
  test::writeText(dir / "ad.xml", "<OpenSimDocument><COMAKTool>\n<use_activation_dynamics>true</use_activation_dynamics>\n"
                                  "<activation_c1>-0.6</activation_c1><activation_shape_factor>-2</activation_shape_factor>\n</COMAKTool></OpenSimDocument>");
  const io::ComakToolSettings s = io::readComakSettings((dir / "ad.xml").string());
  EXPECT_TRUE(s.useActivationDynamics);
  EXPECT_EQ(s.activationC1, -0.6);
  EXPECT_FALSE(s.activationC2.has_value());
  EXPECT_EQ(s.activationShapeFactor, -2.0);
  test::writeText(dir / "c1.xml", "<OpenSimDocument><COMAKTool>\n<use_activation_dynamics>true</use_activation_dynamics>\n"
                                  "<activation_c1>1.5</activation_c1>\n</COMAKTool></OpenSimDocument>");
  test::expectInputError([&] { io::readComakSettings((dir / "c1.xml").string()); }, {"c1.xml", "activation_c1", "line 3", "(-1, 1)"});
  test::writeText(dir / "off.xml", "<OpenSimDocument><COMAKTool><activation_c2>-0.3</activation_c2></COMAKTool></OpenSimDocument>");
  test::expectInputError([&] { io::readComakSettings((dir / "off.xml").string()); }, {"off.xml", "use_activation_dynamics"});
}

TEST(ComakSettings, UnknownElementsWrongExponentAndDoubleClassesAreErrors) {
  const auto dir = test::tempDir("comak-settings");
  test::writeText(dir / "unknown.xml", "<OpenSimDocument><COMAKTool>\n<max_iterations>5</max_iterations>\n<foo>1</foo>\n</COMAKTool></OpenSimDocument>");
  test::expectInputError([&] { io::readComakSettings((dir / "unknown.xml").string()); }, {"unknown.xml", "foo", "line 3", "unknown element"});
  test::writeText(dir / "exponent.xml", "<OpenSimDocument><COMAKTool><activation_exponent>3</activation_exponent></COMAKTool></OpenSimDocument>");
  test::expectInputError([&] { io::readComakSettings((dir / "exponent.xml").string()); }, {"exponent.xml", "activation_exponent", "2"});
  test::writeText(dir / "twice.xml",
                  "<OpenSimDocument><COMAKTool><primary_coordinates>/jointset/knee_r/knee_flex_r</primary_coordinates>"
                  "<prescribed_coordinates>/jointset/knee_r/knee_flex_r</prescribed_coordinates></COMAKTool></OpenSimDocument>");
  test::expectInputError([&] { io::readComakSettings((dir / "twice.xml").string()); }, {"twice.xml", "knee_flex_r", "prescribed", "primary"});
  test::writeText(dir / "none.xml", "<OpenSimDocument><Model/></OpenSimDocument>");
  test::expectInputError([&] { io::readComakSettings((dir / "none.xml").string()); }, {"none.xml", "COMAKTool"});
}
