// Knee equilibrium solver on a toy system with a known equilibrium: a block on a planar joint
// (rotation about z, then x and y translations) held by linear SpringGeneralizedForces under
// gravity, its centre of mass 0.1 m off the rotation axis. Potential
//   V = m g (ty + e sin θ) + ½ kθ θ² + ½ kx tx² + ½ ky ty²,
// so at equilibrium tx = 0, ty = −m g / ky and kθ θ = −m g e cos θ.
#include "myoknee/mechanics/knee_equilibrium.h"

#include "myoknee/model/data.h"
#include "figures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace myoknee;

namespace {

constexpr double kMass = 2.0, kOffset = 0.1, kRotK = 3.0, kTxK = 500.0, kTyK = 2000.0, kG = 9.80665;

std::unique_ptr<const model::Model> toyModel() {
  model::ModelSpec s;
  s.name = "toy_springs";
  s.file = "<toy>";
  model::BodySpec b;
  b.name = "block";
  b.mass = kMass;
  b.massCenter = model::Vec3(kOffset, 0, 0);
  b.inertia = {0.01, 0.01, 0.01, 0, 0, 0};
  s.bodies.push_back(b);
  model::JointSpec j;
  j.name = "toy";
  j.parentFrame = "ground";
  j.childFrame = "block";
  const std::array<const char*, 6> coords{"rz", "", "", "tx", "ty", ""};
  const std::array<model::Vec3, 6> axes{model::Vec3::UnitZ(), model::Vec3::UnitX(), model::Vec3::UnitY(),
                                        model::Vec3::UnitX(), model::Vec3::UnitY(), model::Vec3::UnitZ()};
  for (int a = 0; a < 6; ++a) {
    j.axes[a].axis = axes[a];
    if (coords[a][0]) {
      j.axes[a].coordinates = {coords[a]};
      j.axes[a].function = model::FunctionSpec::linear(1, 0);
      j.coordinates.push_back(coords[a]);
    }
  }
  s.joints.push_back(j);
  auto coordinate = [](const char* n, model::MotionType t) {
    model::CoordinateSpec c;
    c.name = n;
    c.joint = "toy";
    c.motionType = t;
    c.rangeMin = -1;
    c.rangeMax = 1;
    return c;
  };
  s.coordinates = {coordinate("rz", model::MotionType::Rotational), coordinate("tx", model::MotionType::Translational),
                   coordinate("ty", model::MotionType::Translational)};
  auto spring = [](const char* c, double k) {
    model::SpringGeneralizedForceSpec f;
    f.name = std::string(c) + "_spring";
    f.coordinate = c;
    f.stiffness = k;
    f.viscosity = 1;
    return f;
  };
  s.springs = {spring("rz", kRotK), spring("tx", kTxK), spring("ty", kTyK)};
  return model::compile(s, model::CompileOptions::withoutContact());
}

/// kθ θ + m g e cos θ = 0 by scalar Newton.
double exactAngle() {
  double t = 0;
  for (int i = 0; i < 50; ++i) t -= (kRotK * t + kMass * kG * kOffset * std::cos(t)) / (kRotK - kMass * kG * kOffset * std::sin(t));
  return t;
}

mechanics::EquilibriumOptions toyOptions(const model::Model& m) {
  mechanics::EquilibriumOptions o;
  o.secondary = mechanics::coordinatesByName(m, {"rz", "tx", "ty"}, "test");
  o.forceTolerance = 1e-9;
  o.momentTolerance = 1e-10;
  o.maxRotationStep = 0.2;
  o.maxTranslationStep = 0.05;
  return o;
}

}  // namespace

TEST(KneeEquilibrium, NewtonFindsTheEquilibriumOfABlockOnSprings) {
  const auto model = toyModel();
  model::Data data(*model);
  const auto o = toyOptions(*model);
  mechanics::EquilibriumWorkspace ws(*model, o);
  data.q << 0.3, 0.02, 0.0;
  const auto rep = mechanics::solveKneeEquilibrium(*model, data, {}, o, ws);
  const double theta = exactAngle();
  std::printf("toy Newton: %s in %d iterations (%d residual evaluations); θ %.10f (exact %.10f), ty %.10f (exact %.10f)\n",
              mechanics::toString(rep.status), rep.newtonIterations, rep.residualEvaluations, data.q[0], theta, data.q[2],
              -kMass * kG / kTyK);
  const double eTheta = std::abs(data.q[0] - theta), eTy = std::abs(data.q[2] + kMass * kG / kTyK);
  std::printf("toy Newton: |θ − exact| %.3g rad, |tx| %.3g m, |ty − exact| %.3g m\n", eTheta, std::abs(data.q[1]), eTy);
  MYOKNEE_FIGURE("iterations", rep.newtonIterations);
  MYOKNEE_FIGURE("worst_error", std::max({eTheta, eTy, std::abs(data.q[1])}));
  ASSERT_EQ(rep.status, mechanics::EquilibriumStatus::Converged);
  EXPECT_LE(rep.residualNorm, 1.0);
  EXPECT_NEAR(data.q[0], theta, 1e-12);
  EXPECT_NEAR(data.q[1], 0.0, 1e-12);
  EXPECT_NEAR(data.q[2], -kMass * kG / kTyK, 1e-12);
  EXPECT_EQ(rep.newtonIterations, 7);
}

