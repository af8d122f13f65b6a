// Physics tests of compile() and the kinematics/dynamics stages on small models written here.
#include "myoknee/demo/demo_knee.h"
#include "myoknee/demo/demo_model.h"
#include "myoknee/error.h"
#include "myoknee/mechanics/inverse_dynamics.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/data.h"

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include <random>

using namespace myoknee;

namespace {

Eigen::VectorXd randomCoordinates(const model::Model& m, std::mt19937& rng, double scale = 0.5) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd q(m.numCoordinates());
  for (int i = 0; i < q.size(); ++i) q[i] = m.coordinates()[i].defaultValue + u(rng);
  return q;
}

/// A single body hanging from ground by a joint about z, either a PinJoint or a CustomJoint
/// whose first rotation is a LinearFunction(1, 0) of the coordinate.
model::ModelSpec pendulum(bool custom) {
  model::ModelSpec s;
  s.name = custom ? "custom_pendulum" : "pin_pendulum";
  model::BodySpec b;
  b.name = "link";
  b.mass = 2.0;
  b.massCenter = {0.1, -0.3, 0.02};
  b.inertia = {0.02, 0.01, 0.03, 0.0004, -0.0003, 0.0002};
  s.bodies = {b};
  model::FrameSpec pf{"pivot", "ground", {0.1, 1.0, -0.2}, {0.3, -0.2, 0.5}};
  model::FrameSpec cf{"link_offset", "link", {0.0, 0.05, 0.01}, {-0.1, 0.2, 0.0}};
  s.frames = {pf, cf};
  model::JointSpec j;
  j.name = "hinge";
  j.parentFrame = "pivot";
  j.childFrame = "link_offset";
  j.coordinates = {"theta"};
  if (custom) {
    j.type = model::JointType::Custom;
    const model::Vec3 axes[6] = {model::Vec3::UnitZ(), model::Vec3::UnitX(), model::Vec3::UnitY(),
                                 model::Vec3::UnitX(), model::Vec3::UnitY(), model::Vec3::UnitZ()};
    for (int a = 0; a < 6; ++a) j.axes[a].axis = axes[a];
    j.axes[0].coordinates = {"theta"};
    j.axes[0].function = model::FunctionSpec::linear(1.0, 0.0);
  } else {
    j.type = model::JointType::Pin;
  }
  s.joints = {j};
  model::CoordinateSpec c;
  c.name = "theta";
  c.joint = "hinge";
  s.coordinates = {c};
  return s;
}

}  // namespace

TEST(Compile, DemoModelHasItsBodiesCoordinatesAndMarkers) {
  auto m = model::compile(demo::makeDemoLegSpec());
  EXPECT_EQ(m->numBodies(), 5);  // ground + 4
  EXPECT_EQ(m->numCoordinates(), 11);
  EXPECT_EQ(m->numMarkers(), 15);
  EXPECT_NEAR(m->totalMass(), 11.8 + 9.3 + 3.7 + 1.25, 1e-12);
  ASSERT_TRUE(m->findCoordinate("knee_angle_r"));
  EXPECT_EQ(m->coordinate(*m->findCoordinate("knee_angle_r")).joint, "knee_r");
}

TEST(Compile, TypedIdsIndexTheMusclesActuatorsAndContacts) {
  // MuscleId, ActuatorId and ContactId (model/ids.h) name the same elements as the vectors.
  const auto m = model::compile(demo::makeDemoKneeLegSpec());
  ASSERT_GT(m->numMuscles(), 0);
  ASSERT_GT(m->numActuators(), 0);
  ASSERT_GT(m->numContacts(), 0);
  EXPECT_EQ(m->numMuscles(), static_cast<int>(m->muscles().size()));
  EXPECT_EQ(m->numActuators(), static_cast<int>(m->actuators().size()));
  EXPECT_EQ(m->numContacts(), static_cast<int>(m->contacts().size()));
  for (int j = 0; j < m->numMuscles(); ++j) EXPECT_EQ(&m->muscle(model::MuscleId{j}), &m->muscles()[static_cast<size_t>(j)]);
  for (int k = 0; k < m->numActuators(); ++k) EXPECT_EQ(&m->actuator(model::ActuatorId{k}), &m->actuators()[static_cast<size_t>(k)]);
  for (int k = 0; k < m->numContacts(); ++k) EXPECT_EQ(&m->contact(model::ContactId{k}), &m->contacts()[static_cast<size_t>(k)]);
}

TEST(Compile, UnknownFrameIsAnInputError) {
  auto s = demo::makeDemoLegSpec();
  s.joints[1].parentFrame = "no_such_frame";
  try {
    model::compile(s);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_frame"), std::string::npos) << e.what();
  }
}

TEST(Compile, BodyWithTwoParentJointsIsAnInputError) {
  auto s = demo::makeDemoLegSpec();
  auto extra = s.joints[3];
  extra.name = "second_ankle";
  s.joints.push_back(extra);
  EXPECT_THROW(model::compile(s), InputError);
}

TEST(Kinematics, CustomJointWithLinearFunctionEqualsPinJoint) {
  auto pin = model::compile(pendulum(false));
  auto custom = model::compile(pendulum(true));
  model::Data dp(*pin), dc(*custom);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-2, 2);
  const auto link = *pin->findBody("link");
  for (int trial = 0; trial < 20; ++trial) {
    dp.q[0] = dc.q[0] = u(rng);
    dp.qdot[0] = dc.qdot[0] = u(rng);
    dp.qddot[0] = dc.qddot[0] = u(rng);
    mechanics::calcInverseDynamics(*pin, dp, {});
    mechanics::calcInverseDynamics(*custom, dc, {});
    const auto Xp = mechanics::getBodyTransform(*pin, dp, link);
    const auto Xc = mechanics::getBodyTransform(*custom, dc, link);
    EXPECT_LT((Xp.p() - Xc.p()).norm(), 1e-14);
    EXPECT_LT(std::abs(SimTK::Rotation(~Xp.R() * Xc.R()).convertRotationToAngleAxis()[0]), 1e-12);
    EXPECT_NEAR(dp.tau[0], dc.tau[0], 1e-12 * (1 + std::abs(dp.tau[0])));
  }
}

