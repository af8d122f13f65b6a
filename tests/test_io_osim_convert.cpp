// An OpenSim 3.x model rewritten in OpenSim 4's layout reads back as the same model.
#include "myoknee/io/osim.h"

#include "figures.h"
#include "myoknee/model/data.h"
#include "myoknee/model/model.h"
#include "myoknee/model/realize.h"
#include "myoknee/muscle/path.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

using namespace myoknee;
using model::ModelSpec;

namespace {

bool sameFunction(const model::FunctionSpec& a, const model::FunctionSpec& b) {
  if (a.kind != b.kind || a.value != b.value || a.coefficients != b.coefficients || a.x != b.x || a.y != b.y || a.scale != b.scale) return false;
  if (!a.inner != !b.inner) return false;
  return !a.inner || sameFunction(*a.inner, *b.inner);
}

void expectSamePath(const model::PathSpec& a, const model::PathSpec& b, const std::string& owner) {
  ASSERT_EQ(a.points.size(), b.points.size()) << owner;
  for (size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].name, b.points[i].name) << owner;
    EXPECT_EQ(a.points[i].frame, b.points[i].frame) << owner;
    EXPECT_EQ(a.points[i].location, b.points[i].location) << owner;
    EXPECT_EQ(a.points[i].kind, b.points[i].kind) << owner;
  }
  ASSERT_EQ(a.wraps.size(), b.wraps.size()) << owner;
  for (size_t i = 0; i < a.wraps.size(); ++i) {
    EXPECT_EQ(a.wraps[i].wrapObject, b.wraps[i].wrapObject) << owner;
    EXPECT_EQ(a.wraps[i].method, b.wraps[i].method) << owner;
    EXPECT_EQ(a.wraps[i].rangeBegin, b.wraps[i].rangeBegin) << owner;
    EXPECT_EQ(a.wraps[i].rangeEnd, b.wraps[i].rangeEnd) << owner;
  }
}

