// Tests of io::readOsim on the real models of ../shared/data and on bad inputs written to a
// temporary folder.
#include "myoknee/io/osim.h"

#include "myoknee/error.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>

using namespace myoknee;
using myoknee::test::dataPath;

namespace {

template <class T>
const T* byName(const std::vector<T>& items, const std::string& name) {
  for (const auto& i : items)
    if (i.name == name) return &i;
  return nullptr;
}

int countPrefix(const std::vector<model::CoordinateSpec>& coords, const std::string& prefix, char side) {
  int n = 0;
  for (const auto& c : coords)
    if (c.name.rfind(prefix, 0) == 0 && c.name.back() == side) ++n;
  return n;
}

// Every frame and joint reference names a body, a frame or ground.
void expectReferencesResolve(const model::ModelSpec& spec) {
  auto known = [&](const std::string& n) {
    return n == "ground" || byName(spec.bodies, n) || byName(spec.frames, n);
  };
  for (const auto& f : spec.frames) EXPECT_TRUE(known(f.parent)) << f.name << " -> " << f.parent;
  for (const auto& j : spec.joints) {
    EXPECT_TRUE(known(j.parentFrame)) << j.name;
    EXPECT_TRUE(known(j.childFrame)) << j.name;
  }
  for (const auto& m : spec.markers) EXPECT_TRUE(known(m.frame)) << m.name;
}

std::string writeFile(const std::string& dir, const std::string& name, const std::string& content) {
  const std::string path = (test::tempDir(dir) / name).string();
  std::ofstream(path) << content;
  return path;
}

// Expects readOsim to throw an InputError whose message contains every one of `parts`.
void expectInputError(const std::string& path, const std::vector<std::string>& parts) {
  try {
    io::readOsim(path);
    FAIL() << "no InputError for " << path;
  } catch (const InputError& e) {
    for (const auto& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

// A small valid OpenSim 4 model; `joint` and `force` are spliced in.
std::string smallModel(const std::string& joint, const std::string& force) {
  return R"(<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="small">
    <defaults><Millard2012EquilibriumMuscle name="default"/></defaults>
    <Ground name="ground"/>
    <gravity>0 -9.81 0</gravity>
    <BodySet name="bodyset"><objects>
      <Body name="link">
        <mass>2</mass><mass_center>0 -0.5 0</mass_center><inertia>0.1 0.2 0.3 0 0 0</inertia>
      </Body>
    </objects></BodySet>
    <JointSet name="jointset"><objects>)" +
         joint + R"(</objects></JointSet>
    <ForceSet name="forceset"><objects>)" +
         force + R"(</objects></ForceSet>
  </Model>
</OpenSimDocument>
)";
}

const std::string kPin = R"(
      <PinJoint name="pin">
        <socket_parent_frame>/ground</socket_parent_frame>
        <socket_child_frame>link_offset</socket_child_frame>
        <coordinates><Coordinate name="q"><default_value>0.1</default_value><range>-1 2</range></Coordinate></coordinates>
        <frames><PhysicalOffsetFrame name="link_offset"><socket_parent>/bodyset/link</socket_parent>
          <translation>0 0.5 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame></frames>
      </PinJoint>)";

}  // namespace

