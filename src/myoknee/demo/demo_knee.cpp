// The demo leg's 12-DoF knee (see demo_knee.h): joints, patella, meshes, ligaments, made in code.
#include "myoknee/demo/demo_knee.h"

#include "myoknee/demo/demo_model.h"
#include "myoknee/demo/demo_spec_parts.h"
#include "myoknee/mechanics/knee_equilibrium.h"
#include "myoknee/model/data.h"
#include "myoknee/muscle/path_trial.h"
#include "myoknee/units.h"

#include <cmath>
#include <cstdlib>
#include <memory>
#include <stdexcept>

namespace myoknee::demo {

using model::Vec3;

namespace {

// The knee's geometry, in metres, in the femur's knee frame J (its origin on the flexion axis,
// through the centres of the condyles): x anterior, y superior, z lateral (right knee).
constexpr double kCondyleRadius = 0.025;    // femoral condyles: spheres about (0, 0, ±kCondyleOffset)
constexpr double kCondyleOffset = 0.024;
constexpr double kDishRadius = 0.029;       // tibial dishes: concave spheres under the condyles
constexpr double kTrochleaRadius = 0.030;   // trochlea: a sphere about J
constexpr double kFacetSlope = 0.36;        // … with a V-shaped groove across (facets at 20°) …
constexpr double kGrooveRounding = 0.003;   // the groove's V rounded at its bottom, the patella's more at its tip:
constexpr double kRidgeRounding = 0.006;    // they meet on the facets, the patella's tip clear of the groove's bottom
constexpr double kPatellaRadius = 0.034;    // the patella: concave along the groove, with the same V across
constexpr int kFine = 3;                   // mesh refinement: cells ≈ 1 mm
constexpr int kFinePf = 5;                 // the patellofemoral meshes finer (low loads in mid-stance)
constexpr double kKneeFrameInFemur = -0.40 + kCondyleRadius;  // J in femur_r, y (the 1-DoF leg's knee at −0.40)

/// A grid patch p(u, v), u ∈ [u0, u1], v ∈ [v0, v1] (nu × nv cells, two triangles each), wound so
/// that each triangle's normal points along normalHint(its centre).
template <class Point, class Hint>
void addPatch(model::TriangleMesh& m, Point point, double u0, double u1, double v0, double v1, int nu, int nv, Hint normalHint) {
  const int first = static_cast<int>(m.vertices.size());
  for (int i = 0; i <= nu; ++i)
    for (int k = 0; k <= nv; ++k) m.vertices.push_back(point(u0 + (u1 - u0) * i / nu, v0 + (v1 - v0) * k / nv));
  auto id = [&](int i, int k) { return first + i * (nv + 1) + k; };
  auto add = [&](int p, int q, int r) {
    const Vec3 n = (m.vertices[q] - m.vertices[p]).cross(m.vertices[r] - m.vertices[p]);
    if (n.dot(normalHint((m.vertices[p] + m.vertices[q] + m.vertices[r]) / 3)) >= 0) m.triangles.push_back({p, q, r});
    else m.triangles.push_back({p, r, q});
  };
  for (int i = 0; i < nu; ++i)
    for (int k = 0; k < nv; ++k) {
      add(id(i, k), id(i + 1, k), id(i + 1, k + 1));
      add(id(i, k), id(i + 1, k + 1), id(i, k + 1));
    }
}

/// A V of slope kFacetSlope with its tip rounded (a hyperbola; radius ≈ rounding / slope at the tip).
double vee(double w, double rounding) { return kFacetSlope * (std::sqrt(w * w + rounding * rounding) - rounding); }

/// The rise of a circle of radius r at a distance w from its lowest point: r − √(r² − w²).
double sag(double r, double w) { return r - std::sqrt(r * r - w * w); }

model::ContactMeshSpec contactMesh(const std::string& name, const std::string& frame, model::TriangleMesh mesh) {
  model::ContactMeshSpec s;
  s.name = name;
  s.frame = frame;
  s.meshFile = "<demo: " + name + ">";
  s.elasticModulus = 10e6;  // cartilage, as lenhart2015's meshes
  s.poissonsRatio = 0.45;
  s.thickness = 0.004;
  mesh.source = s.meshFile;
  s.mesh = std::make_shared<const model::TriangleMesh>(std::move(mesh));
  s.meshFound = true;
  return s;
}

model::ContactForceSpec contactForce(const std::string& name, const std::string& target, const std::string& casting) {
  model::ContactForceSpec c;
  c.name = name;
  c.targetMesh = target;
  c.castingMesh = casting;
  c.maxProximity = 0.01;
  return c;
}

model::LigamentSpec ligament(const std::string& name, double stiffness, const char* bodyA, Vec3 a, const char* bodyB, Vec3 b) {
  model::LigamentSpec l;
  l.name = name;
  l.linearStiffness = stiffness;
  for (const auto& [body, p] : {std::pair{bodyA, a}, std::pair{bodyB, b}}) {
    model::PathPointSpec s;
    s.name = name + "-P" + std::to_string(l.path.points.size() + 1);
    s.frame = body;
    s.location = p;
    l.path.points.push_back(s);
  }
  return l;
}

}  // namespace

namespace {

/// The quadriceps' tendon slack lengths on their path over the patella, set as addDemoMuscles sets
/// every muscle's on the 1-DoF leg: each fibre at its optimal length (L = l_s + l0·cos α0) in the
/// trial's middle posture (hip 10° flexion, knee 32°, ankle 2° plantarflexion), with the tibia and
/// the patella where the knee's quasi-static equilibrium puts them there (every muscle pulling
/// 20 N, the patella held in its groove). Without it the rerouted quadriceps would keep the 1-DoF
/// leg's slack lengths, fitted to another path, and a muscle force with a force–length curve (the
/// seed's) would find them far from their optimal length.
void fitQuadricepsTendonSlack(model::ModelSpec& s) {
  const auto model = model::compile(s);
  model::Data data(*model);
  data.q.setZero();
  data.qdot.setZero();
  data.qddot.setZero();
  const std::pair<const char*, double> posture[] = {
      {"pelvis_ty", 0.93}, {"hip_flexion_r", 10 * kDegToRad}, {"knee_angle_r", 32 * kDegToRad}, {"ankle_angle_r", -2 * kDegToRad}};
  for (const auto& [name, value] : posture) data.q[model->findCoordinate(name)->value] = value;
  mechanics::EquilibriumOptions options;
  for (const auto& n : demoKneeSecondary()) options.secondary.push_back(*model->findCoordinate(n));
  mechanics::EquilibriumLoads loads;
  loads.tension = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(model->muscles().size()), 20.0);
  loads.passiveMuscleForce = false;
  mechanics::EquilibriumWorkspace ws(*model, options);
  const mechanics::EquilibriumReport r = mechanics::solveKneeEquilibrium(*model, data, loads, options, ws);
  if (!r.converged()) throw std::logic_error(std::string("demo knee: no equilibrium in the middle posture: ") + mechanics::toString(r.status));
  const Eigen::MatrixXd q = data.q.transpose();
  const muscle::MusclePathTrial paths = muscle::calcMusclePathTrial(*model, data, q, Eigen::MatrixXd(), false);
  for (size_t j = 0; j < s.muscles.size(); ++j) {
    model::MuscleSpec& m = s.muscles[j];
    if (m.name != "recfem_r" && m.name != "vaslat_r" && m.name != "vasmed_r") continue;
    model::MuscleParameters& p = m.parameters;
    p.tendonSlackLength = paths.length(0, static_cast<Eigen::Index>(j)) - p.optimalFibreLength * std::cos(p.pennationAngleAtOptimal);
  }
}

}  // namespace