TEST(Kinematics, CustomJointRotationsAreABodyFixedSequence) {
  // OpenSim's SpatialTransform applies rotation1, then rotation2 about the once-rotated
  // axis, then rotation3: R = R(axis1, f1) R(axis2, f2) R(axis3, f3).
  auto m = model::compile(demo::makeDemoLegSpec());
  model::Data d(*m);
  d.q.setZero();
  const double tilt = 0.3, list = -0.2, rot = 0.5;
  d.q[m->findCoordinate("pelvis_tilt")->value] = tilt;
  d.q[m->findCoordinate("pelvis_list")->value] = list;
  d.q[m->findCoordinate("pelvis_rotation")->value] = rot;
  d.q[m->findCoordinate("pelvis_tx")->value] = 0.4;
  mechanics::calcPositionKinematics(*m, d);
  const auto X = mechanics::getBodyTransform(*m, d, *m->findBody("pelvis"));
  const SimTK::Rotation expected(SimTK::BodyRotationSequence, tilt, SimTK::ZAxis, list, SimTK::XAxis, rot, SimTK::YAxis);
  EXPECT_LT(std::abs(SimTK::Rotation(~expected * X.R()).convertRotationToAngleAxis()[0]), 1e-12);
  // Translations are along the parent (ground) axes.
  EXPECT_LT((X.p() - SimTK::Vec3(0.4, 0, 0)).norm(), 1e-14);
}

TEST(Kinematics, MarkerJacobianEqualsFiniteDifferences) {
  auto m = model::compile(demo::makeDemoLegSpec());
  model::Data d(*m);
  std::mt19937 rng(7);
  d.q = randomCoordinates(*m, rng);
  mechanics::calcPositionKinematics(*m, d);
  mechanics::calcMarkerJacobian(*m, d);
  const Eigen::MatrixXd J = d.markerJacobian;
  const Eigen::VectorXd q0 = d.q;
  const double h = 1e-6;
  double maxErr = 0;
  for (int c = 0; c < m->numCoordinates(); ++c) {
    std::vector<SimTK::Vec3> plus, minus;
    d.q = q0; d.q[c] += h;
    mechanics::calcPositionKinematics(*m, d);
    mechanics::calcMarkerPositions(*m, d);
    plus = d.markers_G;
    d.q = q0; d.q[c] -= h;
    mechanics::calcPositionKinematics(*m, d);
    mechanics::calcMarkerPositions(*m, d);
    minus = d.markers_G;
    for (int k = 0; k < m->numMarkers(); ++k)
      for (int r = 0; r < 3; ++r) maxErr = std::max(maxErr, std::abs((plus[k][r] - minus[k][r]) / (2 * h) - J(3 * k + r, c)));
  }
  std::printf("marker Jacobian max |J - FD| = %.3g m/unit\n", maxErr);
  EXPECT_LT(maxErr, 1e-8);
}

TEST(Dynamics, MassMatrixIsSymmetricPositiveDefinite) {
  auto m = model::compile(demo::makeDemoLegSpec());
  model::Data d(*m);
  std::mt19937 rng(3);
  d.q = randomCoordinates(*m, rng);
  mechanics::calcPositionKinematics(*m, d);
  SimTK::Matrix M;
  m->matter().calcM(d.state, M);
  Eigen::MatrixXd E(M.nrow(), M.ncol());
  for (int i = 0; i < M.nrow(); ++i)
    for (int j = 0; j < M.ncol(); ++j) E(i, j) = M(i, j);
  EXPECT_LT((E - E.transpose()).cwiseAbs().maxCoeff(), 1e-12 * E.cwiseAbs().maxCoeff());
  Eigen::LLT<Eigen::MatrixXd> llt(E);
  EXPECT_EQ(llt.info(), Eigen::Success);
}

TEST(Dynamics, InverseDynamicsOfFreeFallIsZero) {
  // Accelerations from forward dynamics under gravity alone must need no generalized force.
  auto m = model::compile(demo::makeDemoLegSpec());
  model::Data d(*m);
  std::mt19937 rng(11);
  d.q = randomCoordinates(*m, rng);
  d.qdot = randomCoordinates(*m, rng, 1.0) - d.q;
  mechanics::calcVelocityKinematics(*m, d);
  SimTK::Vector_<SimTK::SpatialVec> bodyForces(m->matter().getNumBodies(), SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
  for (size_t b = 1; b < m->bodies().size(); ++b)
    m->matter().addInStationForce(d.state, m->bodies()[b].mobod, m->bodies()[b].massCenter, m->bodies()[b].mass * m->gravity(), bodyForces);
  m->system().realize(d.state, SimTK::Stage::Dynamics);
  SimTK::Vector mobilityForces(d.state.getNU(), 0.0), udot;
  SimTK::Vector_<SimTK::SpatialVec> A_GB;
  m->matter().calcAccelerationIgnoringConstraints(d.state, mobilityForces, bodyForces, udot, A_GB);
  for (int i = 0; i < m->numCoordinates(); ++i) d.qddot[i] = udot[m->coordinates()[i].q];
  mechanics::calcInverseDynamics(*m, d, {});
  EXPECT_LT(d.tau.cwiseAbs().maxCoeff(), 1e-9) << d.tau.transpose();
}