TEST(ReadOsim, DmSkeleton) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const auto spec = io::readOsim(dataPath("dm/DM.osim"));
  EXPECT_EQ(spec.name, "DM");
  EXPECT_EQ(spec.bodies.size(), 23u);
  EXPECT_EQ(spec.coordinates.size(), 52u);
  EXPECT_EQ(spec.joints.size(), 23u);
  EXPECT_EQ(spec.markers.size(), 64u);
  EXPECT_NEAR(spec.gravity.y(), -9.80665, 1e-12);
  // Right knee: 6 tibiofemoral + 6 patellofemoral coordinates.
  EXPECT_EQ(countPrefix(spec.coordinates, "knee_", 'r') + countPrefix(spec.coordinates, "pf_", 'r'), 12);

  // femur_r, against the XML.
  const auto* femur = byName(spec.bodies, "femur_r");
  ASSERT_TRUE(femur);
  EXPECT_DOUBLE_EQ(femur->mass, 9.3423997700000001);
  EXPECT_DOUBLE_EQ(femur->massCenter.y(), -0.17108091);
  EXPECT_DOUBLE_EQ(femur->inertia[0], 0.17649999999999999);
  EXPECT_DOUBLE_EQ(femur->inertia[1], 0.036201499999999998);
  EXPECT_EQ(femur->source.xmlPath, "/OpenSimDocument/Model/BodySet/objects/Body[@name='femur_r']");

  // A frame owned by a body, with a relative socket_parent ("..").
  const auto* implant = byName(spec.frames, "/bodyset/femur_r/femur_implant");
  ASSERT_TRUE(implant);
  EXPECT_EQ(implant->parent, "femur_r");
  EXPECT_DOUBLE_EQ(implant->translation.y(), -0.41800500000000002);
  EXPECT_DOUBLE_EQ(implant->orientation.x(), -3.1241397700000002);

  // Joint frames are unique per joint, parents resolved to bodies.
  const auto* ground = byName(spec.joints, "gnd_pelvis");
  ASSERT_TRUE(ground);
  EXPECT_EQ(ground->parentFrame, "/jointset/gnd_pelvis/ground_offset");
  EXPECT_EQ(byName(spec.frames, ground->parentFrame)->parent, "ground");
  EXPECT_EQ(ground->coordinates.size(), 6u);
  EXPECT_EQ(ground->axes[0].coordinates, std::vector<std::string>{"pelvis_tilt"});
  EXPECT_EQ(ground->axes[0].axis, model::Vec3(0, 0, 1));
  EXPECT_EQ(ground->axes[0].function.kind, model::FunctionSpec::Kind::Linear);

  const auto* tx = byName(spec.coordinates, "pelvis_tx");
  ASSERT_TRUE(tx);
  EXPECT_EQ(tx->motionType, model::MotionType::Translational);
  EXPECT_EQ(tx->rangeMin, -10);
  EXPECT_EQ(tx->rangeMax, 10);
  EXPECT_DOUBLE_EQ(byName(spec.coordinates, "pelvis_ty")->defaultValue, 0.96899999999999997);
  EXPECT_EQ(byName(spec.coordinates, "pelvis_tilt")->motionType, model::MotionType::Rotational);
  EXPECT_NEAR(byName(spec.coordinates, "pelvis_tilt")->rangeMax, 4.7123889803849996, 1e-15);
  expectReferencesResolve(spec);

  // Patella.stl is referenced but the file is patella.stl: a warning naming body and file.
  const bool warned = std::any_of(spec.warnings.begin(), spec.warnings.end(), [](const std::string& w) {
    return w.find("patella_r") != std::string::npos && w.find("Patella.stl") != std::string::npos;
  });
  EXPECT_TRUE(warned);
}

TEST(ReadOsim, Gc5OpenSim3) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const auto spec = io::readOsim(dataPath("ps/models/GC5.osim"));
  // 15 bodies in the file including ground, which stays implicit.
  EXPECT_EQ(spec.bodies.size(), 14u);
  EXPECT_FALSE(byName(spec.bodies, "ground"));
  EXPECT_EQ(spec.coordinates.size(), 25u);
  EXPECT_EQ(spec.joints.size(), 14u);
  ASSERT_EQ(spec.couplers.size(), 2u);
  EXPECT_EQ(spec.couplers[0].dependentCoordinate, "knee_angle_r_beta");
  EXPECT_EQ(spec.couplers[0].independentCoordinates, std::vector<std::string>{"knee_angle_r"});
  EXPECT_TRUE(spec.couplers[0].enabled);
  EXPECT_EQ(spec.couplers[1].dependentCoordinate, "knee_angle_l_beta");

  const auto* femur = byName(spec.bodies, "femur_r");
  ASSERT_TRUE(femur);
  EXPECT_DOUBLE_EQ(femur->mass, 9.25979266495878);
  EXPECT_DOUBLE_EQ(femur->inertia[0], 0.13622474888474);
  EXPECT_DOUBLE_EQ(femur->inertia[2], 0.143651490235439);

  const auto* hip = byName(spec.joints, "hip_r");
  ASSERT_TRUE(hip);
  const auto* parent = byName(spec.frames, hip->parentFrame);
  ASSERT_TRUE(parent);
  EXPECT_EQ(parent->parent, "pelvis");
  EXPECT_DOUBLE_EQ(parent->translation.x(), -0.0618402706149967);
  EXPECT_EQ(byName(spec.frames, hip->childFrame)->parent, "femur_r");
  EXPECT_EQ(hip->axes[3].function.kind, model::FunctionSpec::Kind::Multiplier);
  EXPECT_DOUBLE_EQ(hip->axes[3].function.scale, 1.09887466442172);

  const auto* pf = byName(spec.joints, "patellofemoral_r");
  ASSERT_TRUE(pf);
  EXPECT_EQ(pf->axes[0].function.kind, model::FunctionSpec::Kind::SimmSpline);
  EXPECT_EQ(pf->axes[0].function.x.size(), 13u);
  const auto* hipFlex = byName(spec.coordinates, "hip_flexion_r");
  EXPECT_DOUBLE_EQ(hipFlex->rangeMin, -0.52359878);
  EXPECT_TRUE(hipFlex->clamped);
  expectReferencesResolve(spec);
}

