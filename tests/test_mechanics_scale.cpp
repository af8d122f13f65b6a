// Model scaling (mechanics/scale.h): the kernels on a small spec, then OpenSim's ScaleTool on
// Rajagopal2015 (ps/models) against OpenSim 4.5.1's outputs and Rajagopal2015-scaled.osim.
#include "myoknee/mechanics/scale.h"

#include "figures.h"
#include "shared_data.h"

#include "myoknee/error.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/scale_settings.h"
#include "myoknee/io/table.h"
#include "myoknee/io/trc.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace myoknee::mechanics {
namespace {

using model::Vec3;

// Two bodies on a pin chain: a thigh hanging from ground and a shank below it.
model::ModelSpec twoBodySpec() {
  model::ModelSpec s;
  s.name = "two";
  s.file = "two.osim";
  for (const char* n : {"thigh", "shank"}) {
    model::BodySpec b;
    b.name = n;
    b.mass = 4.0;
    b.massCenter = Vec3(0, -0.2, 0);
    b.inertia = {0.05, 0.005, 0.05, 0.001, 0, 0};
    s.bodies.push_back(b);
  }
  const auto joint = [&](const std::string& name, const std::string& parent, const std::string& child, const Vec3& at) {
    model::JointSpec j;
    j.name = name;
    j.parentFrame = "/jointset/" + name + "/" + parent + "_offset";
    j.childFrame = "/jointset/" + name + "/" + child + "_offset";
    s.frames.push_back({j.parentFrame, parent, at, Vec3::Zero(), {}});
    s.frames.push_back({j.childFrame, child, Vec3::Zero(), Vec3::Zero(), {}});
    j.coordinates = {name + "_q"};
    j.axes[0].coordinates = {name + "_q"};
    j.axes[0].axis = Vec3::UnitZ();
    j.axes[0].function = model::FunctionSpec::linear(1, 0);
    j.axes[1].axis = Vec3::UnitX();
    j.axes[2].axis = Vec3::UnitY();
    j.axes[3].axis = Vec3::UnitX();
    j.axes[4].axis = Vec3::UnitY();
    j.axes[5].axis = Vec3::UnitZ();
    j.axes[3].function = model::FunctionSpec::constant(0.01);
    s.joints.push_back(j);
    model::CoordinateSpec c;
    c.name = name + "_q";
    c.joint = name;
    s.coordinates.push_back(c);
  };
  joint("hip", "ground", "thigh", Vec3(0, 1, 0));
  joint("knee", "thigh", "shank", Vec3(0, -0.4, 0));
  s.markers.push_back({"T", "thigh", Vec3(0.05, -0.1, 0), false});
  s.markers.push_back({"K", "thigh", Vec3(0.05, -0.4, 0), false});
  s.markers.push_back({"A", "shank", Vec3(0.05, -0.4, 0), true});
  model::MuscleSpec m;
  m.name = "vas";
  m.type = "Millard2012EquilibriumMuscle";
  m.parameters.maxIsometricForce = 1000;
  m.parameters.optimalFibreLength = 0.1;
  m.parameters.tendonSlackLength = 0.2;
  model::PathPointSpec a, b;
  a.name = "origin";
  a.frame = "thigh";
  a.location = Vec3(0.03, -0.1, 0);
  b.name = "insertion";
  b.frame = "shank";
  b.location = Vec3(0.03, -0.1, 0);
  m.path.points = {a, b};
  s.muscles.push_back(m);
  return s;
}

TEST(Scale, GeometryMassAndInertiaScaleAsOpenSimDoes) {
  const model::ModelSpec spec = twoBodySpec();
  BodyScales scales;
  scales.factors = {Vec3::Constant(1.1), Vec3::Constant(0.9)};
  const model::ModelSpec s = scaleModelSpec(spec, scales, true, 10.0);
  // Locations on a body × its factors; the ground-side frame of the hip unchanged.
  EXPECT_DOUBLE_EQ(s.bodies[0].massCenter.y(), -0.22);
  EXPECT_DOUBLE_EQ(s.frames[0].translation.y(), 1.0);
  EXPECT_DOUBLE_EQ(s.frames[2].translation.y(), -0.44);
  EXPECT_DOUBLE_EQ(s.markers[2].location.y(), -0.36);
  EXPECT_DOUBLE_EQ(s.muscles[0].path.points[1].location.x(), 0.027);
  // Masses preserve their distribution and sum to the subject's; inertia × s² × mass factor.
  EXPECT_NEAR(s.bodies[0].mass + s.bodies[1].mass, 10.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.bodies[0].mass, 5.0);
  EXPECT_NEAR(s.bodies[1].inertia[0], 0.05 * 0.81 * 1.25, 1e-15);
  EXPECT_NEAR(s.bodies[1].inertia[3], 0.001 * 0.81 * 1.25, 1e-15);
  // Translation functions: the parent body's factor (none for ground's child).
  EXPECT_EQ(s.joints[0].axes[3].function.kind, model::FunctionSpec::Kind::Constant);
  ASSERT_EQ(s.joints[1].axes[3].function.kind, model::FunctionSpec::Kind::Multiplier);
  EXPECT_DOUBLE_EQ(s.joints[1].axes[3].function.scale, 1.1);
  // Without preserve_mass_distribution the mass scales with the volume.
  const model::ModelSpec v = scaleModelSpec(spec, scales, false, 10.0);
  EXPECT_NEAR(v.bodies[0].mass, 4.0 * 1.331, 1e-12);
  EXPECT_NEAR(v.bodies[0].inertia[1], 0.005 * 1.21 * 1.331, 1e-15);
}

TEST(Scale, UnequalFactorsUseTheCylinderRuleForInertia) {
  // A uniform cylinder (mass m, radius r, length L along y): Iyy = m r²/2, Ixx = Izz = m (L²/12 + r²/4).
  const double m = 2, r = 0.05, L = 0.4;
  model::ModelSpec spec = twoBodySpec();
  spec.bodies[0].mass = m;
  spec.bodies[0].inertia = {m * (L * L / 12 + r * r / 4), m * r * r / 2, m * (L * L / 12 + r * r / 4), 0, 0, 0};
  BodyScales scales;
  scales.factors = {Vec3(1.2, 1.5, 1.2), Vec3::Ones()};
  const model::ModelSpec s = scaleModelSpec(spec, scales, true, -1);
  const double r2 = 1.2 * r, L2 = 1.5 * L;
  EXPECT_NEAR(s.bodies[0].inertia[1], m * r2 * r2 / 2, 1e-14);
  EXPECT_NEAR(s.bodies[0].inertia[0], m * (L2 * L2 / 12 + r2 * r2 / 4), 1e-14);
  EXPECT_DOUBLE_EQ(s.bodies[0].mass, m);
}

TEST(Scale, MuscleLengthsFollowThePathLengthRatio) {
  const model::ModelSpec spec = twoBodySpec();
  BodyScales scales;
  scales.factors = {Vec3::Constant(1.1), Vec3::Constant(1.1)};
  model::ModelSpec s = scaleModelSpec(spec, scales, true, 8.0);
  const auto g = model::compile(spec, model::CompileOptions::withoutContact());
  const auto m = model::compile(s, model::CompileOptions::withoutContact());
  scaleMuscleLengths(*g, *m, s);
  // Every length on the path ×1.1 (the knee frame and the translation function too): so is the path.
  EXPECT_NEAR(s.muscles[0].parameters.optimalFibreLength, 0.11, 1e-14);
  EXPECT_NEAR(s.muscles[0].parameters.tendonSlackLength, 0.22, 1e-14);
}

TEST(Scale, FactorsFollowMeasurementsManualScalesAndTheirOrder) {
  const model::ModelSpec spec = twoBodySpec();
  const auto model = model::compile(spec, model::CompileOptions::withoutContact());
  const auto p = calcDefaultMarkerPositions(*model);
  const auto v = [&](int i) { return Eigen::Vector3d(p[static_cast<size_t>(i)][0], p[static_cast<size_t>(i)][1], p[static_cast<size_t>(i)][2]); };
  // Experimental markers: T–K 1.1 times the model's distance, K–A 0.9 times, in frames 0 and 1;
  // frame 2 (outside the time range) twice the model's.
  io::MarkerTable t;
  t.markers = {"T", "K", "A"};
  t.time = {0, 0.5, 1.0};
  t.xyz.resize(3, 9);
  for (int r = 0; r < 3; ++r) {
    const double a = r < 2 ? 1.1 : 2.0, b = r < 2 ? 0.9 : 2.0;
    const Eigen::Vector3d T = v(0) + Eigen::Vector3d(0.01 * r, 0, 0), K = T + a * (v(1) - v(0)), A = K + b * (v(2) - v(1));
    t.xyz.row(r) << T.transpose(), K.transpose(), A.transpose();
  }
  io::ScaleSettings s;
  s.file = "setup.xml";
  s.scalerTimeRange = {0, 0.5};
  io::ScaleMeasurement thigh{"thigh", true, {{"T", "K"}}, {{"thigh", {true, true, true}}}, "thigh"};
  io::ScaleMeasurement mean{"mean", true, {{"T", "K"}, {"K", "A"}}, {{"thigh", {true, false, false}}}, "mean"};
  io::ScaleMeasurement shank{"shank", true, {{"K", "A"}}, {{"shank", {false, true, false}}}, "shank"};
  s.measurements = {thigh, mean, shank};
  s.manualScales = {{"shank", Vec3(1.2, 1.3, 1.4), true, "scale"}, {"thigh", Vec3(5, 5, 5), false, "off"}};
  s.scalingOrder = {io::ScaleSettings::Step::Measurements, io::ScaleSettings::Step::ManualScale};
  BodyScales b = calcBodyScales(*model, s, &t);
  ASSERT_EQ(b.measurements.size(), 3u);
  EXPECT_NEAR(b.measurements[0].factor, 1.1, 1e-12);
  EXPECT_NEAR(b.measurements[1].factor, 1.0, 1e-12);  // the mean of the pairs' ratios
  EXPECT_NEAR(b.factors[0][0], 1.0, 1e-12);           // a later measurement replaces the listed axis
  EXPECT_NEAR(b.factors[0][1], 1.1, 1e-12);
  EXPECT_EQ(b.factors[1], Vec3(1.2, 1.3, 1.4));       // the manual scale comes last
  // The other order: the shank measurement replaces only Y of the manual scale.
  s.scalingOrder = {io::ScaleSettings::Step::ManualScale, io::ScaleSettings::Step::Measurements};
  b = calcBodyScales(*model, s, &t);
  EXPECT_NEAR(b.factors[1][0], 1.2, 1e-12);
  EXPECT_NEAR(b.factors[1][1], 0.9, 1e-12);
  EXPECT_NEAR(b.factors[1][2], 1.4, 1e-12);
  // A marker the table lacks is named with its measurement.
  s.measurements[2].markerPairs = {{"K", "Z"}};
  test::expectInputError([&] { calcBodyScales(*model, s, &t); }, {"setup.xml", "shank", "'Z'"});
}

TEST(Scale, MarkerAveragingSkipsMissingSamples) {
  io::MarkerTable t;
  t.markers = {"A"};
  t.time = {0, 0.1, 0.2, 0.3};
  t.xyz.resize(4, 3);
  t.xyz << 1, 2, 3, NAN, NAN, NAN, 3, 4, 5, 9, 9, 9;
  const io::MarkerTable a = averageMarkerFrames(t, 0, 0.2);
  ASSERT_EQ(a.xyz.rows(), 1);
  EXPECT_DOUBLE_EQ(a.xyz(0, 0), 2.0);
  EXPECT_DOUBLE_EQ(a.xyz(0, 2), 4.0);
  // max_marker_movement: the box of (1,2,3)–(3,4,5) has a diagonal of sqrt(12) = 3.46.
  EXPECT_NO_THROW(averageMarkerFrames(t, 0, 0.2, 3.5));
  test::expectInputError([&] { averageMarkerFrames(t, 0, 0.2, 3.4); }, {"marker A", "max_marker_movement 3.4 m", "3.4641"});
}

// ---- OpenSim's ScaleTool on Rajagopal2015 (ps/models) ----

constexpr const char* kGeneric = "ps/models/Rajagopal2015_no_arms.osim";
constexpr const char* kSetup = "ps/models/scale-opensim45/setup_scale.xml";

struct RajagopalRun {
  model::ModelSpec generic;
  io::ScaleSettings settings;
  io::MarkerTable markers;
  ScaleResult result;      ///< the whole ScaleTool
  ScaleResult scaledOnly;  ///< MarkerPlacer off: the scaled model before placement
};

const RajagopalRun& rajagopalRun() {
  static const RajagopalRun run = [] {
    RajagopalRun r;
    r.generic = io::readOsim(test::dataPath(kGeneric));
    r.settings = io::readScaleSettings(test::dataPath(kSetup));
    r.markers = io::readTrc(r.settings.scalerMarkerPath);
    r.result = runScaleTool(r.generic, r.settings, &r.markers, &r.markers);
    io::ScaleSettings noPlacer = r.settings;
    noPlacer.placerApply = false;
    r.scaledOnly = runScaleTool(r.generic, noPlacer, &r.markers, nullptr);
    return r;
  }();
  return run;
}

template <class T>
std::map<std::string, const T*> byName(const std::vector<T>& v) {
  std::map<std::string, const T*> m;
  for (const auto& x : v) m[x.name] = &x;
  return m;
}

double relDiff(double a, double b) { return std::fabs(a - b) / std::max(std::fabs(b), 1e-300); }

TEST(ScaleRajagopal, ScaleFactorsEqualOpenSims) {
  MYOKNEE_REQUIRE_DATA(kGeneric);
  const auto& run = rajagopalRun();
  const auto reference = io::readScaleSet(test::dataPath("ps/models/scale-opensim45/opensim45_scale_factors.xml"));
  double worst = 0;
  int compared = 0;
  for (const auto& s : reference) {
    // OpenSim 4.5 also lists ground and the joints' offset frames.
    const auto it = std::find_if(run.generic.bodies.begin(), run.generic.bodies.end(), [&](const auto& b) { return b.name == s.body; });
    if (it == run.generic.bodies.end()) continue;
    const Vec3& f = run.result.scales.factors[static_cast<size_t>(it - run.generic.bodies.begin())];
    worst = std::max(worst, (f - s.factors).cwiseAbs().maxCoeff());
    ++compared;
  }
  EXPECT_EQ(compared, static_cast<int>(run.generic.bodies.size()));
  // OpenSim writes 6 significant digits.
  EXPECT_LT(MYOKNEE_FIGURE("max_abs_diff", worst), 5e-6);
}

/// The largest relative differences of masses, inertias, l0 and lts, and the largest marker and
/// wrap-object differences (m) against a reference model.
struct ModelDiffs {
  double mass = 0, inertia = 0, l0 = 0, lts = 0, marker = 0, wrap = 0, pathPoint = 0;
  int muscles = 0, markers = 0, wraps = 0;
};

ModelDiffs compare(const model::ModelSpec& ours, const model::ModelSpec& ref) {
  ModelDiffs d;
  const auto bodies = byName(ref.bodies);
  for (const auto& b : ours.bodies) {
    const auto* r = bodies.at(b.name);
    d.mass = std::max(d.mass, relDiff(b.mass, r->mass));
    double scale = 0;
    for (double v : r->inertia) scale = std::max(scale, std::fabs(v));
    for (size_t i = 0; i < 6; ++i) d.inertia = std::max(d.inertia, std::fabs(b.inertia[i] - r->inertia[i]) / scale);
  }
  const auto muscles = byName(ref.muscles);
  for (const auto& m : ours.muscles) {
    const auto it = muscles.find(m.name);
    if (it == muscles.end()) continue;
    ++d.muscles;
    d.l0 = std::max(d.l0, relDiff(m.parameters.optimalFibreLength, it->second->parameters.optimalFibreLength));
    d.lts = std::max(d.lts, relDiff(m.parameters.tendonSlackLength, it->second->parameters.tendonSlackLength));
    for (size_t i = 0; i < m.path.points.size() && i < it->second->path.points.size(); ++i)
      d.pathPoint = std::max(d.pathPoint, (m.path.points[i].location - it->second->path.points[i].location).cwiseAbs().maxCoeff());
  }
  const auto markers = byName(ref.markers);
  for (const auto& m : ours.markers) {
    const auto it = markers.find(m.name);
    if (it == markers.end()) continue;
    ++d.markers;
    d.marker = std::max(d.marker, (m.location - it->second->location).norm());
  }
  const auto wraps = byName(ref.wrapObjects);
  for (const auto& w : ours.wrapObjects) {
    const auto* r = wraps.at(w.name);
    ++d.wraps;
    d.wrap = std::max({d.wrap, (w.translation - r->translation).cwiseAbs().maxCoeff(), std::fabs(w.radius - r->radius),
                       std::fabs(w.length - r->length)});
  }
  return d;
}

TEST(ScaleRajagopal, ScaledModelEqualsOpenSim45s) {
  MYOKNEE_REQUIRE_DATA(kGeneric);
  const auto& run = rajagopalRun();
  const model::ModelSpec ref = io::readOsim(test::dataPath("ps/models/scale-opensim45/opensim45_scaled_placed.osim"));
  const ModelDiffs d = compare(run.scaledOnly.scaled, ref);
  EXPECT_EQ(d.muscles, 80);
  EXPECT_EQ(d.wraps, 40);
  EXPECT_NEAR(run.result.scaledMass, 75.0, 1e-12);
  EXPECT_LT(MYOKNEE_FIGURE("mass_rel", d.mass), 1e-14);
  EXPECT_LT(MYOKNEE_FIGURE("inertia_rel", d.inertia), 1e-14);
  // The gastrocnemii differ most (OpenSim 4.5's own Rajagopal2015-scaled.osim differs as much from 3.3's).
  EXPECT_LT(MYOKNEE_FIGURE("l0_rel", d.l0), 7.6e-4);
  EXPECT_LT(MYOKNEE_FIGURE("lts_rel", d.lts), 7.6e-4);
  EXPECT_LT(MYOKNEE_FIGURE("path_point_m", d.pathPoint), 1e-15);
  EXPECT_LT(MYOKNEE_FIGURE("wrap_m", d.wrap), 1e-15);
  // Markers placed at our static pose (StaticPose… says how it differs from OpenSim's).
  const ModelDiffs placed = compare(run.result.scaled, ref);
  EXPECT_EQ(placed.markers, 47);
  EXPECT_LT(MYOKNEE_FIGURE("placed_marker_mm", placed.marker * 1e3), 9.5);
}

/// OpenSim 4.5's static pose (model coordinate order, SI).
Eigen::VectorXd openSimStaticPose(const model::ModelSpec& spec) {
  const io::Table ref = io::readSto(test::dataPath("ps/models/scale-opensim45/opensim45_static_pose.mot"));
  Eigen::VectorXd q(static_cast<Eigen::Index>(spec.coordinates.size()));
  for (size_t i = 0; i < spec.coordinates.size(); ++i) {
    const auto& c = spec.coordinates[i];
    q[static_cast<Eigen::Index>(i)] = ref.data(0, ref.requireColumn("/jointset/" + c.joint + "/" + c.name + "/value"));
  }
  return q;
}

TEST(ScaleRajagopal, StaticPoseNearOpenSim45sAndCheaper) {
  MYOKNEE_REQUIRE_DATA(kGeneric);
  const auto& run = rajagopalRun();
  ASSERT_TRUE(run.result.placement);
  EXPECT_TRUE(run.result.placement->status.converged);
  const Eigen::VectorXd ref = openSimStaticPose(run.result.scaled);
  double rot = 0, trans = 0;
  for (size_t i = 0; i < run.result.scaled.coordinates.size(); ++i) {
    const double diff = std::fabs(run.result.placement->q[static_cast<Eigen::Index>(i)] - ref[static_cast<Eigen::Index>(i)]);
    double& worst = run.result.scaled.coordinates[i].motionType == model::MotionType::Translational ? trans : rot;
    worst = std::max(worst, diff);
  }
  // OpenSim's assembly stops short of the optimum: the same weighted marker cost is higher at its pose.
  const auto scaled = model::compile(run.scaledOnly.scaled, model::CompileOptions::withoutContact());
  const io::MarkerTable pose = averageMarkerFrames(run.markers, run.settings.placerTimeRange[0], run.settings.placerTimeRange[1]);
  const IKProblem problem = makeIKProblem(*scaled, pose, &run.settings.tasks);
  model::Data data(*scaled);
  data.q = run.result.placement->q;
  const double ours = calcIKCost(*scaled, data, problem, pose, 0);
  data.q = ref;
  const double theirs = calcIKCost(*scaled, data, problem, pose, 0);
  EXPECT_LT(MYOKNEE_FIGURE("cost_ours_m2", ours), theirs);
  MYOKNEE_FIGURE("cost_opensim_m2", theirs);
  EXPECT_LT(MYOKNEE_FIGURE("rotation_rad", rot), 0.046);
  EXPECT_LT(MYOKNEE_FIGURE("translation_m", trans), 6e-4);
}

TEST(ScaleRajagopal, MarkersPlacedAtOpenSimsPoseEqualOpenSim45s) {
  MYOKNEE_REQUIRE_DATA(kGeneric);
  const auto& run = rajagopalRun();
  const auto scaled = model::compile(run.scaledOnly.scaled, model::CompileOptions::withoutContact());
  const io::MarkerTable pose = averageMarkerFrames(run.markers, run.settings.placerTimeRange[0], run.settings.placerTimeRange[1]);
  model::ModelSpec placed = run.scaledOnly.scaled;
  MarkerPlacement p;
  placeMarkersAtPose(*scaled, pose, openSimStaticPose(placed), placed, p);
  EXPECT_EQ(p.moved.size(), 47u);
  EXPECT_EQ(p.removed.size(), 3u);
  model::ModelSpec ref = placed;
  io::readMarkerSet(test::dataPath("ps/models/scale-opensim45/opensim45_markers.xml"), ref);
  ASSERT_EQ(ref.markers.size(), 47u);
  const ModelDiffs d = compare(placed, ref);
  EXPECT_EQ(d.markers, 47);
  // The pose file's 8 decimals limit the agreement.
  EXPECT_LT(MYOKNEE_FIGURE("marker_mm", d.marker * 1e3), 2e-4);
}

TEST(ScaleRajagopal, ScaledModelEqualsRajagopal2015Scaled) {
  MYOKNEE_REQUIRE_DATA(kGeneric);
  const auto& run = rajagopalRun();
  const model::ModelSpec ref = io::readOsim(test::dataPath("ps/models/Rajagopal2015-scaled.osim"));
  const ModelDiffs d = compare(run.scaledOnly.scaled, ref);
  EXPECT_EQ(d.muscles, 80);
  EXPECT_EQ(d.wraps, 40);
  // That file writes 6 significant digits for some values (mass_center, path points).
  EXPECT_LT(MYOKNEE_FIGURE("mass_rel", d.mass), 1e-14);
  EXPECT_LT(MYOKNEE_FIGURE("inertia_rel", d.inertia), 1e-14);
  EXPECT_LT(MYOKNEE_FIGURE("l0_rel", d.l0), 2e-7);
  EXPECT_LT(MYOKNEE_FIGURE("lts_rel", d.lts), 2e-7);
  EXPECT_LT(MYOKNEE_FIGURE("path_point_m", d.pathPoint), 5e-7);
  EXPECT_LT(MYOKNEE_FIGURE("wrap_m", d.wrap), 5e-7);
}

TEST(ScaleRajagopal, WrittenModelReadsBackAsScaled) {
  MYOKNEE_REQUIRE_DATA(kGeneric);
  const auto& run = rajagopalRun();
  const std::string out = (test::tempDir("scale-write") / "scaled.osim").string();
  io::writeScaledOsim(test::dataPath(kGeneric), run.result.scaled, "test", out);
  const model::ModelSpec back = io::readOsim(out);
  const ModelDiffs d = compare(back, run.result.scaled);
  EXPECT_EQ(d.markers, 47);
  EXPECT_EQ(back.markers.size(), 47u);
  EXPECT_LT(d.mass + d.inertia + d.l0 + d.lts + d.pathPoint + d.wrap + d.marker, 1e-15);
  // 21 translation functions became MultiplierFunctions (7 CustomJoints whose parent is a body).
  int multipliers = 0;
  for (const auto& j : back.joints)
    for (int a = 3; a < 6; ++a) multipliers += j.axes[static_cast<size_t>(a)].function.kind == model::FunctionSpec::Kind::Multiplier;
  EXPECT_EQ(multipliers, 21);
  // The compiled read-back puts the markers where the scaled spec does.
  const auto a = model::compile(back, model::CompileOptions::withoutContact());
  const auto b = model::compile(run.result.scaled, model::CompileOptions::withoutContact());
  const auto pa = calcDefaultMarkerPositions(*a), pb = calcDefaultMarkerPositions(*b);
  ASSERT_EQ(pa.size(), pb.size());
  double worst = 0;
  for (size_t i = 0; i < pa.size(); ++i) worst = std::max(worst, (pa[i] - pb[i]).norm());
  EXPECT_LT(worst, 1e-15);
}

TEST(ScaleRajagopal, OpenSim4DocumentsAreWrittenInTheirOwnLayout) {
  // OpenSim 4.5's model (4.x layout: PhysicalOffsetFrames, <inertia>, MultiplierFunctions already
  // there) scaled again by 1.1 everywhere, written and read back.
  const std::string file = test::dataPath("ps/models/scale-opensim45/opensim45_scaled_placed.osim");
  MYOKNEE_REQUIRE_DATA("ps/models/scale-opensim45/opensim45_scaled_placed.osim");
  const model::ModelSpec spec = io::readOsim(file);
  BodyScales scales;
  scales.factors.assign(spec.bodies.size(), Vec3::Constant(1.1));
  model::ModelSpec scaled = scaleModelSpec(spec, scales, true, 80.0);
  const auto g = model::compile(spec, model::CompileOptions::withoutContact());
  const auto m = model::compile(scaled, model::CompileOptions::withoutContact());
  scaleMuscleLengths(*g, *m, scaled);
  const std::string out = (test::tempDir("scale-write-4x") / "scaled.osim").string();
  io::writeScaledOsim(file, scaled, "", out);
  const model::ModelSpec back = io::readOsim(out);
  const ModelDiffs d = compare(back, scaled);
  EXPECT_EQ(d.markers, 47);
  EXPECT_LT(d.mass + d.inertia + d.l0 + d.lts + d.pathPoint + d.wrap + d.marker, 1e-15);
  double frames = 0;
  for (size_t i = 0; i < back.frames.size(); ++i) frames = std::max(frames, (back.frames[i].translation - scaled.frames[i].translation).norm());
  EXPECT_LT(frames, 1e-15);
  // Every path length × 1.1 (all bodies and joint translations scale alike): so are l0 and lts.
  for (size_t i = 0; i < spec.muscles.size(); ++i)
    EXPECT_NEAR(back.muscles[i].parameters.optimalFibreLength / spec.muscles[i].parameters.optimalFibreLength, 1.1, 1e-12) << spec.muscles[i].name;
  // The existing MultiplierFunctions have their scale multiplied, not a second one around them.
  int nested = 0;
  for (const auto& j : back.joints)
    for (int a = 3; a < 6; ++a) {
      const auto& f = j.axes[static_cast<size_t>(a)].function;
      nested += f.kind == model::FunctionSpec::Kind::Multiplier && f.inner && f.inner->kind == model::FunctionSpec::Kind::Multiplier;
    }
  EXPECT_EQ(nested, 0);
}

}  // namespace
}  // namespace myoknee::mechanics
