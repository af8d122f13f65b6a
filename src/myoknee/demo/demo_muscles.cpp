// The demo leg's muscles, reserve actuators and synthetic EMG (see demo_model.h).
#include "myoknee/demo/demo_model.h"

#include "myoknee/model/data.h"
#include "myoknee/muscle/path_trial.h"
#include "myoknee/units.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace myoknee::demo {

using model::Vec3;

namespace {

struct Point {
  const char* body;
  Vec3 p;
};

/// A Millard2012EquilibriumMuscle (used with a rigid tendon) on a path of fixed points; its
/// tendon slack length is set by addDemoMuscles.
model::MuscleSpec muscle(const std::string& name, double fmax, double l0, double penn, std::initializer_list<Point> points) {
  model::MuscleSpec m;
  m.name = name;
  m.type = "Millard2012EquilibriumMuscle";
  m.parameters.maxIsometricForce = fmax;
  m.parameters.optimalFibreLength = l0;
  m.parameters.pennationAngleAtOptimal = penn;
  m.parameters.maxContractionVelocity = 10;
  int k = 0;
  for (const Point& pt : points) {
    model::PathPointSpec s;
    s.name = name + "-P" + std::to_string(++k);
    s.frame = pt.body;
    s.location = pt.p;
    m.path.points.push_back(s);
  }
  return m;
}

model::CoordinateActuatorSpec actuator(const std::string& coordinate, double optimalForce) {
  model::CoordinateActuatorSpec a;
  a.name = "reserve_" + coordinate;
  a.coordinate = coordinate;
  a.optimalForce = optimalForce;
  return a;
}

/// A bump of height 1 centred at `c` (percent of the cycle) with width `w` (percent), periodic.
double bump(double percent, double c, double w) {
  double d = std::fabs(percent - c);
  d = std::min(d, 100 - d);
  return std::exp(-0.5 * (d / w) * (d / w));
}

}  // namespace

void addDemoMuscles(model::ModelSpec& s) {
  // Maximum isometric force, optimal fibre length and pennation of Arnold et al. 2010 (Ann
  // Biomed Eng 38:269–279, lower-limb model), vasti and glutei lumped; paths through via points
  // placed by hand on this model's segments (posterior hip, anterior knee, calcaneus…).
  s.muscles = {
      muscle("glmax_r", 1900, 0.147, 0.09, {{"pelvis", {-0.13, 0.0, 0.07}}, {"pelvis", {-0.14, -0.07, 0.09}}, {"femur_r", {-0.03, -0.10, 0.03}}}),
      muscle("iliopsoas_r", 2000, 0.10, 0.14, {{"pelvis", {-0.05, 0.02, 0.07}}, {"pelvis", {-0.02, -0.06, 0.08}}, {"femur_r", {0.0, -0.05, -0.01}}}),
      muscle("recfem_r", 1170, 0.076, 0.24, {{"pelvis", {-0.03, -0.03, 0.10}}, {"femur_r", {0.05, -0.36, 0.0}}, {"tibia_r", {0.05, -0.06, 0.0}}}),
      muscle("vaslat_r", 1870, 0.099, 0.31, {{"femur_r", {0.02, -0.18, 0.03}}, {"femur_r", {0.045, -0.37, 0.01}}, {"tibia_r", {0.05, -0.06, 0.01}}}),
      muscle("vasmed_r", 1290, 0.097, 0.52, {{"femur_r", {0.02, -0.20, -0.02}}, {"femur_r", {0.045, -0.37, -0.01}}, {"tibia_r", {0.05, -0.06, -0.01}}}),
      muscle("bflh_r", 900, 0.098, 0.20, {{"pelvis", {-0.12, -0.10, 0.07}}, {"femur_r", {-0.03, -0.36, 0.03}}, {"tibia_r", {-0.03, -0.04, 0.03}}}),
      muscle("semimem_r", 1290, 0.069, 0.26, {{"pelvis", {-0.12, -0.10, 0.06}}, {"femur_r", {-0.03, -0.36, -0.02}}, {"tibia_r", {-0.02, -0.05, -0.02}}}),
      muscle("gasmed_r", 1560, 0.051, 0.17, {{"femur_r", {-0.03, -0.37, -0.02}}, {"tibia_r", {-0.05, -0.05, -0.02}}, {"foot_r", {-0.06, 0.0, 0.0}}}),
      muscle("soleus_r", 3550, 0.044, 0.44, {{"tibia_r", {-0.02, -0.15, 0.0}}, {"tibia_r", {-0.04, -0.36, 0.0}}, {"foot_r", {-0.06, 0.0, 0.0}}}),
      muscle("tibant_r", 905, 0.068, 0.17, {{"tibia_r", {0.02, -0.16, 0.01}}, {"tibia_r", {0.03, -0.38, 0.0}}, {"foot_r", {0.10, -0.02, 0.0}}}),
  };
  // Reserves: a strong residual on each pelvis coordinate (no muscle spans them), cheap ones on
  // hip adduction and rotation (the demo has no abductors or rotators), and 1 N·m ones on the
  // flexion coordinates, costly next to the muscles (c² per (N·m)²).
  s.actuators.clear();
  for (const char* c : {"pelvis_tilt", "pelvis_list", "pelvis_rotation", "pelvis_tx", "pelvis_ty", "pelvis_tz"})
    s.actuators.push_back(actuator(c, 1000));
  for (const char* c : {"hip_adduction_r", "hip_rotation_r"}) s.actuators.push_back(actuator(c, 100));
  for (const char* c : {"hip_flexion_r", "knee_angle_r", "ankle_angle_r"}) s.actuators.push_back(actuator(c, 1));

  // Tendon slack lengths: each fibre at its optimal length (along its pennated direction) in the
  // middle posture of the demo trial (hip 10° flexion, knee 32° flexion, ankle 2° plantarflexion,
  // near the middles of its ranges −10…35°, 5…62°, −15…+11°): L = l_s + l0·cos α0.
  for (auto& m : s.muscles) m.parameters.tendonSlackLength = 0.1;  // placeholder for the path evaluation
  const auto model = model::compile(s);
  model::Data data(*model);
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(1, model->numCoordinates());
  q(0, model->findCoordinate("pelvis_ty")->value) = 0.93;
  q(0, model->findCoordinate("hip_flexion_r")->value) = 10 * kDegToRad;
  q(0, model->findCoordinate("knee_angle_r")->value) = 32 * kDegToRad;
  q(0, model->findCoordinate("ankle_angle_r")->value) = -2 * kDegToRad;
  const muscle::MusclePathTrial paths = muscle::calcMusclePathTrial(*model, data, q, Eigen::MatrixXd(), false);
  for (size_t j = 0; j < s.muscles.size(); ++j) {
    model::MuscleParameters& p = s.muscles[j].parameters;
    p.tendonSlackLength = paths.length(0, static_cast<Eigen::Index>(j)) - p.optimalFibreLength * std::cos(p.pennationAngleAtOptimal);
  }
}

