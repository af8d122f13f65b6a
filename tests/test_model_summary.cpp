// Tests of model::summarize on a spec built in code: every count, the knee coordinates by
// side, the coupled flag and the findings about missing contact meshes.
#include "myoknee/model/summary.h"

#include <gtest/gtest.h>

using namespace myoknee::model;

namespace {

CoordinateSpec coordinate(const std::string& name, MotionType type) {
  CoordinateSpec c;
  c.name = name;
  c.joint = "j";
  c.motionType = type;
  return c;
}

ModelSpec kneeSpec() {
  ModelSpec s;
  s.name = "knee";
  s.file = "knee.osim";
  s.openSimVersion = 40000;
  s.bodies.resize(3);
  s.bodies[0].mass = 1.5;
  s.bodies[1].mass = 2.0;
  s.bodies[2].mass = 0.5;
  s.frames.resize(2);
  s.joints.resize(3);
  s.joints[1].type = JointType::Weld;
  s.joints[2].type = JointType::Pin;
  s.coordinates = {coordinate("knee_flex_r", MotionType::Rotational), coordinate("knee_tx_r", MotionType::Translational),
                   coordinate("pf_l_flex", MotionType::Rotational), coordinate("knee_angle_r_beta", MotionType::Rotational),
                   coordinate("hip_flex_r", MotionType::Rotational)};
  s.coordinates[1].locked = true;
  s.coordinates[2].clamped = true;
  CouplerConstraintSpec on, off;
  on.name = "beta";
  on.independentCoordinates = {"knee_flex_r"};
  on.dependentCoordinate = "knee_angle_r_beta";
  off.name = "off";
  off.independentCoordinates = {"knee_flex_r"};
  off.dependentCoordinate = "hip_flex_r";
  off.enabled = false;
  s.couplers = {on, off};
  s.muscles.resize(3);
  s.muscles[0].type = "Millard2012EquilibriumMuscle";
  s.muscles[1].type = "Millard2012EquilibriumMuscle";
  s.muscles[2].type = "Thelen2003Muscle";
  s.muscles[2].appliesForce = false;
  s.ligaments.resize(4);
  s.contactMeshes.resize(2);
  s.contactMeshes[0].name = "femur";
  s.contactMeshes[0].meshFile = "femur.stl";
  s.contactMeshes[0].meshFound = false;
  s.contactMeshes[1].name = "tibia";
  s.contactMeshes[1].meshFile = "/g/tibia.stl";
  s.contactMeshes[1].meshFound = true;
  s.contactMeshes[1].meshBackFile = "tibia-bone.stl";
  s.contactMeshes[1].meshBackFound = false;
  ContactForceSpec tf;
  tf.name = "tf_contact";
  tf.targetMesh = "tibia";
  tf.castingMesh = "femur";
  s.contacts = {tf};
  s.springs.resize(2);
  s.actuators.resize(5);
  s.markers.resize(7);
  s.wrapObjects.resize(3);
  s.wrapObjects[2].kind = WrapObjectSpec::Kind::Cylinder;
  return s;
}

}  // namespace

TEST(ModelSummary, SideFromNameWords) {
  EXPECT_EQ(sideOf("knee_flex_r"), Side::Right);
  EXPECT_EQ(sideOf("pf_l_tx"), Side::Left);
  EXPECT_EQ(sideOf("knee_angle_r_beta"), Side::Right);
  EXPECT_EQ(sideOf("lumbar_extension"), Side::None);
  EXPECT_EQ(sideOf("r"), Side::Right);
  EXPECT_EQ(sideOf(""), Side::None);
  EXPECT_TRUE(isKneeCoordinate("knee_flex_r"));
  EXPECT_TRUE(isKneeCoordinate("pf_tx_r"));
  EXPECT_FALSE(isKneeCoordinate("hip_flex_r"));
  EXPECT_FALSE(isKneeCoordinate("myknee_r"));
}

