// The 1-DoF knee (mechanics/knee_coupling.h, io::writeCoupledKneeOsim): composition of the
// functions with the joints' linear axes, and DM.osim made 1-DoF, written, read back and posed over
// a flexion sweep against the 12-DoF model posed at the functions' values — every body's pose, the
// muscle lengths and the moment arms about flexion (the 12-DoF ones by the chain rule through the
// functions' derivatives) — and the in-memory coupled spec against the written file.
#include "myoknee/mechanics/knee_coupling.h"

#include "myoknee/error.h"
#include "myoknee/io/function_set.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/osim_knee_coupling.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/function.h"
#include "myoknee/model/model.h"
#include "myoknee/muscle/path.h"
#include "myoknee/units.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace myoknee;

namespace {

model::FunctionSpec spline(std::vector<double> x, std::vector<double> y) {
  model::FunctionSpec f;
  f.kind = model::FunctionSpec::Kind::SimmSpline;
  f.x = std::move(x);
  f.y = std::move(y);
  return f;
}

/// Synthetic secondary functions of flexion for DM's right knee over 0..120° (knots every 10°):
/// each coordinate's default plus a smooth motion of knee-like size (rotations 0.1 rad, translations
/// 5 mm; the patella flexes 0.7 rad per rad).
std::vector<io::NamedFunction> dmFunctions(const model::ModelSpec& spec) {
  const char* knee[] = {"knee_add_r", "knee_rot_r", "knee_tx_r", "knee_ty_r", "knee_tz_r"};
  const char* pf[] = {"pf_flex_r", "pf_rot_r", "pf_tilt_r", "pf_tx_r", "pf_ty_r", "pf_tz_r"};
  std::vector<io::NamedFunction> out;
  int k = 0;
  const auto add = [&](const char* joint, const char* name) {
    double q0 = 0;
    bool translation = std::string(name).find("_t") != std::string::npos && std::string(name) != "pf_tilt_r";
    for (const auto& c : spec.coordinates)
      if (c.name == name) q0 = c.defaultValue;
    std::vector<double> x, y;
    for (int i = 0; i <= 12; ++i) {
      const double t = i * 10 * kDegToRad;
      x.push_back(t);
      const double shape = std::sin(t + 0.3 * k) - std::sin(0.3 * k);
      y.push_back(q0 + (std::string(name) == "pf_flex_r" ? 0.7 * t : (translation ? 0.005 : 0.1) * shape));
    }
    out.push_back({io::coordinatePath(joint, name), spline(x, y)});
    ++k;
  };
  for (const char* c : knee) add("knee_r", c);
  for (const char* c : pf) add("pf_r", c);
  return out;
}

/// Largest rotation angle [rad] and translation [m] between two poses.
std::pair<double, double> poseDifference(const SimTK::Transform& a, const SimTK::Transform& b) {
  const SimTK::Mat33 R = (~a.R() * b.R()).asMat33();
  const double c = std::clamp((R(0, 0) + R(1, 1) + R(2, 2) - 1) / 2, -1.0, 1.0);
  // acos loses precision near 1: the angle from the skew part instead.
  const double s = std::sqrt(std::pow(R(2, 1) - R(1, 2), 2) + std::pow(R(0, 2) - R(2, 0), 2) + std::pow(R(1, 0) - R(0, 1), 2)) / 2;
  return {std::atan2(s, c), (a.p() - b.p()).norm()};
}

}  // namespace

TEST(MechanicsKneeCoupling, ComposeLinearIsTheSameKindOfFunctionWithItsValuesMapped) {
  const model::FunctionSpec f = spline({0, 0.3, 0.7, 1.2, 2.0}, {0.01, -0.02, 0.05, 0.03, -0.04});
  const model::Function1D F(f);
  const model::Function1D neg(mechanics::composeLinear(f, -1, 0, "test")), lin(mechanics::composeLinear(f, 2.5, 0.1, "test"));
  EXPECT_EQ(mechanics::composeLinear(f, -1, 0, "test").kind, model::FunctionSpec::Kind::SimmSpline);
  double negErr = 0, linErr = 0;
  for (double x = -0.5; x <= 2.5; x += 0.01)
    for (int order = 0; order <= 2; ++order) {
      negErr = std::max(negErr, std::abs(neg.calc(x, order) + F.calc(x, order)));
      linErr = std::max(linErr, std::abs(lin.calc(x, order) - (2.5 * F.calc(x, order) + (order == 0 ? 0.1 : 0.0))));
    }
  EXPECT_EQ(negErr, 0.0);  // negation is exact in every operation of the spline
  EXPECT_LT(linErr, 4e-15);  // round-off of a·y + b on values and derivatives up to about 1
  // A multiplier folds into its inner function; a linear function stays linear.
  model::FunctionSpec m;
  m.kind = model::FunctionSpec::Kind::Multiplier;
  m.scale = 3;
  m.inner = std::make_shared<const model::FunctionSpec>(f);
  const model::FunctionSpec mc = mechanics::composeLinear(m, 2, 0, "test");
  EXPECT_EQ(mc.kind, model::FunctionSpec::Kind::SimmSpline);
  EXPECT_DOUBLE_EQ(model::Function1D(mc).calc(0.5), 6 * F.calc(0.5));
  const model::FunctionSpec l = mechanics::composeLinear(model::FunctionSpec::linear(0.5, 0.2), -1, 0.1, "test");
  EXPECT_EQ(l.coefficients, (std::vector<double>{-0.5, -0.1}));
  model::FunctionSpec g = f;
  g.kind = model::FunctionSpec::Kind::GCVSpline;
  EXPECT_THROW(mechanics::composeLinear(g, 2, 0, "test"), InputError);
  EXPECT_NO_THROW(mechanics::composeLinear(g, 1, 0, "test"));
}