DemoEmg makeDemoEmg(const std::vector<double>& time) {
  // Envelope shapes of normal walking (after Winter 1991 and Perry 2010, in percent of the gait
  // cycle; stance is the first 60 %), as sums of bumps scaled to about 0.1–0.5 of maximum.
  struct Channel {
    const char* name;
    std::vector<std::array<double, 3>> bumps;  // centre %, width %, height
    std::vector<const char*> muscles;
  };
  const std::vector<Channel> channels = {
      {"VL", {{8, 6, 0.35}, {96, 3, 0.10}}, {"vaslat_r"}},
      {"VM", {{8, 6, 0.30}, {96, 3, 0.08}}, {"vasmed_r"}},
      {"RF", {{5, 5, 0.15}, {58, 5, 0.12}}, {"recfem_r"}},
      {"BF", {{3, 5, 0.25}, {92, 5, 0.30}}, {"bflh_r"}},
      {"MH", {{3, 5, 0.25}, {92, 5, 0.30}}, {"semimem_r"}},
      {"GM", {{38, 9, 0.45}}, {"gasmed_r"}},
      {"SOL", {{35, 11, 0.50}}, {"soleus_r"}},
      {"TA", {{3, 5, 0.35}, {75, 9, 0.20}}, {"tibant_r"}},
  };
  DemoEmg out;
  const double t0 = time.front(), span = time.back() - time.front();
  out.envelopes.name = "demo_emg_envelopes";
  out.envelopes.time = time;
  out.envelopes.data.resize(static_cast<Eigen::Index>(time.size()), static_cast<Eigen::Index>(channels.size()));
  for (size_t c = 0; c < channels.size(); ++c) {
    out.envelopes.labels.push_back(channels[c].name);
    for (const char* m : channels[c].muscles) out.map.entries.push_back({channels[c].name, m, 0});
    for (size_t k = 0; k < time.size(); ++k) {
      const double pct = 100 * (time[k] - t0) / span;
      double v = 0.02;  // resting tone
      for (const auto& b : channels[c].bumps) v += b[2] * bump(pct, b[0], b[1]);
      out.envelopes.data(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(c)) = v;
    }
  }
  out.map.source = "<demo>";
  return out;
}

}  // namespace myoknee::demo
