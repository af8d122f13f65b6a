// COMAKTool settings → myoknee's COMAK (solve/comak_tool_settings.h): every solver setting of the
// file reaches ComakSettings, the trial's frames, filter and reserves come out beside it, and what
// the file does not say keeps ComakSettings' defaults.
#include "myoknee/solve/comak_tool_settings.h"

#include "myoknee/error.h"

#include <gtest/gtest.h>

using namespace myoknee;

namespace {

io::ComakToolSettings everySetting() {
  io::ComakToolSettings s;
  s.file = "/tmp/settings.xml";
  s.forceSetFile = "reserves.xml";
  s.forceSetPath = "/tmp/reserves.xml";
  s.timeStep = 0.02;
  s.lowpassCutoff = 8;
  s.primary = {"hip_flex_r", "knee_flex_r"};
  s.secondary = {{"knee_add_r", 0.01}, {"pf_tx_r", 0.005}};
  s.settle = false;
  s.maxIterations = 12;
  s.udotTolerance = 0.5;
  s.contactEnergyWeight = 2;
  s.nonMuscleActuatorWeight = 500;
  s.useMusclePhysiology = true;
  s.isEmgAssisted = true;
  s.useActivationDynamics = true;
  s.activationC1 = -0.6;
  s.activationC2 = -0.3;
  s.activationShapeFactor = -1.5;
  io::ComakCostParameter p;
  p.actuator = "vasmed_r";
  p.weight = model::FunctionSpec::constant(3);
  p.upperBound = model::FunctionSpec::linear(0.5, 0.25);
  s.costParameters.push_back(p);
  return s;
}

}  // namespace

TEST(ComakToolSettings, MapsEverySolverSettingAndTheTrialsFramesFilterAndReserves) {
  const solve::ComakToolRun r = solve::mapComakToolSettings(everySetting());
  EXPECT_DOUBLE_EQ(r.timeStep, 0.02);
  EXPECT_DOUBLE_EQ(r.lowpassCutoff, 8);
  EXPECT_EQ(r.reserves, "/tmp/reserves.xml");
  const solve::ComakSettings& c = r.solver;
  EXPECT_EQ(c.primary, (std::vector<std::string>{"hip_flex_r", "knee_flex_r"}));
  ASSERT_EQ(c.secondary.size(), 2u);
  EXPECT_EQ(c.secondary[1].name, "pf_tx_r");
  EXPECT_DOUBLE_EQ(c.secondary[1].maxChange, 0.005);
  EXPECT_FALSE(c.settle);
  EXPECT_EQ(c.maxIterations, 12);
  EXPECT_DOUBLE_EQ(c.udotTolerance, 0.5);
  EXPECT_DOUBLE_EQ(c.contactEnergyWeight, 2);
  EXPECT_DOUBLE_EQ(c.reserveWeight, 500);
  EXPECT_EQ(c.muscleForce, solve::ComakMuscleForce::RigidTendon);
  EXPECT_DOUBLE_EQ(c.emgWeight, 1);
  EXPECT_TRUE(c.activationDynamics.enabled);
  EXPECT_DOUBLE_EQ(c.activationDynamics.c1, -0.6);
  EXPECT_DOUBLE_EQ(c.activationDynamics.c2, -0.3);
  EXPECT_DOUBLE_EQ(c.activationDynamics.shapeFactor, -1.5);
  ASSERT_EQ(c.muscleParameters.size(), 1u);
  const solve::ComakMuscleParameters& m = c.muscleParameters[0];
  EXPECT_EQ(m.muscle, "vasmed_r");
  ASSERT_TRUE(m.weight && m.upperBound);
  EXPECT_DOUBLE_EQ(m.weight->calc(0.7), 3);
  EXPECT_DOUBLE_EQ(m.upperBound->calc(0.5), 0.5);  // 0.5·t + 0.25
  EXPECT_FALSE(m.desiredActivation || m.lowerBound);  // absent: the defaults
}

TEST(ComakToolSettings, WhatTheFileDoesNotSayKeepsTheSolversDefaults) {
  const solve::ComakToolRun r = solve::mapComakToolSettings(io::ComakToolSettings{});
  const solve::ComakSettings d;
  EXPECT_DOUBLE_EQ(r.timeStep, -1);
  EXPECT_DOUBLE_EQ(r.lowpassCutoff, -1);  // JAM's default: no filter
  EXPECT_TRUE(r.reserves.empty());
  EXPECT_TRUE(r.solver.primary.empty() && r.solver.secondary.empty());
  EXPECT_EQ(r.solver.muscleForce, solve::ComakMuscleForce::MaxIsometric);
  EXPECT_DOUBLE_EQ(r.solver.emgWeight, 0);
  EXPECT_FALSE(r.solver.activationDynamics.enabled);
  EXPECT_DOUBLE_EQ(r.solver.activationDynamics.c1, d.activationDynamics.c1);
  EXPECT_DOUBLE_EQ(r.solver.activationDynamics.shapeFactor, d.activationDynamics.shapeFactor);
  EXPECT_EQ(r.solver.volumeWeighted, d.volumeWeighted);
  EXPECT_EQ(r.solver.lineSearch, d.lineSearch);
  EXPECT_DOUBLE_EQ(r.solver.defaultLowerBound, d.defaultLowerBound);
}

TEST(ComakToolSettings, ReplacingTheModelsForceSetIsAnErrorNamingTheFile) {
  io::ComakToolSettings s = everySetting();
  s.replaceForceSet = true;
  try {
    (void)solve::mapComakToolSettings(s);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/tmp/settings.xml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("replace_force_set"), std::string::npos) << e.what();
  }
  s.forceSetFile.clear();  // replacing with nothing named: nothing to add
  EXPECT_TRUE(solve::mapComakToolSettings(s).reserves.empty());
}