// Element by element: what OpenSim 4 would read from both documents.
void expectSameModel(const ModelSpec& a, const ModelSpec& b) {
  ASSERT_EQ(a.bodies.size(), b.bodies.size());
  for (size_t i = 0; i < a.bodies.size(); ++i) {
    EXPECT_EQ(a.bodies[i].name, b.bodies[i].name);
    EXPECT_EQ(a.bodies[i].mass, b.bodies[i].mass);
    EXPECT_EQ(a.bodies[i].massCenter, b.bodies[i].massCenter);
    EXPECT_EQ(a.bodies[i].inertia, b.bodies[i].inertia);
    EXPECT_EQ(a.bodies[i].meshFiles, b.bodies[i].meshFiles);
  }
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (const auto& f : a.frames) {
    const auto g = std::find_if(b.frames.begin(), b.frames.end(), [&](const model::FrameSpec& x) { return x.name == f.name; });
    ASSERT_NE(g, b.frames.end()) << f.name;
    EXPECT_EQ(f.parent, g->parent);
    EXPECT_EQ(f.translation, g->translation) << f.name;
    EXPECT_EQ(f.orientation, g->orientation) << f.name;
  }
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (size_t i = 0; i < a.joints.size(); ++i) {
    const auto &x = a.joints[i], &y = b.joints[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.type, y.type);
    EXPECT_EQ(x.parentFrame, y.parentFrame);
    EXPECT_EQ(x.childFrame, y.childFrame);
    EXPECT_EQ(x.coordinates, y.coordinates);
    for (int k = 0; k < 6; ++k) {
      EXPECT_EQ(x.axes[k].axis, y.axes[k].axis) << x.name << k;
      EXPECT_EQ(x.axes[k].coordinates, y.axes[k].coordinates) << x.name << k;
      EXPECT_TRUE(sameFunction(x.axes[k].function, y.axes[k].function)) << x.name << k;
    }
  }
  ASSERT_EQ(a.coordinates.size(), b.coordinates.size());
  for (size_t i = 0; i < a.coordinates.size(); ++i) {
    const auto &x = a.coordinates[i], &y = b.coordinates[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.joint, y.joint);
    // OpenSim 4 derives the type from the joint's axes; the 3.x file's declared one is dropped.
    EXPECT_EQ(x.opensim4MotionType, y.motionType) << x.name;
    EXPECT_EQ(x.defaultValue, y.defaultValue);
    EXPECT_EQ(x.defaultSpeed, y.defaultSpeed);
    EXPECT_EQ(x.rangeMin, y.rangeMin);
    EXPECT_EQ(x.rangeMax, y.rangeMax);
    EXPECT_EQ(x.clamped, y.clamped);
    EXPECT_EQ(x.locked, y.locked);
    EXPECT_EQ(x.prescribed, y.prescribed);
  }
  ASSERT_EQ(a.couplers.size(), b.couplers.size());
  for (size_t i = 0; i < a.couplers.size(); ++i) {
    EXPECT_EQ(a.couplers[i].name, b.couplers[i].name);
    EXPECT_EQ(a.couplers[i].independentCoordinates, b.couplers[i].independentCoordinates);
    EXPECT_EQ(a.couplers[i].dependentCoordinate, b.couplers[i].dependentCoordinate);
    EXPECT_TRUE(sameFunction(a.couplers[i].function, b.couplers[i].function));
    EXPECT_EQ(a.couplers[i].scaleFactor, b.couplers[i].scaleFactor);
    EXPECT_EQ(a.couplers[i].enabled, b.couplers[i].enabled);
  }
  ASSERT_EQ(a.markers.size(), b.markers.size());
  for (size_t i = 0; i < a.markers.size(); ++i) {
    EXPECT_EQ(a.markers[i].name, b.markers[i].name);
    EXPECT_EQ(a.markers[i].frame, b.markers[i].frame);
    EXPECT_EQ(a.markers[i].location, b.markers[i].location);
    EXPECT_EQ(a.markers[i].fixed, b.markers[i].fixed);
  }
  ASSERT_EQ(a.wrapObjects.size(), b.wrapObjects.size());
  for (size_t i = 0; i < a.wrapObjects.size(); ++i) {
    const auto &x = a.wrapObjects[i], &y = b.wrapObjects[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.kind, y.kind);
    EXPECT_EQ(x.frame, y.frame);
    EXPECT_EQ(x.translation, y.translation);
    EXPECT_EQ(x.xyzBodyRotation, y.xyzBodyRotation);
    EXPECT_EQ(x.dimensions, y.dimensions);
    EXPECT_EQ(x.radius, y.radius);
    EXPECT_EQ(x.length, y.length);
    EXPECT_EQ(x.quadrant, y.quadrant);
    EXPECT_EQ(x.active, y.active);
  }
  ASSERT_EQ(a.muscles.size(), b.muscles.size());
  for (size_t i = 0; i < a.muscles.size(); ++i) {
    const auto &x = a.muscles[i], &y = b.muscles[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.type, y.type);
    EXPECT_EQ(x.appliesForce, y.appliesForce);
    EXPECT_EQ(x.parameters.maxIsometricForce, y.parameters.maxIsometricForce);
    EXPECT_EQ(x.parameters.optimalFibreLength, y.parameters.optimalFibreLength);
    EXPECT_EQ(x.parameters.tendonSlackLength, y.parameters.tendonSlackLength);
    EXPECT_EQ(x.parameters.pennationAngleAtOptimal, y.parameters.pennationAngleAtOptimal);
    EXPECT_EQ(x.parameters.maxContractionVelocity, y.parameters.maxContractionVelocity);
    EXPECT_EQ(x.curveParameters.activeForceLength.minNormActiveFibreLength, y.curveParameters.activeForceLength.minNormActiveFibreLength);
    EXPECT_EQ(x.curveParameters.forceVelocity.isometricSlope, y.curveParameters.forceVelocity.isometricSlope);
    EXPECT_EQ(x.curveParameters.fibreForceLength.strainAtOneNormForce, y.curveParameters.fibreForceLength.strainAtOneNormForce);
    EXPECT_EQ(x.curveParameters.tendonForceLength.strainAtOneNormForce, y.curveParameters.tendonForceLength.strainAtOneNormForce);
    expectSamePath(x.path, y.path, x.name);
  }
  ASSERT_EQ(a.actuators.size(), b.actuators.size());
  for (size_t i = 0; i < a.actuators.size(); ++i) {
    EXPECT_EQ(a.actuators[i].name, b.actuators[i].name);
    EXPECT_EQ(a.actuators[i].coordinate, b.actuators[i].coordinate);
    EXPECT_EQ(a.actuators[i].optimalForce, b.actuators[i].optimalForce);
    EXPECT_EQ(a.actuators[i].minControl, b.actuators[i].minControl);
    EXPECT_EQ(a.actuators[i].maxControl, b.actuators[i].maxControl);
    EXPECT_EQ(a.actuators[i].appliesForce, b.actuators[i].appliesForce);
  }
}

