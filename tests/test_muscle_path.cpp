// Geometry paths: moving and conditional points, wraps on a small model, and moment arms
// against central differences of the length on the real models of ../shared/data.
#include "myoknee/demo/demo_model.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/data.h"
#include "myoknee/muscle/path.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace myoknee;

namespace {

/// The demo leg with a "vastus" from the femur over a knee sphere to the tibia, whose tibial
/// point moves with the knee angle, a conditional point, and a sphere wrap.
model::ModelSpec demoWithMuscle(bool wrapActive) {
  model::ModelSpec s = demo::makeDemoLegSpec();
  model::WrapObjectSpec w;
  w.kind = model::WrapObjectSpec::Kind::Sphere;
  w.name = "knee_sphere";
  w.frame = "femur_r";
  w.translation = {0, -0.40, 0};
  w.radius = 0.05;
  w.active = wrapActive;
  s.wrapObjects.push_back(w);
  model::MuscleSpec m;
  m.name = "vastus";
  m.parameters.maxIsometricForce = 1000;
  model::PathPointSpec a, b, c;
  a.frame = "femur_r"; a.name = "origin"; a.location = {0.03, -0.2, 0};
  b.frame = "femur_r"; b.name = "cond"; b.location = {0.035, -0.3, 0.002};
  b.kind = model::PathPointSpec::Kind::Conditional; b.coordinate = "knee_angle_r"; b.rangeMin = -0.5; b.rangeMax = 0.3;
  c.frame = "tibia_r"; c.name = "insertion"; c.location = {0.04, -0.08, 0.001};
  c.kind = model::PathPointSpec::Kind::Moving;
  c.xLocation = model::FunctionSpec::linear(0.01, 0.04); c.xCoordinate = "knee_angle_r";
  model::FunctionSpec spline;
  spline.kind = model::FunctionSpec::Kind::SimmSpline;
  spline.x = {-1, 0, 1, 2.5};
  spline.y = {-0.07, -0.08, -0.085, -0.09};
  c.yLocation = spline; c.yCoordinate = "knee_angle_r";
  m.path.points = {a, b, c};
  m.path.wraps.push_back(model::PathWrapSpec{"knee_sphere", "hybrid", -1, -1});
  s.muscles.push_back(m);
  return s;
}

double pathLength(const model::Model& model, model::Data& data, const muscle::GeometryPath& path) {
  mechanics::calcPositionKinematics(model, data);
  muscle::calcPathState(model, data, path, false, data.pathState);
  return data.pathState.length;
}

struct MomentArmCheck {
  double maxError = 0;
  std::string worst;
  int framesWithWrap = 0, frames = 0, checks = 0, conditionalSwitches = 0;
  int wrapsEngaged = 0;
};

/// Moment arms of every muscle and spanned coordinate against −(L(q+h) − L(q−h))/2h at `frames`
/// evenly spaced rows of the trial.
/// Category of a path for the checks: 0 straight or analytic single wraps, 1 two or more analytic
/// wraps (OpenSim's stopped iteration), 2 with an ellipsoid (OpenSim's wrap plane is not the
/// length-stationary one, so virtual work and −dL/dq differ by mm, in OpenSim as here).
int category(const model::Model& model, const muscle::GeometryPath& path) {
  for (const auto& w : path.wraps)
    if (model.wrapObjects()[w.object].kind == muscle::WrapObject::Kind::Ellipsoid) return 2;
  return path.wraps.size() > 1 ? 1 : 0;
}

MomentArmCheck checkMomentArms(const model::Model& model, const Eigen::MatrixXd& Q, int frames, int which,
                               bool converge = false) {
  MomentArmCheck out;
  model::Data data(model);
  Eigen::VectorXd r(model.numCoordinates());
  std::vector<std::vector<model::CoordinateId>> spanned;
  for (const auto& m : model.muscles()) spanned.push_back(muscle::spannedCoordinates(model, m.path));
  std::vector<char> prevActive;
  for (int f = 0; f < frames; ++f) {
    const Eigen::Index row = (Q.rows() - 1) * f / std::max(1, frames - 1);
    data.q = Q.row(row).transpose();
    mechanics::applyCouplers(model, data.q);
    bool anyWrap = false;
    ++out.frames;
    for (size_t mi = 0; mi < model.muscles().size(); ++mi) {
      muscle::GeometryPath path = model.muscles()[mi].path;
      if (converge) { path.wrapIterations = 50; path.wrapTolerance = 1e-13; }
      pathLength(model, data, path);
      for (char w : data.pathState.wrapped) { anyWrap |= w != 0; out.wrapsEngaged += w; }
      muscle::calcMomentArms(model, data, path, data.pathState, r);
      if (category(model, path) != which) continue;
      for (const auto c : spanned[mi]) {
        const double h = 1e-6, q0 = data.q[c.value];
        data.q[c.value] = q0 + h;
        const double Lp = pathLength(model, data, path);
        data.q[c.value] = q0 - h;
        const double Lm = pathLength(model, data, path);
        data.q[c.value] = q0;
        const double fd = -(Lp - Lm) / (2 * h);
        const double err = std::abs(fd - r[c.value]);
        ++out.checks;
        if (err > out.maxError) {
          out.maxError = err;
          out.worst = model.muscles()[mi].name + " / " + model.coordinates()[c.value].name + " (frame " + std::to_string(row) +
                      ", r = " + std::to_string(r[c.value]) + ", fd = " + std::to_string(fd) + ")";
        }
      }
    }
    out.framesWithWrap += anyWrap;
  }
  mechanics::calcPositionKinematics(model, data);
  return out;
}

/// `bounds`: the asserted max error of the four categories (straight/one cylinder, 2+ cylinders,
/// 2+ cylinders converged, ellipsoid), near what is achieved; a category without checks is skipped.
void reportAndCheck(const std::string& file, const std::string& motion, int frames, const double (&bounds)[4]) {
  const auto model = model::compile(io::readOsim(test::dataPath(file)), model::CompileOptions::withoutContact());
  const Eigen::MatrixXd Q = mechanics::coordinatesFromTable(*model, io::readSto(test::dataPath(motion)));
  const MomentArmCheck exact = checkMomentArms(*model, Q, frames, 0);
  const MomentArmCheck multi = checkMomentArms(*model, Q, frames, 1);
  const MomentArmCheck multiConverged = checkMomentArms(*model, Q, frames, 1, true);
  const MomentArmCheck ell = checkMomentArms(*model, Q, frames, 2);
  std::printf("%s: %zu muscles, %d frames; frames with a wrap active %d (wraps engaged %d); conditional switches 0 (the model has none)\n",
              file.c_str(), model->muscles().size(), exact.frames, exact.framesWithWrap, exact.wrapsEngaged);
  std::printf("  straight / one cylinder: %d checks, max |r − (−dL/dq)| = %.3g m at %s\n", exact.checks, exact.maxError, exact.worst.c_str());
  std::printf("  2+ cylinders (OpenSim's 8 passes / 0.5 mm): %d checks, max %.3g m at %s\n", multi.checks, multi.maxError, multi.worst.c_str());
  std::printf("  2+ cylinders, passes converged:  %d checks, max %.3g m\n", multiConverged.checks, multiConverged.maxError);
  std::printf("  paths with ellipsoids:   %d checks, max |r − (−dL/dq)| = %.3g m at %s\n", ell.checks, ell.maxError, ell.worst.c_str());
  const MomentArmCheck* all[4] = {&exact, &multi, &multiConverged, &ell};
  const char* names[4] = {"straight_or_one_cylinder", "two_cylinders", "two_cylinders_converged", "ellipsoid"};
  for (int k = 0; k < 4; ++k) {
    MYOKNEE_FIGURE(std::string(names[k]) + "_checks", all[k]->checks);
    MYOKNEE_FIGURE(std::string(names[k]) + "_max_error", all[k]->maxError);
    if (all[k]->checks > 0) EXPECT_LT(all[k]->maxError, bounds[k]) << names[k];
  }
  MYOKNEE_FIGURE("frames", exact.frames);
  MYOKNEE_FIGURE("frames_with_a_wrap", exact.framesWithWrap);
  EXPECT_EQ(exact.framesWithWrap, exact.frames);
  EXPECT_GT(exact.checks, 100);
}

}  // namespace