TEST(ReadOsim, BadInputs) {
  expectInputError("/nonexistent/model.osim", {"/nonexistent/model.osim", "not found"});

  const std::string full = smallModel(kPin, "");
  const std::string truncated = writeFile("osim-trunc", "t.osim", full.substr(0, full.size() / 2));
  expectInputError(truncated, {truncated, "line ", "not well-formed"});

  const std::string notXml = writeFile("osim-notxml", "n.osim", "this is not XML\n<<<");
  expectInputError(notXml, {notXml, "line "});

  std::string v = full;
  v.replace(v.find("40000"), 5, "50000");
  expectInputError(writeFile("osim-ver", "v.osim", v), {"Version 50000"});

  std::string noModel = "<?xml version=\"1.0\"?>\n<OpenSimDocument Version=\"40000\"><Other/></OpenSimDocument>\n";
  expectInputError(writeFile("osim-nomodel", "m.osim", noModel), {"no <Model>"});

  std::string ball = kPin;
  ball.replace(ball.find("<PinJoint"), 9, "<BallJoint");
  ball.replace(ball.find("</PinJoint>"), 11, "</BallJoint>");
  expectInputError(writeFile("osim-joint", "j.osim", smallModel(ball, "")),
                   {"unknown joint type 'BallJoint'", "BallJoint[@name='pin']", "CustomJoint"});

  // Nesting deeper than any model's (every XML reader parses through io::detail::parseXml).
  std::string deep = full;
  std::string open, close;
  for (int i = 0; i < 200; ++i) open += "<n>", close += "</n>";
  deep.replace(deep.find("</OpenSimDocument>"), 0, open + close);
  expectInputError(writeFile("osim-deep", "d.osim", deep), {"d.osim: line ", "elements nested more than 100 deep"});

  // A frame reference to nothing.
  std::string badRef = kPin;
  badRef.replace(badRef.find("/bodyset/link"), 13, "/bodyset/nolink");
  expectInputError(writeFile("osim-ref", "r.osim", smallModel(badRef, "")), {"nolink"});
}

TEST(ReadOsim, SmallModelPin) {
  const std::string path = writeFile("osim-small", "s.osim", smallModel(kPin, ""));
  const auto spec = io::readOsim(path);
  ASSERT_EQ(spec.joints.size(), 1u);
  EXPECT_EQ(spec.joints[0].type, model::JointType::Pin);
  EXPECT_EQ(spec.joints[0].parentFrame, "ground");
  EXPECT_EQ(spec.joints[0].childFrame, "/jointset/pin/link_offset");
  EXPECT_EQ(spec.joints[0].axes[0].axis, model::Vec3::UnitZ());
  ASSERT_EQ(spec.coordinates.size(), 1u);
  EXPECT_EQ(spec.coordinates[0].joint, "pin");
  EXPECT_DOUBLE_EQ(spec.coordinates[0].defaultValue, 0.1);
  EXPECT_DOUBLE_EQ(spec.gravity.y(), -9.81);
  EXPECT_DOUBLE_EQ(spec.bodies[0].inertia[2], 0.3);
}