// DM.osim made 1-DoF with the synthetic functions, written and read back, against DM.osim posed at
// the functions' values over −10..130° (the functions' knots span 0..120°: both ends extrapolate).
TEST(MechanicsKneeCoupling, DmOneDofModelReadBackPosesEveryBodyAsTheFunctions) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const model::ModelSpec spec12 = io::readOsim(test::dataPath("dm/DM.osim"));
  const auto functions = dmFunctions(spec12);
  const std::filesystem::path dir = test::tempDir("knee-coupling");
  const std::string fnFile = (dir / "functions.xml").string(), out = (dir / "DM_1dof.osim").string();
  io::writeFunctionSet(fnFile, "dm_functions", functions);

  const io::OsimKneeCoupling k = mechanics::planKneeCoupling(spec12, io::readFunctionSet(fnFile), fnFile, {});
  EXPECT_EQ(k.flexion, "knee_flex_r");
  EXPECT_EQ(k.kneeJoint, "knee_r");
  EXPECT_EQ(k.patellaJoint, "pf_r");
  EXPECT_EQ(k.removedCoordinates.size(), 11u);
  EXPECT_EQ(k.axes.size(), 11u);  // 5 of the knee (flexion's own axis stays), 6 of the patella
  ASSERT_TRUE(k.coupler);
  EXPECT_EQ(k.coupler->dependentCoordinate, "knee_flex_r_beta");
  // 149 ligaments, 2 contacts, 11 springs; the 3 implant meshes.
  EXPECT_EQ(k.removedForces.size(), 149u + 2u + 11u);
  EXPECT_EQ(k.removedContactMeshes.size(), 3u);
  ASSERT_EQ(k.extensions.size(), 4u);  // recfem, vasint, vaslat, vasmed
  io::writeCoupledKneeOsim(test::dataPath("dm/DM.osim"), k, "test", out);

  const model::ModelSpec spec1 = io::readOsim(out);
  EXPECT_EQ(spec1.coordinates.size(), spec12.coordinates.size() - 10);  // 11 removed, the patella's 1 added
  EXPECT_TRUE(spec1.ligaments.empty());
  EXPECT_TRUE(spec1.contacts.empty());
  ASSERT_EQ(spec1.couplers.size(), 1u);
  const auto m12 = model::compile(spec12, model::CompileOptions::withoutContact());
  const auto m1 = model::compile(spec1, model::CompileOptions::withoutContact());
  const auto mApplied = model::compile(mechanics::applyKneeCoupling(spec12, k), model::CompileOptions::withoutContact());
  ASSERT_EQ(m1->numCoordinates(), mApplied->numCoordinates());
  model::Data d12(*m12), d1(*m1), dA(*mApplied);
  const model::CoordinateId flex12 = m12->requireCoordinate("knee_flex_r", "test"), flex1 = m1->requireCoordinate("knee_flex_r", "test");
  std::vector<std::pair<model::CoordinateId, model::Function1D>> secondary;
  for (const auto& f : functions) secondary.emplace_back(m12->requireCoordinate(f.name.substr(f.name.rfind('/') + 1), "test"), f.function);

  double tibiaRot = 0, tibiaPos = 0, patellaRot = 0, patellaPos = 0, anyBody = 0, writtenVsApplied = 0, lengthErr = 0, armErr = 0;
  int steps = 0, armsCompared = 0;
  Eigen::VectorXd r12(m12->numCoordinates()), r1(m1->numCoordinates());
  for (double deg = -10; deg <= 130 + 1e-9; deg += 2.5, ++steps) {
    const double t = deg * kDegToRad;
    d12.q[flex12.value] = t;
    for (const auto& [id, f] : secondary) d12.q[id.value] = f.calc(t);
    d1.q[flex1.value] = t;
    model::applyCouplers(*m1, d1.q);
    dA.q = d1.q;
    model::calcPositionKinematics(*m12, d12);
    model::calcPositionKinematics(*m1, d1);
    model::calcPositionKinematics(*mApplied, dA);
    for (const auto& b : m1->bodies()) {
      const auto id1 = m1->requireBody(b.name, "test");
      const auto [rot, pos] = poseDifference(mechanics::getBodyTransform(*m1, d1, id1),
                                             mechanics::getBodyTransform(*m12, d12, m12->requireBody(b.name, "test")));
      anyBody = std::max({anyBody, rot, pos});
      if (b.name == "tibia_r") tibiaRot = std::max(tibiaRot, rot), tibiaPos = std::max(tibiaPos, pos);
      if (b.name == "patella_r") patellaRot = std::max(patellaRot, rot), patellaPos = std::max(patellaPos, pos);
      const auto [ra, pa] = poseDifference(mechanics::getBodyTransform(*m1, d1, id1),
                                           mechanics::getBodyTransform(*mApplied, dA, mApplied->requireBody(b.name, "test")));
      writtenVsApplied = std::max({writtenVsApplied, ra, pa});
    }
    // Muscles: lengths equal; moment arms about flexion equal the 12-DoF chain rule (the extended
    // ones, continued along the patellar tendon, are compared in CliCoupleKnee with DM's own
    // passive-flexion functions: these synthetic ones do not keep the tendon's length).
    for (size_t i = 0; i < m1->muscles().size(); ++i) {
      const auto& mu1 = m1->muscles()[i];
      const auto& mu12 = m12->muscles()[i];
      ASSERT_EQ(mu1.name, mu12.name);
      muscle::calcPathState(*m1, d1, mu1.path, false, d1.pathState);
      const double l1 = d1.pathState.length;
      muscle::calcMomentArms(*m1, d1, mu1.path, d1.pathState, r1);
      muscle::calcPathState(*m12, d12, mu12.path, false, d12.pathState);
      const double l12 = d12.pathState.length;
      muscle::calcMomentArms(*m12, d12, mu12.path, d12.pathState, r12);
      bool extended = false;
      for (const auto& x : k.extensions) extended |= x.muscle == mu1.name;
      if (extended) continue;
      lengthErr = std::max(lengthErr, std::abs(l1 - l12));
      double arm12 = r12[flex12.value];
      for (const auto& [id, f] : secondary) arm12 += r12[id.value] * f.calc(t, 1);
      const double arm1 = r1[flex1.value] + r1[m1->requireCoordinate("knee_flex_r_beta", "test").value];
      if (std::abs(arm12) > 1e-6) ++armsCompared;
      armErr = std::max(armErr, std::abs(arm1 - arm12));
    }
  }
  std::printf("DM 1-DoF read back vs DM 12-DoF at the functions' values, %d flexions -10..130 deg: tibia %.3g rad / %.3g m, patella "
              "%.3g rad / %.3g m, any body %.3g; written vs in-memory %.3g; muscle lengths %.3g m, moment arms about flexion %.3g m "
              "(%d nonzero compared)\n",
              steps, tibiaRot, tibiaPos, patellaRot, patellaPos, anyBody, writtenVsApplied, lengthErr, armErr, armsCompared);
  MYOKNEE_FIGURE("tibia_rotation_rad", tibiaRot);
  MYOKNEE_FIGURE("tibia_translation_m", tibiaPos);
  MYOKNEE_FIGURE("patella_rotation_rad", patellaRot);
  MYOKNEE_FIGURE("patella_translation_m", patellaPos);
  MYOKNEE_FIGURE("muscle_length_m", lengthErr);
  MYOKNEE_FIGURE("moment_arm_m", armErr);
  EXPECT_EQ(steps, 57);
  EXPECT_LT(tibiaRot, 1e-15);
  EXPECT_LT(tibiaPos, 1e-15);
  EXPECT_LT(patellaRot, 1e-15);
  EXPECT_LT(patellaPos, 1e-15);
  EXPECT_LT(anyBody, 1e-15);
  EXPECT_EQ(writtenVsApplied, 0.0);
  EXPECT_LT(lengthErr, 1e-15);
  EXPECT_LT(armErr, 1e-16);
  EXPECT_GT(armsCompared, 500);
}