TEST(MusclePath, InactiveWrapEqualsTheStraightPath) {
  const auto withWrap = model::compile(demoWithMuscle(true));
  const auto inactive = model::compile(demoWithMuscle(false));
  model::Data d1(*withWrap), d2(*inactive);
  int wrapped = 0;
  for (int i = 0; i <= 20; ++i) {
    const double knee = -1.2 + 0.12 * i;  // knee_angle_r
    d1.q[withWrap->findCoordinate("knee_angle_r")->value] = knee;
    d2.q[inactive->findCoordinate("knee_angle_r")->value] = knee;
    const double L1 = pathLength(*withWrap, d1, withWrap->muscles()[0].path);
    wrapped += d1.pathState.wrapped[0];
    const double L2 = pathLength(*inactive, d2, inactive->muscles()[0].path);
    // Straight reference by hand: segments between the active points.
    double Ls = 0;
    for (size_t s = 0; s + 1 < d2.pathState.nodes.size(); ++s) Ls += (d2.pathState.nodes[s + 1].p_G - d2.pathState.nodes[s].p_G).norm();
    EXPECT_DOUBLE_EQ(L2, Ls);
    EXPECT_EQ(d2.pathState.nodes.size(), (knee >= -0.5 && knee <= 0.3) ? 3u : 2u);
    if (!d1.pathState.wrapped[0]) EXPECT_DOUBLE_EQ(L1, L2); else EXPECT_GT(L1, L2);
  }
  std::printf("demo muscle: sphere wrap active at %d of 21 knee angles\n", wrapped);
  EXPECT_GT(wrapped, 0);
}