TEST(ReadOsim, DmForces) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const auto spec = io::readOsim(dataPath("dm/DM.osim"));
  // 45 Millard2012EquilibriumMuscle elements in the file; one is the <defaults> template.
  EXPECT_EQ(spec.muscles.size(), 44u);
  EXPECT_EQ(spec.ligaments.size(), 149u);
  EXPECT_EQ(spec.springs.size(), 11u);
  EXPECT_EQ(spec.contacts.size(), 2u);
  EXPECT_EQ(spec.contactMeshes.size(), 3u);

  const auto* addbrev = byName(spec.muscles, "addbrev_r");
  ASSERT_TRUE(addbrev);
  EXPECT_EQ(addbrev->type, "Millard2012EquilibriumMuscle");
  EXPECT_DOUBLE_EQ(addbrev->parameters.maxIsometricForce, 303.69999999999999);
  EXPECT_DOUBLE_EQ(addbrev->parameters.optimalFibreLength, 0.10972);
  EXPECT_DOUBLE_EQ(addbrev->parameters.tendonSlackLength, 0.038309999999999997);
  EXPECT_DOUBLE_EQ(addbrev->parameters.pennationAngleAtOptimal, 0.106465084372);
  EXPECT_TRUE(addbrev->appliesForce);
  EXPECT_DOUBLE_EQ(addbrev->curveParameters.forceVelocity.isometricSlope, 5.0);
  ASSERT_EQ(addbrev->path.points.size(), 2u);
  EXPECT_EQ(addbrev->path.points[0].frame, "pelvis");
  EXPECT_EQ(addbrev->path.points[1].frame, "femur_r");
  EXPECT_DOUBLE_EQ(addbrev->path.points[1].location.y(), -0.13134000000000001);

  const auto* pcap = byName(spec.ligaments, "pCAP1");
  ASSERT_TRUE(pcap);
  EXPECT_DOUBLE_EQ(pcap->linearStiffness, 500);
  EXPECT_DOUBLE_EQ(pcap->slackLength, 0.066653950161332548);
  EXPECT_DOUBLE_EQ(pcap->transitionStrain, 0.06);  // OpenSim default, not in the file
  ASSERT_EQ(pcap->path.wraps.size(), 1u);
  EXPECT_EQ(pcap->path.wraps[0].wrapObject, "Capsule_r");

  const auto* spring = byName(spec.springs, "knee_add_r");
  ASSERT_TRUE(spring);
  EXPECT_EQ(spring->coordinate, "knee_add_r");
  EXPECT_DOUBLE_EQ(spring->viscosity, 5);

  const auto* knee = byName(spec.contacts, "knee_contact");
  ASSERT_TRUE(knee);
  EXPECT_EQ(knee->targetMesh, "femur_implant");
  EXPECT_EQ(knee->castingMesh, "tibia_implant");
  EXPECT_DOUBLE_EQ(knee->maxProximity, 0.02);
  EXPECT_EQ(knee->formulation, "linear");
  EXPECT_TRUE(knee->useLumpedModel);

  for (const auto& m : spec.contactMeshes) {
    EXPECT_TRUE(m.meshFound) << m.name;
    EXPECT_DOUBLE_EQ(m.elasticModulus, 46.3e6);
    EXPECT_DOUBLE_EQ(m.thickness, 0.005);
  }
  EXPECT_EQ(byName(spec.contactMeshes, "femur_implant")->frame, "/bodyset/femur_r/femur_implant");

  const auto* brim = byName(spec.wrapObjects, "PS_at_brim_r");
  ASSERT_TRUE(brim);
  EXPECT_EQ(brim->frame, "pelvis");
  EXPECT_EQ(brim->kind, model::WrapObjectSpec::Kind::Ellipsoid);
  EXPECT_DOUBLE_EQ(brim->dimensions.x(), 0.050099999999999999);

  // Separate marker and reserve actuator files.
  auto withMarkers = spec;
  io::readMarkerSet(dataPath("dm/DM_markers.xml"), withMarkers);
  EXPECT_EQ(withMarkers.markers.size(), 72u);
  EXPECT_EQ(withMarkers.markers[0].frame, "ground");
  io::readActuatorForceSet(dataPath("dm/DM_reserve_actuators.xml"), withMarkers);
  EXPECT_EQ(withMarkers.actuators.size(), 49u);
  EXPECT_EQ(withMarkers.actuators[0].coordinate, "pelvis_tilt");
  EXPECT_TRUE(std::isinf(withMarkers.actuators[0].maxControl));
}

