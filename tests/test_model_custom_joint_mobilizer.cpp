// Our CustomJoint mobilizer against Simbody's FunctionBased mobilizer (what OpenSim uses) on real
// joints: transform, velocity, acceleration and the generalized forces of applied body forces.
#include "myoknee/io/osim.h"
#include "myoknee/model/custom_joint_mobilizer.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <random>

using namespace myoknee;

namespace {

/// A Function1D seen by Simbody's FunctionBased mobilizer (the reference implementation).
class AxisFunction final : public SimTK::Function {
 public:
  AxisFunction(std::shared_ptr<const model::Function1D> f, int nargs) : f_(std::move(f)), nargs_(nargs) {}
  SimTK::Real calcValue(const SimTK::Vector& x) const override { return f_->calc(nargs_ ? x[0] : 0.0, 0); }
  SimTK::Real calcDerivative(const SimTK::Array_<int>& d, const SimTK::Vector& x) const override {
    return nargs_ ? f_->calc(x[0], static_cast<int>(d.size())) : 0.0;
  }
  int getArgumentSize() const override { return nargs_; }
  int getMaxDerivativeOrder() const override { return 3; }
  SimTK::Function* clone() const override { return new AxisFunction(*this); }

 private:
  std::shared_ptr<const model::Function1D> f_;
  int nargs_;
};

/// One body on a CustomJoint to ground, built with either mobilizer.
struct OneJoint {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::MobilizedBody mobod;
  SimTK::State state;
};

void build(OneJoint& s, const model::JointSpec& j, bool ours, model::CustomJointBias bias = model::CustomJointBias::FunctionBased) {
  const SimTK::Body::Rigid body(SimTK::MassProperties(2.5, SimTK::Vec3(0.01, -0.02, 0.03), SimTK::Inertia(0.05, 0.04, 0.03)));
  const SimTK::Transform X_PF(SimTK::Rotation(0.3, SimTK::UnitVec3(1, 2, 3)), SimTK::Vec3(0.1, -0.2, 0.05));
  const SimTK::Transform X_BM(SimTK::Rotation(-0.2, SimTK::UnitVec3(0, 1, 1)), SimTK::Vec3(-0.03, 0.02, 0.01));
  model::CustomJointAxes axes;
  std::vector<const SimTK::Function*> functions;
  std::vector<std::vector<int>> coords;
  std::vector<SimTK::Vec3> axisVectors;
  for (int a = 0; a < 6; ++a) {
    const auto& ax = j.axes[a];
    axes.function[a] = std::make_shared<model::Function1D>(ax.function);
    std::vector<int> idx;
    for (const auto& cn : ax.coordinates)
      idx.push_back(static_cast<int>(std::find(j.coordinates.begin(), j.coordinates.end(), cn) - j.coordinates.begin()));
    axes.coordinate[a] = idx.empty() ? -1 : idx[0];
    axes.axis[a] = SimTK::UnitVec3(ax.axis[0], ax.axis[1], ax.axis[2]);
    functions.push_back(new AxisFunction(axes.function[a], static_cast<int>(idx.size())));
    coords.push_back(idx);
    axisVectors.push_back(SimTK::Vec3(axes.axis[a]));
  }
  const int nq = static_cast<int>(j.coordinates.size());
  if (ours) {
    s.mobod = model::addCustomJointMobilizer(s.matter, s.matter.updGround(), X_PF, body, X_BM, nq, axes, bias);
    for (auto* f : functions) delete f;
  } else {
    s.mobod = SimTK::MobilizedBody::FunctionBased(s.matter.updGround(), X_PF, body, X_BM, nq, functions, coords, axisVectors);
  }
  s.state = s.system.realizeTopology();
}

double maxAbs(const SimTK::Vector& v) {
  double m = 0;
  for (int i = 0; i < v.size(); ++i) m = std::max(m, std::abs(v[i]));
  return m;
}

struct Comparison {
  double kinematics = 0;      ///< transform and velocity, ours vs FunctionBased
  double dynamics = 0;        ///< acceleration and residual generalized forces, ours vs FunctionBased
  double oursVsFd = 0;        ///< our acceleration vs the finite-difference derivative of the velocity
  double simbodyVsFd = 0;     ///< FunctionBased's acceleration vs the same
};

/// Compares our mobilizer (with the given bias) with FunctionBased at random states.
Comparison compareJoint(const model::JointSpec& j, model::CustomJointBias bias) {
  OneJoint ref, ours;
  build(ref, j, false);
  build(ours, j, true, bias);
  const int nq = static_cast<int>(j.coordinates.size());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  Comparison c;
  for (int trial = 0; trial < 20; ++trial) {
    SimTK::Vector q(nq), u(nq), udot(nq);
    for (int k = 0; k < nq; ++k) q[k] = 0.8 * U(rng), u[k] = 2 * U(rng), udot[k] = 5 * U(rng);
    SimTK::Vector_<SimTK::SpatialVec> bodyForces(2, SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
    bodyForces[1] = SimTK::SpatialVec(SimTK::Vec3(U(rng), U(rng), U(rng)), SimTK::Vec3(10 * U(rng), 10 * U(rng), 10 * U(rng)));
    SimTK::Vector residual[2];
    SimTK::Transform X[2];
    SimTK::SpatialVec V[2], A[2];
    OneJoint* sys[2] = {&ref, &ours};
    for (int w = 0; w < 2; ++w) {
      OneJoint& s = *sys[w];
      s.state.updQ() = q;
      s.state.updU() = u;
      s.system.realize(s.state, SimTK::Stage::Velocity);
      X[w] = s.mobod.getBodyTransform(s.state);
      V[w] = s.mobod.getBodyVelocity(s.state);
      SimTK::Vector_<SimTK::SpatialVec> A_GB;
      s.matter.calcBodyAccelerationFromUDot(s.state, udot, A_GB);
      A[w] = A_GB[1];
      s.matter.calcResidualForceIgnoringConstraints(s.state, SimTK::Vector(nq, 0.0), bodyForces, udot, residual[w]);
    }
    c.kinematics = std::max({c.kinematics, (X[0].p() - X[1].p()).norm(),
                             std::abs((~X[0].R() * X[1].R()).convertRotationToAngleAxis()[0]), (V[0][0] - V[1][0]).norm(),
                             (V[0][1] - V[1][1]).norm()});
    c.dynamics = std::max({c.dynamics, (A[0][0] - A[1][0]).norm(), (A[0][1] - A[1][1]).norm(), maxAbs(residual[0] - residual[1])});
    // The true acceleration: central difference of the velocity along q(t) = q + t u + t²/2 udot, u(t) = u + t udot.
    const double h = 1e-6;
    SimTK::SpatialVec Vp, Vm;
    for (int sgn : {1, -1}) {
      ours.state.updQ() = q + (sgn * h) * u + (0.5 * h * h) * udot;
      ours.state.updU() = u + (sgn * h) * udot;
      ours.system.realize(ours.state, SimTK::Stage::Velocity);
      (sgn > 0 ? Vp : Vm) = ours.mobod.getBodyVelocity(ours.state);
    }
    const SimTK::SpatialVec Afd = (Vp - Vm) / (2 * h);
    c.oursVsFd = std::max({c.oursVsFd, (A[1][0] - Afd[0]).norm(), (A[1][1] - Afd[1]).norm()});
    c.simbodyVsFd = std::max({c.simbodyVsFd, (A[0][0] - Afd[0]).norm(), (A[0][1] - Afd[1]).norm()});
  }
  return c;
}

model::JointSpec joint(const model::ModelSpec& spec, const std::string& name) {
  for (const auto& j : spec.joints)
    if (j.name == name) return j;
  ADD_FAILURE() << "no joint " << name;
  return {};
}

}  // namespace

TEST(CustomJointMobilizer, DefaultEqualsSimbodyFunctionBasedOnEveryCustomJointOfTheSharedModels) {
  int checked = 0;
  double worst = 0;
  for (const std::string file : {"ps/models/GC5.osim", "dm-bouncy/model/P1_lenhart2015.osim", "jam-walking/model/lenhart2015.osim", "dm/DM.osim"}) {
    MYOKNEE_REQUIRE_DATA(file);
    const auto spec = io::readOsim(test::dataPath(file));
    for (const auto& j : spec.joints) {
      if (j.type != model::JointType::Custom) continue;
      const Comparison c = compareJoint(j, model::CustomJointBias::FunctionBased);
      std::printf("%-40s %-18s vs FunctionBased: kinematics %.3g, acceleration and residual forces %.3g\n", file.c_str(),
                  j.name.c_str(), c.kinematics, c.dynamics);
      EXPECT_LT(c.kinematics, 1e-12) << file << " " << j.name;
      EXPECT_LT(c.dynamics, 1e-11) << file << " " << j.name;
      worst = std::max({worst, c.kinematics, c.dynamics});
      ++checked;
    }
  }
  MYOKNEE_FIGURE("joints", checked);
  MYOKNEE_FIGURE("worst_difference", worst);
  EXPECT_GE(checked, 60);
}

TEST(CustomJointMobilizer, ExactBiasIsTheDerivativeOfTheVelocityOnRealJoints) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const auto gc5 = io::readOsim(test::dataPath("ps/models/GC5.osim"));
  const auto p1 = io::readOsim(test::dataPath("dm-bouncy/model/P1_lenhart2015.osim"));
  // Joints whose rotation i is driven by mobility i: Exact and FunctionBased are the same.
  for (const auto& [spec, name] : std::vector<std::pair<const model::ModelSpec*, std::string>>{
           {&gc5, "patellofemoral_l"}, {&gc5, "hip_l"}, {&gc5, "ground_pelvis"}, {&p1, "knee_r"}, {&p1, "pf_r"}, {&p1, "hip_r"}}) {
    const Comparison c = compareJoint(joint(*spec, name), model::CustomJointBias::Exact);
    std::printf("%-16s Exact vs FunctionBased: kinematics %.3g, acceleration and residual forces %.3g; acceleration vs FD %.3g\n",
                name.c_str(), c.kinematics, c.dynamics, c.oursVsFd);
    EXPECT_LT(c.kinematics, 1e-12) << name;
    EXPECT_LT(c.dynamics, 1e-12) << name;
    EXPECT_LT(c.oursVsFd, 5e-9) << name;
  }
  // Three rotations as functions of one coordinate (walker_knee, lenhart2015's knee_l): positions and
  // velocities equal FunctionBased; FunctionBased's Ḣu is not the derivative of its velocity, Exact's is.
  for (const auto& [spec, name] : std::vector<std::pair<const model::ModelSpec*, std::string>>{{&gc5, "walker_knee_l"}, {&p1, "knee_l"}}) {
    const Comparison c = compareJoint(joint(*spec, name), model::CustomJointBias::Exact);
    std::printf("%-16s Exact vs FunctionBased: kinematics %.3g, acceleration and residual forces %.3g; acceleration vs FD: "
                "Exact %.3g, FunctionBased %.3g (|u| ≤ 2 rad/s)\n", name.c_str(), c.kinematics, c.dynamics, c.oursVsFd, c.simbodyVsFd);
    EXPECT_LT(c.kinematics, 1e-12) << name;
    EXPECT_LT(c.oursVsFd, 1e-8) << name;
    EXPECT_GT(c.simbodyVsFd, 1e-2) << name;  // the correction is real
    MYOKNEE_FIGURE(name + "_functionbased_vs_fd", c.simbodyVsFd);
    MYOKNEE_FIGURE(name + "_exact_vs_fd", c.oursVsFd);
  }
}