model::ModelSpec makeDemoKneeLegSpec() {
  using detail::coordinate;
  using model::MotionType;
  model::ModelSpec s = makeDemoLegSpec();
  addDemoMuscles(s);
  s.name = "myoknee_demo_leg_12dof_knee";
  const Vec3 X = Vec3::UnitX(), Y = Vec3::UnitY(), Z = Vec3::UnitZ();
  const Vec3 J(0, kKneeFrameInFemur, 0);  // the knee frame in femur_r

  // Frames: J on the femur (knee and patellofemoral joints), the tibia's plateau centre (its
  // origin) kCondyleRadius below J, the patella's dish centre kTrochleaRadius anterior of J.
  for (auto& f : s.frames)
    if (f.name == "knee_r_in_femur") f.translation = J;
  s.frames.push_back(detail::frame("knee_r_in_tibia", "tibia_r", {0, kCondyleRadius, 0}));
  s.frames.push_back(detail::frame("pf_r_in_femur", "femur_r", J + Vec3(kTrochleaRadius, 0, 0)));
  s.frames.push_back(detail::frame("pf_r_in_patella", "patella_r", {0, 0, 0}));
  s.bodies.push_back(detail::body("patella_r", 0.398, {0, 0, 0}, {1.3e-5, 6.0e-5, 6.0e-5, 0, 0, 0}));

  // knee_r: flexion about −z as in the 1-DoF leg, then adduction, rotation, translations.
  std::vector<model::JointSpec> joints;
  for (const auto& j : s.joints) {
    if (j.name != "knee_r") {
      joints.push_back(j);
      continue;
    }
    model::JointSpec knee = detail::customJoint("knee_r", "knee_r_in_femur", "knee_r_in_tibia",
                                                {"knee_angle_r", "knee_add_r", "knee_rot_r", "knee_tx_r", "knee_ty_r", "knee_tz_r"},
                                                {Z, X, Y, X, Y, Z});
    knee.axes[0].function = model::FunctionSpec::linear(-1.0, 0.0);
    joints.push_back(knee);
  }
  joints.push_back(detail::customJoint("pf_r", "pf_r_in_femur", "pf_r_in_patella",
                                       {"pf_flex_r", "pf_rot_r", "pf_tilt_r", "pf_tx_r", "pf_ty_r", "pf_tz_r"}, {Z, X, Y, X, Y, Z}));
  s.joints = joints;

  // Coordinates in joint order: the knee's five secondary ones after flexion, pf_r's at the end.
  std::vector<model::CoordinateSpec> coords;
  for (const auto& c : s.coordinates) {
    coords.push_back(c);
    if (c.name != "knee_angle_r") continue;
    for (const char* n : {"knee_add_r", "knee_rot_r"}) coords.push_back(coordinate(n, "knee_r", MotionType::Rotational, -0.5, 0.5));
    for (const char* n : {"knee_tx_r", "knee_ty_r", "knee_tz_r"})
      coords.push_back(coordinate(n, "knee_r", MotionType::Translational, -0.05, 0.05));
  }
  coords.push_back(coordinate("pf_flex_r", "pf_r", MotionType::Rotational, -2.0, 1.0));
  for (const char* n : {"pf_rot_r", "pf_tilt_r"}) coords.push_back(coordinate(n, "pf_r", MotionType::Rotational, -0.7, 0.7));
  for (const char* n : {"pf_tx_r", "pf_ty_r", "pf_tz_r"}) coords.push_back(coordinate(n, "pf_r", MotionType::Translational, -0.05, 0.05));
  s.coordinates = coords;

  // Contact meshes. Femur (target): the condyles' lower and posterior faces, from 25° anterior to
  // 95° posterior of their lowest point, and the trochlea's anterior face, 80° below to 35° above J.
  // Tibia and patella (casting): dishes whose normals face the femur.
  model::TriangleMesh condyles, plateau, trochlea, patella;
  const double deg = kDegToRad;
  for (double side : {-1.0, 1.0}) {
    // Condyle: the sphere about (0, 0, side·offset) in J, at sagittal angle a (0 lowest, + posterior)
    // and frontal angle b; tibial dish: the concave sphere of radius kDishRadius under it.
    const Vec3 c = J + Vec3(0, 0, side * kCondyleOffset);
    auto condyle = [&](double a, double b) {
      return Vec3(c + kCondyleRadius * Vec3(-std::sin(a) * std::cos(b), -std::cos(a) * std::cos(b), std::sin(b)));
    };
    addPatch(condyles, condyle, -25 * deg, 95 * deg, -25 * deg, 25 * deg, 40 * kFine, 10 * kFine, [&](const Vec3& p) { return Vec3(p - c); });
    const Vec3 d(0, kDishRadius, side * kCondyleOffset);
    auto dish = [&](double a, double b) { return Vec3(d + kDishRadius * Vec3(-std::sin(a) * std::cos(b), -std::cos(a) * std::cos(b), std::sin(b))); };
    addPatch(plateau, dish, -28 * deg, 28 * deg, -16 * deg, 16 * deg, 30 * kFine, 14 * kFine, [&](const Vec3& p) { return Vec3(d - p); });
  }
  // Trochlea: a groove about the flexion axis, radius kTrochleaRadius in the sagittal plane (angle a
  // from anterior, + superior), its sides rising mediolaterally (w) along a circle of kGrooveRadius.
  auto groove = [&](double a, double w) {
    const double r = kTrochleaRadius + vee(w, kGrooveRounding);
    return Vec3(J + Vec3(r * std::cos(a), r * std::sin(a), w));
  };
  addPatch(trochlea, groove, -80 * deg, 60 * deg, -0.015, 0.015, 56 * kFinePf, 18 * kFinePf, [&](const Vec3& p) {
    return Vec3(p[0] - J[0], p[1] - J[1], 0);
  });
  // Patella (its frame: origin at the contact centre, the femur toward −x): concave along the groove
  // (radius kPatellaRadius), a convex ridge across it (radius kRidgeRadius) that sits in the groove.
  auto ridge = [&](double v, double w) { return Vec3(-sag(kPatellaRadius, v) + vee(w, kRidgeRounding) + kFacetSlope * (kRidgeRounding - kGrooveRounding), v, w); };
  addPatch(patella, ridge, -0.016, 0.030, -0.013, 0.013, 23 * kFinePf, 16 * kFinePf, [](const Vec3&) { return Vec3(-1, 0, 0); });
  s.contactMeshes = {contactMesh("femur_condyles", "femur_r", condyles), contactMesh("tibia_plateau", "tibia_r", plateau),
                     contactMesh("femur_trochlea", "femur_r", trochlea), contactMesh("patella_cartilage", "patella_r", patella)};
  s.contacts = {contactForce("tf_contact", "femur_condyles", "tibia_plateau"),
                contactForce("pf_contact", "femur_trochlea", "patella_cartilage")};

  // Ligaments (Blankevoort; stiffness in N per unit strain), slack at 2 % below their length with
  // the knee extended (the patellar tendon 1 %): collaterals, cruciates, patellar tendon.
  const Vec3 jt(0, kCondyleRadius, 0);  // J in the tibia frame at zero secondary coordinates
  s.ligaments = {
      ligament("MCL", 6000, "femur_r", J + Vec3(0.000, 0.000, -0.045), "tibia_r", Vec3(-0.005, -0.060, -0.040)),
      ligament("LCL", 4000, "femur_r", J + Vec3(0.000, 0.000, 0.046), "tibia_r", Vec3(-0.015, -0.045, 0.045)),
      ligament("ACL", 6000, "femur_r", J + Vec3(-0.004, 0.0, 0.008), "tibia_r", Vec3(0.015, 0.0, -0.002)),
      ligament("PCL", 9000, "femur_r", J + Vec3(0.004, 0.0, -0.008), "tibia_r", Vec3(-0.020, -0.005, 0.0)),
      ligament("MPFL", 1500, "patella_r", Vec3(-0.004, 0.005, -0.016), "femur_r", J + Vec3(-0.005, 0.012, -0.045)),
      ligament("LPFL", 1500, "patella_r", Vec3(-0.004, 0.005, 0.016), "femur_r", J + Vec3(-0.005, 0.012, 0.046)),
      ligament("patellar_tendon", 25000, "patella_r", Vec3(0.005, -0.025, 0.0), "tibia_r", Vec3(0.035, -0.060, 0.0)),
  };
  for (auto& l : s.ligaments) {
    // Lengths with every coordinate at zero: femur points in J, tibia points from J at jt, patella points from J at (Rt, 0, 0).
    auto inJ = [&](const model::PathPointSpec& p) -> Vec3 {
      if (p.frame == "femur_r") return p.location - J;
      if (p.frame == "tibia_r") return p.location - jt;
      return p.location + Vec3(kTrochleaRadius, 0, 0);
    };
    const double length = (inJ(l.path.points[1]) - inJ(l.path.points[0])).norm();
    l.slackLength = length / (l.name == "patellar_tendon" ? 1.01 : 1.02);
    if (l.name == "patellar_tendon") l.transitionStrain = 0.02;  // a short toe region: a tendon, not a ligament
  }

  // The quadriceps end on the patella's upper pole (through a point on the anterior femur).
  for (auto& m : s.muscles) {
    if (m.name != "recfem_r" && m.name != "vaslat_r" && m.name != "vasmed_r") continue;
    const double z = m.name == "vaslat_r" ? 0.006 : m.name == "vasmed_r" ? -0.006 : 0.0;
    m.path.points.resize(1);  // keep the origin
    model::PathPointSpec via = m.path.points.back(), insertion = m.path.points.back();
    via.name = m.name + "-P2";
    via.frame = "femur_r";
    via.location = J + Vec3(0.035, 0.09, z);
    insertion.name = m.name + "-P3";
    insertion.frame = "patella_r";
    insertion.location = Vec3(0.010, 0.025, z);
    m.path.points.push_back(via);
    m.path.points.push_back(insertion);
  }
  // Reserves on the secondary coordinates, 1 N or N·m per unit control, as lenhart2015's reserve
  // file has them (costly: COMAK's weight 1000 per control²; the demo prints the largest).
  for (const auto& n : demoKneeSecondary()) {
      model::CoordinateActuatorSpec a;
      a.name = "reserve_" + n;
      a.coordinate = n;
      a.optimalForce = 1;
      s.actuators.push_back(a);
    }
  fitQuadricepsTendonSlack(s);
  return s;
}

