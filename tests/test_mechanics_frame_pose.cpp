// The compiled frame table and frame poses: a chain of offset frames on a pendulum against a hand
// computation; DM.osim's tibia_implant in femur_implant against the knee_r SpatialTransform and
// the .osim's offset frames composed by hand; names resolve (and fail) clearly.
#include "myoknee/io/osim.h"
#include "myoknee/mechanics/joint_mechanics.h"
#include "myoknee/mechanics/frame_pose.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/data.h"
#include "myoknee/model/frame_table.h"
#include "myoknee/model/model.h"

#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace myoknee;

namespace {

/// A link on a PinJoint (about z of frame `pivot`, itself rotated and moved in ground) carrying
/// /bodyset/link/mid (0.1 m along x, 0.1 rad about z) and on it /bodyset/link/tip (0.1 m along x,
/// 0.3 rad about z); and /bodyset/link/tilted with a general orientation.
model::ModelSpec pendulumWithFrames() {
  model::ModelSpec s;
  s.name = "pendulum";
  model::BodySpec b;
  b.name = "link";
  b.mass = 1.0;
  b.inertia = {0.01, 0.01, 0.01, 0.0, 0.0, 0.0};
  s.bodies = {b};
  const model::FrameSpec pivot{"pivot", "ground", {0.1, 1.0, -0.2}, {0.3, -0.2, 0.5}};
  const model::FrameSpec mid{"/bodyset/link/mid", "link", {0.1, 0.0, 0.0}, {0.0, 0.0, 0.1}};
  const model::FrameSpec tip{"/bodyset/link/tip", "/bodyset/link/mid", {0.1, 0.0, 0.0}, {0.0, 0.0, 0.3}};
  const model::FrameSpec tilted{"/bodyset/link/tilted", "link", {0.05, 0.02, -0.01}, {0.2, -0.3, 0.4}};
  s.frames = {pivot, mid, tip, tilted};
  model::JointSpec j;
  j.name = "hinge";
  j.type = model::JointType::Pin;
  j.parentFrame = "pivot";
  j.childFrame = "link";
  j.coordinates = {"theta"};
  s.joints = {j};
  model::CoordinateSpec c;
  c.name = "theta";
  c.joint = "hinge";
  s.coordinates = {c};
  return s;
}

double angleBetween(const SimTK::Rotation& a, const SimTK::Rotation& b) {
  return std::abs(SimTK::Rotation(~a * b).convertRotationToAngleAxis()[0]);
}

}  // namespace

TEST(FramePose, ChainOfOffsetFramesOnAPendulumByHand) {
  const auto m = model::compile(pendulumWithFrames());
  const model::FrameTable frames(*m);
  // Ground, the body, the four frames; bodies also under /bodyset/, ground under /ground.
  ASSERT_EQ(frames.frames().size(), 6u);
  EXPECT_EQ(frames.find("/bodyset/link")->name, "link");
  EXPECT_EQ(frames.find("/ground")->body.value, 0);
  EXPECT_TRUE(frames.warnings().empty());
  const model::Frame tip = frames.require("/bodyset/link/tip", "test"), pivot = frames.require("pivot", "test");
  model::Data d(*m);
  for (double theta : {0.0, 0.7, -1.9}) {
    d.q[0] = theta;
    mechanics::calcPositionKinematics(*m, d);
    // By hand: the link turns by θ about the pivot's z; tip = mid + Rz(0.1)·(0.1, 0, 0) in the link.
    const double px = 0.1 + 0.1 * std::cos(0.1), py = 0.1 * std::sin(0.1);
    const Eigen::Vector3d p(std::cos(theta) * px - std::sin(theta) * py, std::sin(theta) * px + std::cos(theta) * py, 0);
    const auto pose = mechanics::poseTranslationAndXyzAngles(mechanics::calcFramePose(*m, d, tip, pivot));
    EXPECT_LT((pose.head<3>() - p).norm(), 1e-15) << theta;
    EXPECT_NEAR(pose[3], 0, 1e-15);
    EXPECT_NEAR(pose[4], 0, 1e-15);
    EXPECT_NEAR(std::remainder(pose[5] - (theta + 0.4), 2 * M_PI), 0, 1e-14) << theta;
    // The other way round: the pivot's origin seen from the tip is −R_PTᵀ·p, turned back by θ + 0.4.
    const auto back = mechanics::poseTranslationAndXyzAngles(mechanics::calcFramePose(*m, d, pivot, tip));
    const double c = std::cos(theta + 0.4), s = std::sin(theta + 0.4);
    EXPECT_LT((back.head<3>() - Eigen::Vector3d(-(c * p[0] + s * p[1]), -(-s * p[0] + c * p[1]), 0)).norm(), 1e-15) << theta;
    EXPECT_NEAR(std::remainder(back[5] + theta + 0.4, 2 * M_PI), 0, 1e-14) << theta;
  }
  // A general orientation comes back as the .osim's body-fixed x-y-z angles, its translation as given.
  const auto tilted = mechanics::poseTranslationAndXyzAngles(
      mechanics::calcFramePose(*m, d, frames.require("/bodyset/link/tilted", "test"), frames.require("link", "test")));
  EXPECT_LT((tilted - (Eigen::Matrix<double, 6, 1>() << 0.05, 0.02, -0.01, 0.2, -0.3, 0.4).finished()).norm(), 1e-14);
}