TEST(ReadOsim, DmBouncyLenhart) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  auto spec = io::readOsim(dataPath("dm-bouncy/model/P1_lenhart2015.osim"));
  EXPECT_EQ(spec.bodies.size(), 25u);
  EXPECT_EQ(spec.coordinates.size(), 52u);
  EXPECT_EQ(spec.muscles.size(), 44u);
  EXPECT_EQ(spec.ligaments.size(), 76u);
  EXPECT_EQ(spec.springs.size(), 12u);
  EXPECT_EQ(spec.contacts.size(), 3u);
  EXPECT_EQ(spec.contactMeshes.size(), 4u);
  EXPECT_EQ(spec.markers.size(), 43u);
  for (const auto& m : spec.contactMeshes) EXPECT_TRUE(m.meshFound) << m.name;
  EXPECT_TRUE(spec.warnings.empty()) << spec.warnings.front();
  const auto* patella = byName(spec.contactMeshes, "patella_cartilage");
  ASSERT_TRUE(patella);
  EXPECT_TRUE(patella->meshBackFound);
  EXPECT_DOUBLE_EQ(patella->elasticModulus, 5e6);
  EXPECT_EQ(byName(spec.contactMeshes, "femur_cartilage")->frame, "femur_distal_r");
  EXPECT_DOUBLE_EQ(byName(spec.contactMeshes, "femur_cartilage")->thickness, 0.003);
  // A WeldJoint with an absolute child frame.
  const auto* weld = byName(spec.joints, "femur_femur_distal_r");
  ASSERT_TRUE(weld);
  EXPECT_EQ(weld->type, model::JointType::Weld);
  EXPECT_EQ(weld->childFrame, "femur_distal_r");
  EXPECT_DOUBLE_EQ(byName(spec.frames, weld->parentFrame)->translation.y(), -0.36181896522902385);
  io::readActuatorForceSet(dataPath("dm-bouncy/model/lenhart2015_reserve_actuators.xml"), spec);
  EXPECT_EQ(spec.actuators.size(), 52u);  // the <defaults> template is not an actuator
  expectReferencesResolve(spec);
}

TEST(ReadOsim, JamWalkingMissingFemurCartilage) {
  MYOKNEE_REQUIRE_DATA("jam-walking/model/lenhart2015.osim");
  const auto spec = io::readOsim(dataPath("jam-walking/model/lenhart2015.osim"));
  EXPECT_EQ(spec.bodies.size(), 25u);
  EXPECT_EQ(spec.coordinates.size(), 52u);
  EXPECT_EQ(spec.markers.size(), 39u);
  EXPECT_EQ(spec.contacts.size(), 2u);
  const auto* femur = byName(spec.contactMeshes, "femur_cartilage");
  ASSERT_TRUE(femur);
  EXPECT_FALSE(femur->meshFound);
  EXPECT_EQ(femur->meshFile, "lenhart2015-R-femur-cartilage.stl");
  EXPECT_TRUE(byName(spec.contactMeshes, "tibia_cartilage")->meshFound);
}

