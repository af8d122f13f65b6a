#include "myoknee/demo/demo_model.h"

#include "myoknee/demo/demo_spec_parts.h"

#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/data.h"

#include "myoknee/units.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <random>
#include <utility>

namespace myoknee::demo {

using model::FunctionSpec;
using model::Vec3;
using detail::body;
using detail::coordinate;
using detail::customJoint;
using detail::frame;

namespace {

constexpr double kDeg = kDegToRad;

/// A smooth periodic curve through key points of a gait cycle: the least-squares fit of a
/// five-harmonic Fourier series to (percent of the cycle, value) pairs, so that it is smooth (no
/// content above 5 cycles per cycle) and closes on itself at 100 %.
class GaitCurve {
 public:
  explicit GaitCurve(std::initializer_list<std::pair<double, double>> points) {
    Eigen::MatrixXd a(static_cast<Eigen::Index>(points.size()), 2 * kHarmonics + 1);
    Eigen::VectorXd b(a.rows());
    Eigen::Index i = 0;
    for (const auto& [percent, value] : points) {
      a.row(i) = basis(percent).transpose();
      b[i++] = value;
    }
    coefficients_ = a.colPivHouseholderQr().solve(b);
  }
  double operator()(double percent) const { return basis(percent).dot(coefficients_); }