TEST(KneeEquilibrium, JacobianMatchesTheAnalyticStiffness) {
  const auto model = toyModel();
  model::Data data(*model);
  const auto o = toyOptions(*model);
  mechanics::EquilibriumWorkspace ws(*model, o);
  data.q << 0.4, 0.01, -0.02;
  Eigen::VectorXd r(3);
  Eigen::MatrixXd J(3, 3);
  mechanics::calcEquilibriumJacobian(*model, data, {}, o.residual, ws.residual, r, J);
  // r = −∂V/∂q; its derivative is −∂²V/∂q².
  const double t = 0.4;
  EXPECT_NEAR(r[0], -(kRotK * t + kMass * kG * kOffset * std::cos(t)), 1e-9);
  EXPECT_NEAR(r[1], -kTxK * 0.01, 1e-9);
  EXPECT_NEAR(r[2], -(kTyK * -0.02 + kMass * kG), 1e-9);
  EXPECT_NEAR(J(0, 0), -(kRotK - kMass * kG * kOffset * std::sin(t)), 1e-5);
  EXPECT_NEAR(J(1, 1), -kTxK, 1e-3);
  EXPECT_NEAR(J(2, 2), -kTyK, 1e-3);
  EXPECT_NEAR(J(0, 1), 0.0, 1e-5);
  EXPECT_NEAR(J(2, 0), 0.0, 1e-5);
}

TEST(KneeEquilibrium, SettleAloneReachesTheSameEquilibrium) {
  const auto model = toyModel();
  model::Data data(*model);
  auto o = toyOptions(*model);
  o.forceTolerance = 1e-6;
  o.momentTolerance = 1e-7;
  o.settle.maxSteps = 500;
  mechanics::EquilibriumWorkspace ws(*model, o);
  data.q << 0.3, 0.02, 0.0;
  const auto rep = mechanics::settleKneeEquilibrium(*model, data, {}, o, ws);
  std::printf("toy settle: %s in %d steps; θ %.8f (exact %.8f)\n", mechanics::toString(rep.status), rep.settleSteps,
              data.q[0], exactAngle());
  std::printf("toy settle: |θ − exact| %.3g rad, |ty − exact| %.3g m\n", std::abs(data.q[0] - exactAngle()),
              std::abs(data.q[2] + kMass * kG / kTyK));
  MYOKNEE_FIGURE("settle_steps", rep.settleSteps);
  ASSERT_TRUE(rep.converged());
  EXPECT_LE(rep.settleSteps, 30);  // 22
  MYOKNEE_FIGURE("angle_error", std::abs(data.q[0] - exactAngle()));
  EXPECT_NEAR(data.q[0], exactAngle(), 2e-8);          // 5.2e-9: the settle's looser tolerance
  EXPECT_NEAR(data.q[2], -kMass * kG / kTyK, 2e-12);   // 3.5e-13
}

TEST(KneeEquilibrium, AnUnconvergedSolveIsReportedAsSuch) {
  const auto model = toyModel();
  model::Data data(*model);
  auto o = toyOptions(*model);
  o.maxIterations = 1;
  o.settleFallback = false;
  mechanics::EquilibriumWorkspace ws(*model, o);
  data.q << 0.9, 0.5, 0.5;
  const auto rep = mechanics::solveKneeEquilibrium(*model, data, {}, o, ws);
  EXPECT_FALSE(rep.converged());
  EXPECT_EQ(rep.status, mechanics::EquilibriumStatus::MaxIterations);
  EXPECT_GT(rep.residualNorm, 1.0);
}

TEST(KneeEquilibrium, BoundsHoldTheIterates) {
  const auto model = toyModel();
  model::Data data(*model);
  auto o = toyOptions(*model);
  o.settleFallback = false;
  mechanics::EquilibriumWorkspace ws(*model, o);
  ws.upper[2] = -0.001;  // ty may not rise above −1 mm; its equilibrium (−9.8 mm) is inside
  ws.lower[2] = -0.005;  // …but not below −5 mm: the equilibrium is outside, the solve must fail
  data.q << 0.0, 0.0, -0.002;
  const auto rep = mechanics::solveKneeEquilibrium(*model, data, {}, o, ws);
  EXPECT_FALSE(rep.converged());
  EXPECT_GE(data.q[2], -0.005);
}

TEST(KneeEquilibrium, AnExternalForceShiftsTheEquilibriumByForceOverStiffness) {
  const auto model = toyModel();
  model::Data data(*model);
  const auto o = toyOptions(*model);
  mechanics::EquilibriumWorkspace ws(*model, o);
  // 10 N along ground x at the centre of mass, plus a 0.2 N·m free torque about z.
  mechanics::EquilibriumLoads loads;
  mechanics::BodyLoad l;
  l.body = model->requireBody("block", "test");
  l.p_BP = SimTK::Vec3(kOffset, 0, 0);
  l.force_G = SimTK::Vec3(10, 0, 0);
  l.torque_G = SimTK::Vec3(0, 0, 0.2);
  loads.external.push_back(l);
  const auto rep = mechanics::solveKneeEquilibrium(*model, data, loads, o, ws);
  ASSERT_TRUE(rep.converged());
  // Rotation: kθ θ = −m g e cos θ − F e sin θ + 0.2 (the x force at the offset centre of mass).
  const double t = data.q[0];
  const double eTx = std::abs(data.q[1] - 10.0 / kTxK);
  const double eRot = std::abs(kRotK * t + kMass * kG * kOffset * std::cos(t) + 10 * kOffset * std::sin(t) - 0.2);
  std::printf("toy with an external load: |tx − F/k| %.3g m, rotation balance %.3g N·m\n", eTx, eRot);
  MYOKNEE_FIGURE("tx_error", eTx);
  MYOKNEE_FIGURE("rotation_balance", eRot);
  EXPECT_LT(eTx, 1e-13);
  EXPECT_LT(eRot, 1e-11);
}