TEST(ReadOsim, Gc5ForcesAndRajagopal) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const auto gc5 = io::readOsim(dataPath("ps/models/GC5.osim"));
  EXPECT_EQ(gc5.muscles.size(), 80u);
  EXPECT_EQ(gc5.actuators.size(), 19u);
  EXPECT_EQ(gc5.markers.size(), 47u);
  const auto* addbrev = byName(gc5.muscles, "addbrev_r");
  ASSERT_TRUE(addbrev);
  EXPECT_DOUBLE_EQ(addbrev->parameters.maxIsometricForce, 625.819672131148);
  EXPECT_EQ(addbrev->path.points[0].frame, "pelvis");
  ASSERT_EQ(addbrev->path.wraps.size(), 1u);
  EXPECT_EQ(addbrev->path.wraps[0].wrapObject, "AB_at_femshaft_r");
  EXPECT_EQ(addbrev->path.wraps[0].rangeBegin, -1);
  // The file's ActiveForceLengthCurve; the curves it does not give keep OpenSim's defaults.
  EXPECT_DOUBLE_EQ(addbrev->curveParameters.activeForceLength.minNormActiveFibreLength, 0.25);
  EXPECT_DOUBLE_EQ(addbrev->curveParameters.activeForceLength.maxNormActiveFibreLength, 1.9);
  EXPECT_DOUBLE_EQ(addbrev->curveParameters.activeForceLength.minimumValue, 0.0);
  const auto* lumbar = byName(gc5.actuators, "lumbar_ext");
  ASSERT_TRUE(lumbar);
  EXPECT_DOUBLE_EQ(lumbar->optimalForce, 10);
  EXPECT_TRUE(std::isinf(lumbar->minControl) && lumbar->minControl < 0);
  // No Geometry folder is shipped: display meshes are warnings, not errors.
  EXPECT_FALSE(gc5.warnings.empty());

  MYOKNEE_REQUIRE_DATA("ps/models/Rajagopal2015-scaled.osim");
  const auto raj = io::readOsim(dataPath("ps/models/Rajagopal2015-scaled.osim"));
  EXPECT_EQ(raj.bodies.size(), 14u);
  EXPECT_EQ(raj.coordinates.size(), 25u);
  EXPECT_EQ(raj.muscles.size(), 80u);
  EXPECT_EQ(raj.actuators.size(), 3u);
  EXPECT_EQ(raj.couplers.size(), 2u);
  // GC5 weakened the left-knee muscles to 0.6 of the scaled model.
  EXPECT_NEAR(byName(gc5.muscles, "vasmed_l")->parameters.maxIsometricForce,
              0.6 * byName(raj.muscles, "vasmed_l")->parameters.maxIsometricForce, 1e-6);
  EXPECT_DOUBLE_EQ(byName(gc5.muscles, "vasmed_r")->parameters.maxIsometricForce, byName(raj.muscles, "vasmed_r")->parameters.maxIsometricForce);
}

TEST(ReadOsim, BadForces) {
  const std::string foo = R"(<FooForce name="x"><coordinate>q</coordinate></FooForce>)";
  expectInputError(writeFile("osim-force", "f.osim", smallModel(kPin, foo)),
                   {"unknown force type 'FooForce'", "/OpenSimDocument/Model/ForceSet/objects/FooForce[@name='x']",
                    "Millard2012EquilibriumMuscle"});

  // An unknown function type inside a transform axis.
  std::string custom = R"(
      <CustomJoint name="cj">
        <socket_parent_frame>/ground</socket_parent_frame>
        <socket_child_frame>/bodyset/link</socket_child_frame>
        <coordinates><Coordinate name="q"/></coordinates>
        <SpatialTransform>
          <TransformAxis name="rotation1"><coordinates>q</coordinates><axis>0 0 1</axis>
            <StepFunction name="function"/></TransformAxis>
        </SpatialTransform>
      </CustomJoint>)";
  expectInputError(writeFile("osim-fn", "fn.osim", smallModel(custom, "")), {"unknown function type 'StepFunction'"});

  // A contact mesh whose file does not exist: recorded, not thrown.
  const std::string contact = R"(
      <Smith2018ArticularContactForce name="c">
        <socket_target_mesh>/contactgeometryset/a</socket_target_mesh>
        <socket_casting_mesh>/contactgeometryset/a</socket_casting_mesh>
      </Smith2018ArticularContactForce>)";
  std::string model = smallModel(kPin, contact);
  model.replace(model.find("  </Model>"), 0, R"(
    <ContactGeometrySet name="contactgeometryset"><objects>
      <Smith2018ContactMesh name="a"><socket_frame>/bodyset/link</socket_frame><mesh_file>missing.stl</mesh_file>
        <elastic_modulus>5e6</elastic_modulus><poissons_ratio>0.45</poissons_ratio><thickness>0.003</thickness>
      </Smith2018ContactMesh>
    </objects></ContactGeometrySet>
)");
  const auto spec = io::readOsim(writeFile("osim-mesh", "c.osim", model));
  ASSERT_EQ(spec.contactMeshes.size(), 1u);
  EXPECT_FALSE(spec.contactMeshes[0].meshFound);
  EXPECT_EQ(spec.contactMeshes[0].meshFile, "missing.stl");
  ASSERT_EQ(spec.contacts.size(), 1u);

  // A contact force naming a mesh that is not in the model.
  std::string noMesh = model;
  noMesh.replace(noMesh.find("/contactgeometryset/a</socket_casting"), 21, "/contactgeometryset/b");
  expectInputError(writeFile("osim-nomesh", "c.osim", noMesh), {"no contact mesh 'b'"});

  // A reversed OpenSim 3 joint.
  const std::string v3 = R"(<?xml version="1.0"?>