 private:
  static constexpr int kHarmonics = 5;
  static Eigen::VectorXd basis(double percent) {
    Eigen::VectorXd f(2 * kHarmonics + 1);
    const double x = 2 * kPi * percent / 100;
    f[0] = 1;
    for (int k = 1; k <= kHarmonics; ++k) f[2 * k - 1] = std::cos(k * x), f[2 * k] = std::sin(k * x);
    return f;
  }
  Eigen::VectorXd coefficients_;
};

// Sagittal angles of normal walking (degrees at percent of the cycle; heel strike at 0, toe-off
// at 60 %), key points of the typical curves (after Winter 1991 and Perry 2010): the knee at 5°
// at heel strike, flexing to 18° in loading response (15 %), extending to 5° at 40 %, 37° at
// toe-off, 62° in mid-swing (72 %); the hip from 30° flexion through −10° (50 %) to 35° (85 %);
// the ankle from 0° through −5° (10 %), +10° dorsiflexion (45 %), −15° just after toe-off (62 %),
// back to 0° in swing. The fits pass within 1.6° of every point.
const GaitCurve& kneeCurve() {
  static const GaitCurve c{{0, 5},   {5, 11},  {10, 16}, {15, 18}, {20, 17}, {25, 14}, {30, 10},
                           {35, 7},  {40, 5},  {45, 6},  {50, 10}, {55, 20}, {60, 37}, {65, 52},
                           {70, 61}, {72, 62}, {75, 61}, {80, 54}, {85, 41}, {90, 25}, {95, 11}};
  return c;
}
const GaitCurve& hipCurve() {
  static const GaitCurve c{{0, 30},  {10, 26}, {20, 18}, {30, 8},  {40, -2}, {50, -10}, {55, -8}, {60, 0},
                           {65, 8},  {70, 17}, {75, 25}, {80, 31}, {85, 35}, {90, 34},  {95, 32}};
  return c;
}
const GaitCurve& ankleCurve() {
  static const GaitCurve c{{0, 0},   {5, -3},  {10, -5}, {15, -2}, {20, 2},   {30, 6},   {40, 9},
                           {45, 10}, {50, 7},  {55, -1}, {58, -9}, {60, -13}, {62, -16}, {64, -15},
                           {67, -11}, {70, -7}, {75, -3}, {80, -1}, {85, 0},   {90, 0},   {95, 0}};
  return c;
}

}  // namespace

model::ModelSpec makeDemoLegSpec() {
  using model::MotionType;
  model::ModelSpec s;
  s.name = "myoknee_demo_leg";
  s.file = "<demo>";
  s.bodies = {body("pelvis", 11.8, {-0.07, 0, 0}, {0.10, 0.09, 0.06, 0, 0, 0}),
              body("femur_r", 9.3, {0, -0.17, 0}, {0.13, 0.034, 0.14, 0, 0, 0}),
              body("tibia_r", 3.7, {0, -0.19, 0}, {0.05, 0.005, 0.051, 0, 0, 0}),
              body("foot_r", 1.25, {0.08, -0.03, 0}, {0.0015, 0.004, 0.004, 0, 0, 0})};

  const Vec3 X = Vec3::UnitX(), Y = Vec3::UnitY(), Z = Vec3::UnitZ();
  s.frames = {frame("hip_r_in_pelvis", "pelvis", {-0.07, -0.07, 0.085}),
              frame("knee_r_in_femur", "femur_r", {0, -0.40, 0}),
              frame("ankle_r_in_tibia", "tibia_r", {0, -0.41, 0})};

  s.joints.push_back(customJoint("ground_pelvis", "ground", "pelvis",
                                 {"pelvis_tilt", "pelvis_list", "pelvis_rotation", "pelvis_tx", "pelvis_ty", "pelvis_tz"},
                                 {Z, X, Y, X, Y, Z}));
  s.joints.push_back(customJoint("hip_r", "hip_r_in_pelvis", "femur_r",
                                 {"hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "", "", ""}, {Z, X, Y, X, Y, Z}));
  // Knee: flexion rotates the tibia about −z; the tibia also slides down and back a little
  // with flexion, so the knee's translations are functions of the flexion coordinate.
  model::JointSpec knee = customJoint("knee_r", "knee_r_in_femur", "tibia_r",
                                      {"knee_angle_r", "", "", "knee_angle_r", "knee_angle_r", ""}, {Z, X, Y, X, Y, Z});
  knee.axes[0].function = FunctionSpec::linear(-1.0, 0.0);
  knee.axes[3].function = FunctionSpec::linear(-0.004, 0.0);
  knee.axes[4].function = FunctionSpec::linear(-0.003, 0.0);
  s.joints.push_back(knee);
  model::JointSpec ankle;
  ankle.name = "ankle_r";
  ankle.type = model::JointType::Pin;
  ankle.parentFrame = "ankle_r_in_tibia";
  ankle.childFrame = "foot_r";
  ankle.coordinates = {"ankle_angle_r"};
  s.joints.push_back(ankle);

  const double pi = kPi;
  s.coordinates = {coordinate("pelvis_tilt", "ground_pelvis", MotionType::Rotational, -pi / 2, pi / 2),
                   coordinate("pelvis_list", "ground_pelvis", MotionType::Rotational, -pi / 2, pi / 2),
                   coordinate("pelvis_rotation", "ground_pelvis", MotionType::Rotational, -pi / 2, pi / 2),
                   coordinate("pelvis_tx", "ground_pelvis", MotionType::Translational, -5, 5),
                   coordinate("pelvis_ty", "ground_pelvis", MotionType::Translational, -1, 2),
                   coordinate("pelvis_tz", "ground_pelvis", MotionType::Translational, -3, 3),
                   coordinate("hip_flexion_r", "hip_r", MotionType::Rotational, -0.7, 2.1),
                   coordinate("hip_adduction_r", "hip_r", MotionType::Rotational, -0.87, 0.52),
                   coordinate("hip_rotation_r", "hip_r", MotionType::Rotational, -0.70, 0.70),
                   coordinate("knee_angle_r", "knee_r", MotionType::Rotational, -0.17, 2.09),
                   coordinate("ankle_angle_r", "ankle_r", MotionType::Rotational, -0.70, 0.70)};
  s.coordinates[4].defaultValue = 0.93;

  auto marker = [](const std::string& n, const std::string& f, Vec3 p) { return model::MarkerSpec{n, f, p, false}; };
  s.markers = {marker("RASI", "pelvis", {0.02, 0.0, 0.12}),      marker("LASI", "pelvis", {0.02, 0.0, -0.12}),
               marker("RPSI", "pelvis", {-0.15, 0.03, 0.05}),    marker("LPSI", "pelvis", {-0.15, 0.03, -0.05}),
               marker("R_THI", "femur_r", {0.03, -0.20, 0.07}),  marker("R_THI2", "femur_r", {0.06, -0.27, 0.0}),
               marker("R_KNE", "femur_r", {0.0, -0.40, 0.05}),   marker("R_KNM", "femur_r", {0.0, -0.40, -0.05}),
               marker("R_TIB", "tibia_r", {0.03, -0.20, 0.05}),  marker("R_SHN", "tibia_r", {0.06, -0.12, 0.0}),
               marker("R_ANK", "tibia_r", {0.0, -0.41, 0.04}),   marker("R_ANM", "tibia_r", {0.0, -0.41, -0.04}),
               marker("R_HEE", "foot_r", {-0.05, -0.04, 0.0}),   marker("R_TOE", "foot_r", {0.16, -0.04, 0.0}),
               marker("R_MT5", "foot_r", {0.12, -0.04, 0.045})};
  return s;
}

DemoTrial makeDemoTrial(const model::Model& model, double duration, double rate) {
  DemoTrial trial;
  const int n = static_cast<int>(std::lround(duration * rate)) + 1;
  const int nc = model.numCoordinates();
  const double w = 2 * kPi / duration;

  // True coordinates: a smooth, walking-like cycle (SI units); hip, knee and ankle flexion follow
  // normal gait, the rest are sines. The pelvis is tilted forward 10° (pelvis_tilt about −10°), so
  // that the thigh is 20° forward of vertical at heel strike and the shank near vertical in
  // loading response, as in walking: the ground reaction then passes behind the knee there.
  io::Table& q = trial.coordinates;
  q.name = "demo_coordinates";
  q.inDegrees = true;
  for (const auto& c : model.coordinates()) q.labels.push_back(c.name);
  q.data.resize(n, nc);
  Eigen::MatrixXd qSI(n, nc);
  for (int i = 0; i < n; ++i) {
    const double t = i / rate;
    q.time.push_back(t);
    auto set = [&](const char* name, double v) { qSI(i, model.findCoordinate(name)->value) = v; };
    set("pelvis_tilt", (-10 + 3 * std::sin(2 * w * t)) * kDeg);
    set("pelvis_list", 4 * std::sin(w * t) * kDeg);
    set("pelvis_rotation", 5 * std::sin(w * t + 0.3) * kDeg);
    set("pelvis_tx", 1.2 * t);
    set("pelvis_ty", 0.93 + 0.012 * std::sin(2 * w * t));
    set("pelvis_tz", 0.01 * std::sin(w * t));
    set("hip_flexion_r", hipCurve()(100 * t / duration) * kDeg);
    set("hip_adduction_r", 4 * std::sin(w * t) * kDeg);
    set("hip_rotation_r", 3 * std::sin(w * t + 0.5) * kDeg);
    set("knee_angle_r", kneeCurve()(100 * t / duration) * kDeg);
    set("ankle_angle_r", ankleCurve()(100 * t / duration) * kDeg);
  }
  for (int c = 0; c < nc; ++c) {
    const bool rot = model.coordinates()[c].motionType == model::MotionType::Rotational;
    q.data.col(c) = rot ? Eigen::VectorXd(qSI.col(c) / kDeg) : Eigen::VectorXd(qSI.col(c));
  }

  // Markers from forward kinematics, with 1 mm (SD) deterministic noise.
  model::Data data(model);
  io::MarkerTable& mk = trial.markers;
  mk.dataRate = rate;
  mk.units = "mm";
  mk.source = "<demo>";
  for (const auto& m : model.markers()) mk.markers.push_back(m.name);
  mk.time = q.time;
  mk.xyz.resize(n, 3 * model.numMarkers());
  std::mt19937 rng(20261213);
  std::normal_distribution<double> noise(0.0, 0.001);

  // Ground reaction on the foot during "stance" (first 60 % of the cycle): a double-hump
  // vertical force, a braking-propulsion shear, centre of pressure moving heel to toe.
  io::ExternalLoads& loads = trial.loads;
  loads.file = "<demo>";
  io::ExternalForceSpec grf;
  grf.name = "right_grf";
  grf.appliedToBody = "foot_r";
  grf.forceIdentifier = "ground_force_v";
  grf.pointIdentifier = "ground_force_p";
  grf.torqueIdentifier = "ground_torque_";
  loads.forces = {grf};
  io::Table& g = loads.data;
  g.name = "demo_grf";
  g.labels = {"ground_force_vx", "ground_force_vy", "ground_force_vz", "ground_force_px", "ground_force_py",
              "ground_force_pz", "ground_torque_x", "ground_torque_y", "ground_torque_z"};
  g.time = q.time;
  g.data = Eigen::MatrixXd::Zero(n, 9);
  const auto foot = *model.findBody("foot_r");
  const double stance = 0.6 * duration;
  // The leg is the whole "subject" here: the reaction peaks at about its own weight.
  const double weight = model.totalMass() * 9.80665;

  for (int i = 0; i < n; ++i) {
    data.q = qSI.row(i).transpose();
    mechanics::calcPositionKinematics(model, data);
    mechanics::calcMarkerPositions(model, data);
    for (int m = 0; m < model.numMarkers(); ++m)
      for (int k = 0; k < 3; ++k) mk.xyz(i, 3 * m + k) = data.markers_G[m][k] + noise(rng);
    const double t = q.time[i];
    if (t <= stance) {
      const double s = t / stance;
      const double fy = weight * (std::sin(kPi * s) + 0.25 * std::sin(3 * kPi * s));
      const SimTK::Vec3 heel = mechanics::getBodyTransform(model, data, foot) * SimTK::Vec3(-0.03 + 0.18 * s, -0.05, 0.0);
      g.data(i, 0) = -0.15 * weight * std::sin(2 * kPi * s);
      g.data(i, 1) = fy;
      g.data(i, 2) = 0.03 * weight * std::sin(kPi * s);
      g.data(i, 3) = heel[0];
      g.data(i, 4) = 0.0;
      g.data(i, 5) = heel[2];
      g.data(i, 7) = 0.004 * weight * std::sin(2 * kPi * s);
    }
  }
  io::resolveExternalForceColumns(loads);
  return trial;
}

}  // namespace myoknee::demo