TEST(FramePose, UnknownFrameNamesTheLikelySpelling) {
  const auto m = model::compile(pendulumWithFrames());
  const model::FrameTable frames(*m);
  test::expectInputError([&] { frames.require("tip", "--frame-pose"); }, {"--frame-pose", "'tip'", "/bodyset/link/tip"});
  test::expectInputError([&] { mechanics::parseFramePose(frames, "/bodyset/link/tip", "--frame-pose"); },
                         {"--frame-pose", "CHILD_FRAME:PARENT_FRAME"});
  const auto r = mechanics::parseFramePose(frames, "/bodyset/link/tip:pivot", "--frame-pose");
  EXPECT_EQ(r.child.name, "/bodyset/link/tip");
  EXPECT_EQ(r.parent.name, "pivot");
}

TEST(FramePoseData, DmTibiaImplantInFemurImplantByHand) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const model::ModelSpec spec = io::readOsim(test::dataPath("dm/DM.osim"));
  const auto m = model::compile(spec, model::CompileOptions::withoutContact());
  const model::JointSpec* knee = nullptr;
  for (const auto& j : spec.joints)
    if (j.name == "knee_r") knee = &j;
  ASSERT_NE(knee, nullptr);
  ASSERT_EQ(knee->parentFrame, "/jointset/knee_r/femur_r_offset");
  ASSERT_EQ(knee->childFrame, "/jointset/knee_r/tibia_r_offset");
  // Each frame's pose in its body from the .osim's translation and orientation (body-fixed x-y-z).
  auto inBody = [&](const std::string& name, const std::string& body) {
    for (const auto& f : spec.frames)
      if (f.name == name) {
        EXPECT_EQ(f.parent, body) << name;
        return SimTK::Transform(SimTK::Rotation(SimTK::BodyRotationSequence, f.orientation[0], SimTK::XAxis, f.orientation[1],
                                                SimTK::YAxis, f.orientation[2], SimTK::ZAxis),
                                SimTK::Vec3(f.translation[0], f.translation[1], f.translation[2]));
      }
    ADD_FAILURE() << name << " not in the spec";
    return SimTK::Transform();
  };
  const SimTK::Transform X_F_FO = inBody("/jointset/knee_r/femur_r_offset", "femur_r"),
                         X_T_TO = inBody("/jointset/knee_r/tibia_r_offset", "tibia_r"),
                         X_F_FI = inBody("/bodyset/femur_r/femur_implant", "femur_r"),
                         X_T_TI = inBody("/bodyset/tibia_r/tibia_implant", "tibia_r");
  const mechanics::FramePoseRequest r =
      mechanics::parseFramePose(model::FrameTable(*m), "/bodyset/tibia_r/tibia_implant:/bodyset/femur_r/femur_implant", "test");
  model::Data d(*m);
  double worstP = 0, worstR = 0;
  const double flexions[] = {0.0, 0.35, 0.9, 1.4};
  for (double flex : flexions) {
    for (int c = 0; c < m->numCoordinates(); ++c) d.q[c] = m->coordinates()[static_cast<size_t>(c)].defaultValue;
    d.q[m->findCoordinate("knee_flex_r")->value] = flex;
    d.q[m->findCoordinate("knee_add_r")->value] = 0.04 * flex;
    d.q[m->findCoordinate("knee_rot_r")->value] = -0.1 * flex;
    d.q[m->findCoordinate("knee_tx_r")->value] = -0.004 * flex;
    mechanics::calcPositionKinematics(*m, d);
    // OpenSim's SpatialTransform by hand: R = R(a1, f1)·R(a2, f2)·R(a3, f3), p = Σ f_k a_k in the parent.
    SimTK::Rotation R;
    SimTK::Vec3 p(0);
    for (int k = 0; k < 6; ++k) {
      const model::TransformAxisSpec& ax = knee->axes[static_cast<size_t>(k)];
      const double x = ax.coordinates.empty() ? 0.0 : d.q[m->findCoordinate(ax.coordinates[0])->value];
      const double f = model::Function1D(ax.function).calc(x);
      const SimTK::Vec3 a(ax.axis[0], ax.axis[1], ax.axis[2]);
      if (k < 3) R = R * SimTK::Rotation(f, SimTK::UnitVec3(a));
      else p += f * a;
    }
    const SimTK::Transform X_FI_TI = ~X_F_FI * X_F_FO * SimTK::Transform(R, p) * ~X_T_TO * X_T_TI;
    const SimTK::Transform got = mechanics::calcFramePose(*m, d, r.child, r.parent);
    worstP = std::max(worstP, (got.p() - X_FI_TI.p()).norm());
    worstR = std::max(worstR, angleBetween(got.R(), X_FI_TI.R()));
  }
  std::printf("DM tibia_implant in femur_implant vs hand composition: %.2g m, %.2g rad\n", worstP, worstR);
  MYOKNEE_FIGURE("worst_translation_m", worstP);
  MYOKNEE_FIGURE("worst_rotation_rad", worstR);
  EXPECT_LT(worstP, 1e-15);
  EXPECT_LT(worstR, 1e-14);
}
