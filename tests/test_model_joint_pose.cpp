// Coordinates of a linear 6-DoF joint from its pose, and the forward map against the compiled
// mobilizer.
#include "myoknee/model/joint_pose.h"

#include "myoknee/io/osim.h"
#include "myoknee/model/data.h"
#include "myoknee/model/frame_resolver.h"
#include "myoknee/model/model.h"
#include "myoknee/model/realize.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <random>

using namespace myoknee;
using namespace myoknee::model;

namespace {

JointSpec kneeLike(bool mirrored) {
  JointSpec j;
  j.name = "knee";
  j.coordinates = {"flex", "add", "rot", "tx", "ty", "tz"};
  const Vec3 axes[6] = {Vec3::UnitZ(), Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  const double slopes[6] = {-1, 1, 1, 1, 1, 1};
  for (int i = 0; i < 6; ++i) {
    j.axes[i].coordinates = {j.coordinates[i]};
    j.axes[i].axis = axes[i];
    if (mirrored) j.axes[i].axis = i < 3 ? Vec3(-axes[i][0], -axes[i][1], axes[i][2]) : Vec3(axes[i][0], axes[i][1], -axes[i][2]);
    j.axes[i].function = FunctionSpec::linear(slopes[i], i == 4 ? 0.001 : 0.0);
  }
  return j;
}

}  // namespace

TEST(JointPose, CoordinatesRoundTripThroughThePose) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> angle(-0.8, 0.8), shift(-0.02, 0.02);
  for (bool mirrored : {false, true}) {
    const JointSpec j = kneeLike(mirrored);
    ASSERT_TRUE(isLinearSixDofJoint(j));
    for (int k = 0; k < 100; ++k) {
      const std::vector<double> q{angle(rng), angle(rng), angle(rng), shift(rng), shift(rng), shift(rng)};
      Eigen::Matrix3d R;
      Eigen::Vector3d p;
      calcLinearJointPose(j, q, R, p);
      const std::vector<double> back = solveJointCoordinates(j, R, p, "test");
      for (int i = 0; i < 6; ++i) EXPECT_NEAR(back[i], q[i], 1e-13) << i;
    }
  }
}

TEST(JointPose, AMirroredJointGivesTheMirroredPoseForTheSameCoordinates) {
  const JointSpec right = kneeLike(false), left = kneeLike(true);
  const std::vector<double> q{0.7, -0.1, 0.2, 0.004, -0.01, 0.006};
  Eigen::Matrix3d Rr, Rl;
  Eigen::Vector3d pr, pl;
  calcLinearJointPose(right, q, Rr, pr);
  calcLinearJointPose(left, q, Rl, pl);
  const Eigen::Matrix3d M = Eigen::Vector3d(1, 1, -1).asDiagonal();
  EXPECT_LT((Rl - M * Rr * M).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((pl - M * pr).cwiseAbs().maxCoeff(), 1e-17);
}

TEST(JointPose, RefusesJointsItCannotInvert) {
  JointSpec j = kneeLike(false);
  j.axes[1].function = FunctionSpec::constant(0.2);
  EXPECT_FALSE(isLinearSixDofJoint(j));
  test::expectInputError([&] { solveJointCoordinates(j, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), "m.osim"); },
                         {"m.osim", "joint knee", "LinearFunction"});
}

TEST(JointPose, ForwardMapEqualsTheCompiledKneeOfDM) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const ModelSpec spec = io::readOsim(test::dataPath("dm/DM.osim"));
  const auto model = compile(spec, CompileOptions::withoutContact());
  Data data(*model);
  const JointSpec* knee = nullptr;
  for (const auto& j : spec.joints)
    if (j.name == "knee_r") knee = &j;
  ASSERT_TRUE(knee && isLinearSixDofJoint(*knee));
  std::vector<double> q{0.6, 0.05, -0.1, 0.003, -0.004, 0.002};
  for (size_t i = 0; i < 6; ++i) data.q[model->requireCoordinate(knee->coordinates[i], "test").value] = q[i];
  calcPositionKinematics(*model, data);
  const auto& matter = model->matter();
  const SimTK::Transform X_Gf = matter.getMobilizedBody(model->body(model->requireBody("femur_r", "t")).mobod).getBodyTransform(data.state);
  const SimTK::Transform X_Gt = matter.getMobilizedBody(model->body(model->requireBody("tibia_r", "t")).mobod).getBodyTransform(data.state);
  const SimTK::Transform X_ft = ~X_Gf * X_Gt;
  const FrameResolver frames(spec);
  const SimTK::Transform F = frames.resolve(knee->parentFrame, "t").X_BF, M = frames.resolve(knee->childFrame, "t").X_BF;
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  calcLinearJointPose(*knee, q, R, p);
  SimTK::Mat33 Rm;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Rm[r][c] = R(r, c);
  const SimTK::Transform J(SimTK::Rotation(Rm), SimTK::Vec3(p[0], p[1], p[2]));
  const SimTK::Transform mine = F * J * ~M;
  EXPECT_LT((mine.p() - X_ft.p()).norm(), 1e-15);
  EXPECT_LT((mine.R().asMat33() - X_ft.R().asMat33()).norm(), 1e-14);
}