std::vector<std::string> demoKneeSecondary() {
  return {"knee_add_r", "knee_rot_r", "knee_tx_r", "knee_ty_r", "knee_tz_r",
          "pf_flex_r",  "pf_rot_r",   "pf_tilt_r", "pf_tx_r",   "pf_ty_r",  "pf_tz_r"};
}

solve::ComakSettings demoKneeComakSettings(const model::Model& model) {
  solve::ComakSettings s;
  s.primary = {"hip_flexion_r", "knee_angle_r", "ankle_angle_r"};
  for (const auto& n : demoKneeSecondary()) {
    const auto id = model.findCoordinate(n);
    const bool translational = id && model.coordinates()[static_cast<size_t>(id->value)].motionType == model::MotionType::Translational;
    s.secondary.push_back({n, translational ? 0.005 : 0.05});
  }
  s.volumeWeighted = false;
  return s;
}

io::Table withSecondaryColumns(const model::Model& model, const io::Table& coordinates) {
  io::Table t = coordinates;
  for (const std::string& name : demoKneeSecondary()) {
    if (!model.findCoordinate(name) || t.column(name) >= 0) continue;
    t.labels.push_back(name);
    t.data.conservativeResize(Eigen::NoChange, t.data.cols() + 1);
    t.data.col(t.data.cols() - 1).setZero();
  }
  return t;
}

}  // namespace myoknee::demo