<OpenSimDocument Version="30000"><Model name="m"><BodySet><objects>
  <Body name="ground"><mass>0</mass><Joint/></Body>
  <Body name="b"><mass>1</mass><Joint><PinJoint name="p"><parent_body>ground</parent_body>
    <CoordinateSet><objects><Coordinate name="q"/></objects></CoordinateSet><reverse>true</reverse></PinJoint></Joint></Body>
</objects></BodySet></Model></OpenSimDocument>
)";
  expectInputError(writeFile("osim-rev", "r.osim", v3), {"not supported", "reverse"});
}

TEST(ReadOsim, FunctionsPointsAndWrapKinds) {
  // A CustomJoint whose coordinate drives a rotation and a translation (coupled), functions of
  // every supported kind, and the point and wrap object kinds no shared model uses.
  const std::string joint = R"(
      <CustomJoint name="cj">
        <socket_parent_frame>/ground</socket_parent_frame>
        <socket_child_frame>/bodyset/link</socket_child_frame>
        <coordinates><Coordinate name="q"/><Coordinate name="s"/></coordinates>
        <SpatialTransform>
          <TransformAxis name="rotation1"><coordinates>q</coordinates><axis>0 0 1</axis>
            <PolynomialFunction name="function"><coefficients>1 2 3</coefficients></PolynomialFunction></TransformAxis>
          <TransformAxis name="translation1"><coordinates>q</coordinates><axis>1 0 0</axis>
            <PiecewiseLinearFunction name="function"><x>0 1 2</x><y>0 1 4</y></PiecewiseLinearFunction></TransformAxis>
          <TransformAxis name="translation2"><coordinates>s</coordinates><axis>0 1 0</axis>
            <GCVSpline name="function"><half_order>3</half_order><x>0 1 2 3</x><y>0 1 0 1</y></GCVSpline></TransformAxis>
        </SpatialTransform>
      </CustomJoint>)";
  const std::string muscle = R"(
      <Thelen2003Muscle name="m">
        <isDisabled>true</isDisabled>
        <max_isometric_force>100</max_isometric_force><optimal_fiber_length>0.1</optimal_fiber_length>
        <tendon_slack_length>0.2</tendon_slack_length><FmaxTendonStrain>0.04</FmaxTendonStrain>
        <GeometryPath name="geometrypath"><PathPointSet><objects>
          <PathPoint name="p0"><socket_parent_frame>/ground</socket_parent_frame><location>0 0 0</location></PathPoint>
          <ConditionalPathPoint name="p1"><socket_parent_frame>/bodyset/link</socket_parent_frame>
            <location>0 0.1 0</location><socket_coordinate>/jointset/cj/q</socket_coordinate><range>-0.5 0.5</range></ConditionalPathPoint>
          <MovingPathPoint name="p2"><socket_parent_frame>/bodyset/link</socket_parent_frame>
            <socket_x_coordinate>/jointset/cj/q</socket_x_coordinate>
            <MultiplierFunction name="x_location"><function><Constant name="function"><value>0.25</value></Constant></function><scale>2</scale></MultiplierFunction>
          </MovingPathPoint>
        </objects></PathPointSet>
        <PathWrapSet><objects><PathWrap name="w"><wrap_object>ball</wrap_object><range>1 2</range></PathWrap></objects></PathWrapSet>
        </GeometryPath>
      </Thelen2003Muscle>)";
  std::string model = smallModel(joint, muscle);
  model.replace(model.find("</Body>"), 0, R"(<WrapObjectSet><objects>
        <WrapSphere name="ball"><radius>0.05</radius><quadrant>+x</quadrant></WrapSphere>
        <WrapTorus name="ring"><inner_radius>0.01</inner_radius><outer_radius>0.03</outer_radius><active>false</active></WrapTorus>
      </objects></WrapObjectSet>)");
  model.replace(model.find("  </Model>"), 0, R"(
    <ConstraintSet name="constraintset"><objects>
      <CoordinateCouplerConstraint name="c"><isEnforced>false</isEnforced>
        <LinearFunction name="coupled_coordinates_function"><coefficients>0.5 0</coefficients></LinearFunction>
        <independent_coordinate_names>q</independent_coordinate_names><dependent_coordinate_name>s</dependent_coordinate_name>
        <scale_factor>2</scale_factor></CoordinateCouplerConstraint>
    </objects></ConstraintSet>
)");
  const auto spec = io::readOsim(writeFile("osim-kinds", "k.osim", model));
  ASSERT_EQ(spec.coordinates.size(), 2u);
  EXPECT_EQ(spec.coordinates[0].motionType, model::MotionType::Coupled);
  // s drives a translation through a GCVSpline, not a LinearFunction of slope ±1: OpenSim 4
  // calls that Coupled.
  EXPECT_EQ(spec.coordinates[1].motionType, model::MotionType::Coupled);
  const auto& axes = spec.joints[0].axes;
  EXPECT_EQ(axes[0].function.kind, model::FunctionSpec::Kind::Polynomial);
  EXPECT_EQ(axes[0].function.coefficients, (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(axes[3].function.kind, model::FunctionSpec::Kind::PiecewiseLinear);
  EXPECT_EQ(axes[3].function.y, (std::vector<double>{0, 1, 4}));
  EXPECT_EQ(axes[4].function.kind, model::FunctionSpec::Kind::GCVSpline);
  EXPECT_EQ(axes[4].function.degree, 5);
  EXPECT_EQ(axes[5].function.kind, model::FunctionSpec::Kind::Constant);  // absent axis
  EXPECT_TRUE(axes[5].coordinates.empty());

  ASSERT_EQ(spec.couplers.size(), 1u);
  EXPECT_FALSE(spec.couplers[0].enabled);
  EXPECT_DOUBLE_EQ(spec.couplers[0].scaleFactor, 2);
  EXPECT_EQ(spec.couplers[0].function.coefficients[0], 0.5);

  ASSERT_EQ(spec.muscles.size(), 1u);
  const auto& m = spec.muscles[0];
  EXPECT_EQ(m.type, "Thelen2003Muscle");
  EXPECT_FALSE(m.appliesForce);
  EXPECT_DOUBLE_EQ(m.parameters.tendonSlackLength, 0.2);
  // A Thelen2003Muscle has no Millard curves: their parameters stay OpenSim's defaults.
  EXPECT_DOUBLE_EQ(m.curveParameters.tendonForceLength.strainAtOneNormForce, 0.049);
  ASSERT_EQ(m.path.points.size(), 3u);
  EXPECT_EQ(m.path.points[1].kind, model::PathPointSpec::Kind::Conditional);
  EXPECT_EQ(m.path.points[1].coordinate, "q");
  EXPECT_DOUBLE_EQ(m.path.points[1].rangeMax, 0.5);
  EXPECT_EQ(m.path.points[2].kind, model::PathPointSpec::Kind::Moving);
  EXPECT_EQ(m.path.points[2].xCoordinate, "q");
  ASSERT_TRUE(m.path.points[2].xLocation);
  EXPECT_EQ(m.path.points[2].xLocation->kind, model::FunctionSpec::Kind::Multiplier);
  EXPECT_DOUBLE_EQ(m.path.points[2].xLocation->inner->value, 0.25);
  EXPECT_FALSE(m.path.points[2].yLocation);
  EXPECT_EQ(m.path.wraps[0].rangeEnd, 2);

  ASSERT_EQ(spec.wrapObjects.size(), 2u);
  EXPECT_EQ(spec.wrapObjects[0].kind, model::WrapObjectSpec::Kind::Sphere);
  EXPECT_EQ(spec.wrapObjects[0].quadrant, "+x");
  EXPECT_EQ(spec.wrapObjects[0].frame, "link");
  EXPECT_EQ(spec.wrapObjects[1].kind, model::WrapObjectSpec::Kind::Torus);
  EXPECT_DOUBLE_EQ(spec.wrapObjects[1].outerRadius, 0.03);
  EXPECT_FALSE(spec.wrapObjects[1].active);

  // A path wrap naming no wrap object is an input error.
  std::string badWrap = model;
  badWrap.replace(badWrap.find("<wrap_object>ball"), 17, "<wrap_object>cube");
  expectInputError(writeFile("osim-wrap", "w.osim", badWrap), {"no wrap object 'cube'"});
}