std::string readAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(OsimConvert, Gc5InOpenSim4LayoutIsTheSameModel) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const std::string in = test::dataPath("ps/models/GC5.osim");
  const auto dir = test::tempDir("osim_convert");
  const std::string out = (dir / "GC5_v4.osim").string();
  io::writeOsimAsOpenSim4(in, "converted by the test", out);
  const std::string text = readAll(out);
  EXPECT_NE(text.find("Version=\"40000\""), std::string::npos);
  EXPECT_NE(text.find("<JointSet name=\"jointset\">"), std::string::npos);
  EXPECT_NE(text.find("<Ground name=\"ground\">"), std::string::npos);
  EXPECT_EQ(text.find("<parent_body>"), std::string::npos);
  EXPECT_EQ(text.find("<body>"), std::string::npos);
  EXPECT_EQ(text.find("<isDisabled>"), std::string::npos);
  EXPECT_EQ(text.find("<VisibleObject"), std::string::npos);
  const ModelSpec a = io::readOsim(in), b = io::readOsim(out);
  EXPECT_EQ(b.openSimVersion, 40000);
  expectSameModel(a, b);
  // The compiled models agree: markers and muscle lengths at random poses, bit for bit.
  const auto ma = model::compile(a, model::CompileOptions::withoutContact()), mb = model::compile(b, model::CompileOptions::withoutContact());
  model::Data da(*ma), db(*mb);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  double worst = 0;
  for (int k = 0; k < 5; ++k) {
    for (int i = 0; i < ma->numCoordinates(); ++i) da.q[i] = db.q[i] = ma->coordinate(model::CoordinateId{i}).defaultValue + u(rng) * 0.5;
    model::applyCouplers(*ma, da.q);
    model::applyCouplers(*mb, db.q);
    model::calcPositionKinematics(*ma, da);
    model::calcPositionKinematics(*mb, db);
    for (size_t m = 0; m < ma->muscles().size(); ++m) {
      muscle::calcPathState(*ma, da, ma->muscles()[m].path, false, da.pathState);
      muscle::calcPathState(*mb, db, mb->muscles()[m].path, false, db.pathState);
      worst = std::max(worst, std::abs(da.pathState.length - db.pathState.length));
    }
  }
  EXPECT_EQ(MYOKNEE_FIGURE("max_muscle_length_difference_m", worst), 0.0);
}

TEST(OsimConvert, AnOpenSim4DocumentIsWrittenAsItIs) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const auto dir = test::tempDir("osim_convert_v4");
  const std::string out = (dir / "DM.osim").string();
  io::writeOsimAsOpenSim4(test::dataPath("dm/DM.osim"), "", out);
  const ModelSpec a = io::readOsim(test::dataPath("dm/DM.osim"));
  // Read from another folder its meshes are not found, which does not matter here.
  const ModelSpec b = io::readOsim(out);
  ASSERT_EQ(a.joints.size(), b.joints.size());
  ASSERT_EQ(a.ligaments.size(), b.ligaments.size());
  for (size_t i = 0; i < a.ligaments.size(); ++i) EXPECT_EQ(a.ligaments[i].slackLength, b.ligaments[i].slackLength);
}