TEST(MusclePath, MovingPointSpeedAndMomentArmMatchFiniteDifferences) {
  const auto model = model::compile(demoWithMuscle(true));
  model::Data data(*model);
  const auto& path = model->muscles()[0].path;
  const int knee = model->findCoordinate("knee_angle_r")->value, hip = model->findCoordinate("hip_flexion_r")->value;
  Eigen::VectorXd r(model->numCoordinates());
  for (double k : {-1.1, -0.7, 0.0, 0.6, 1.4}) {
    data.q.setZero();
    data.q[knee] = k;
    data.q[hip] = 0.3;
    data.qdot.setZero();
    data.qdot[knee] = 0.7;
    data.qdot[hip] = -0.2;
    mechanics::calcVelocityKinematics(*model, data);
    muscle::calcPathState(*model, data, path, true, data.pathState);
    const double speed = data.pathState.lengtheningSpeed;
    muscle::calcMomentArms(*model, data, path, data.pathState, r);
    // Lengthening speed = −Σ r_q q̇; moment arm = −dL/dq.
    EXPECT_NEAR(speed, -(r[knee] * 0.7 + r[hip] * -0.2), 1e-9);
    const double h = 1e-6;
    data.q[knee] = k + h;
    const double Lp = pathLength(*model, data, path);
    data.q[knee] = k - h;
    const double Lm = pathLength(*model, data, path);
    EXPECT_NEAR(r[knee], -(Lp - Lm) / (2 * h), 1e-7) << "knee " << k;
  }
  const auto spanned = muscle::spannedCoordinates(*model, path);
  std::vector<std::string> names;
  for (auto c : spanned) names.push_back(model->coordinates()[c.value].name);
  EXPECT_EQ(names, (std::vector<std::string>{"knee_angle_r"}));
}

TEST(MusclePath, Lenhart2015MomentArmsEqualMinusDLdq) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  // Achieved 1.7e-10 m (straight or one cylinder), 2.9e-3 m (ellipsoid: OpenSim's wrap plane).
  reportAndCheck("dm-bouncy/model/P1_lenhart2015.osim", "dm-bouncy/trial/DM_bouncy1_1_IK.mot", 25, {1e-9, 0, 0, 5e-3});
}

TEST(MusclePath, GC5MomentArmsEqualMinusDLdq) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  // Achieved 1.9e-10 m, 1.5e-5 m (two cylinders, OpenSim's 8 passes), 1.7e-9 m (passes converged).
  reportAndCheck("ps/models/GC5.osim", "ps/ik/PS_ngait_og_ss1_kinematics.mot", 25, {1e-9, 5e-5, 1e-8, 0});
}