TEST(ModelSummary, CountsEveryKind) {
  const ModelSummary s = summarize(kneeSpec());
  EXPECT_EQ(s.name, "knee");
  EXPECT_EQ(s.openSimVersion, 40000);
  EXPECT_DOUBLE_EQ(s.bodyMass, 4.0);
  EXPECT_EQ(s.bodies, 3);
  EXPECT_EQ(s.frames, 2);
  EXPECT_EQ(s.jointsByType, (std::map<std::string, int>{{"CustomJoint", 1}, {"PinJoint", 1}, {"WeldJoint", 1}}));
  EXPECT_EQ(s.coordinates.size(), 5u);
  EXPECT_EQ(s.coordinatesByMotionType.at("rotational"), 4);
  EXPECT_EQ(s.coordinatesByMotionType.at("translational"), 1);
  EXPECT_EQ(s.locked, 1);
  EXPECT_EQ(s.clamped, 1);
  EXPECT_EQ(s.prescribed, 0);
  EXPECT_EQ(s.muscles, 3);
  EXPECT_EQ(s.musclesByType.at("Millard2012EquilibriumMuscle"), 2);
  EXPECT_EQ(s.musclesByType.at("Thelen2003Muscle"), 1);
  EXPECT_EQ(s.musclesDisabled, 1);
  EXPECT_EQ(s.ligaments, 4);
  EXPECT_EQ(s.contactMeshes.size(), 2u);
  EXPECT_EQ(s.contactMeshesMissing, 1);
  ASSERT_EQ(s.contacts.size(), 1u);
  EXPECT_EQ(s.contacts[0].castingMesh, "femur");
  EXPECT_EQ(s.springs, 2);
  EXPECT_EQ(s.actuators, 5);
  EXPECT_EQ(s.markers, 7);
  EXPECT_EQ(s.wrapObjects, 3);
  EXPECT_EQ(s.wrapObjectsByType.at("WrapEllipsoid"), 2);
  EXPECT_EQ(s.wrapObjectsByType.at("WrapCylinder"), 1);
}

TEST(ModelSummary, KneeCoordinatesAndCouplers) {
  const ModelSummary s = summarize(kneeSpec());
  EXPECT_EQ(s.kneeCoordinates, (std::vector<std::string>{"knee_flex_r", "knee_tx_r", "pf_l_flex", "knee_angle_r_beta"}));
  EXPECT_EQ(s.kneeCoordinatesRight, 3);
  EXPECT_EQ(s.kneeCoordinatesLeft, 1);
  // Only an enabled coupler makes its dependent coordinate coupled.
  EXPECT_EQ(s.couplers, 2);
  EXPECT_EQ(s.couplersDisabled, 1);
  EXPECT_EQ(s.coupled, 1);
  EXPECT_TRUE(s.coordinates[3].coupled);
  EXPECT_FALSE(s.coordinates[4].coupled);
  EXPECT_EQ(s.couplerNames[0], "beta: knee_angle_r_beta = f(knee_flex_r)");
  EXPECT_EQ(s.couplerNames[1], "off: hip_flex_r = f(knee_flex_r) (disabled)");
}

TEST(ModelSummary, MissingContactMeshesAreFindings) {
  const ModelSummary s = summarize(kneeSpec());
  ASSERT_EQ(s.findings.size(), 2u);
  EXPECT_NE(s.findings[0].find("contact mesh 'femur'"), std::string::npos) << s.findings[0];
  EXPECT_NE(s.findings[0].find("femur.stl"), std::string::npos) << s.findings[0];
  EXPECT_NE(s.findings[0].find("'tf_contact' cannot be computed"), std::string::npos) << s.findings[0];
  EXPECT_NE(s.findings[1].find("back mesh file 'tibia-bone.stl'"), std::string::npos) << s.findings[1];

  // A complete model has nothing to report.
  ModelSpec complete = kneeSpec();
  for (auto& m : complete.contactMeshes) m.meshFound = m.meshBackFound = true;
  EXPECT_TRUE(summarize(complete).findings.empty());
}
