// Joint reactions: Simbody's own reaction computation and static equilibrium on the demo leg;
// OpenSim 3.3's JointReaction on ps (issue 4) with the reference and with our static optimisation.
#include "myoknee/mechanics/joint_reaction.h"

#include "myoknee/demo/demo_model.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/osim.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/mechanics/knee_compartments.h"
#include "myoknee/solve/static_optimization.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace myoknee {
namespace {

using SimTK::Vec3;

std::unique_ptr<const model::Model> demoModel() { return model::compile(demo::makeDemoLegSpec()); }

void setPose(const model::Model& model, model::Data& data, double phase) {
  for (int c = 0; c < model.numCoordinates(); ++c) {
    data.q[c] = 0.2 * std::sin(phase + c);
    data.qdot[c] = 1.5 * std::cos(2 * phase + c);
    data.qddot[c] = 0;
  }
  mechanics::applyCouplers(model, data.q);
}

TEST(JointReaction, EqualsSimbodyMobilizerReactionsOfAFreeMotion) {
  // The model's System holds no forces, so Simbody's forward dynamics gives the free motion;
  // with those accelerations and no applied force our balance must give Simbody's reactions.
  const auto model = demoModel();
  model::Data data(*model);
  setPose(*model, data, 0.7);
  mechanics::calcVelocityKinematics(*model, data);
  SimTK::State s = data.state;
  model->system().realize(s, SimTK::Stage::Acceleration);
  for (int c = 0; c < model->numCoordinates(); ++c) data.qddot[c] = s.getUDot()[model->coordinate(model::CoordinateId{c}).q];
  SimTK::Vector_<SimTK::SpatialVec> simbody;
  model->matter().calcMobilizerReactionForces(s, simbody);

  mechanics::InverseDynamicsOptions none;
  none.gravity = none.springs = none.ligaments = false;
  const auto joints = mechanics::findReactionJoints(*model, {}, "test");
  mechanics::JointReactionWorkspace ws(*model);
  std::vector<mechanics::JointReaction> out(joints.size());
  mechanics::calcJointReactions(*model, data, {}, {}, none, joints, mechanics::ReactionFrame::Ground, ws, out);
  double scale = 0;
  for (const auto& j : joints) scale = std::max(scale, simbody[j.mobod][1].norm());
  ASSERT_GT(scale, 1.0);  // the motion is not trivial
  double worst = 0;
  for (size_t k = 0; k < joints.size(); ++k) {
    const auto& F = simbody[joints[k].mobod];
    for (int i = 0; i < 3; ++i)
      worst = std::max({worst, std::abs(out[k].moment[i] - F[0][i]), std::abs(out[k].force[i] - F[1][i])});
  }
  std::printf("demo leg free motion: our balance vs Simbody's calcMobilizerReactionForces: %.3g relative to the largest force\n",
              worst / scale);
  MYOKNEE_FIGURE("relative_difference", worst / scale);
  EXPECT_LT(worst, 1e-13 * scale);
  EXPECT_LT(ws.maxResidual, 1e-8 * scale);  // forward-dynamics accelerations need no extra force

  // In the parent: the same vectors and point, re-expressed.
  std::vector<mechanics::JointReaction> inParent(joints.size());
  mechanics::calcJointReactions(*model, data, {}, {}, none, joints, mechanics::ReactionFrame::Parent, ws, inParent);
  for (size_t k = 0; k < joints.size(); ++k) {
    const SimTK::Transform X_GP = mechanics::getBodyTransform(*model, data, joints[k].parent);
    EXPECT_NEAR((X_GP.R() * inParent[k].force - out[k].force).norm(), 0, 1e-9 * scale) << joints[k].name;
    EXPECT_NEAR((X_GP.R() * inParent[k].moment - out[k].moment).norm(), 0, 1e-9 * scale) << joints[k].name;
    EXPECT_NEAR((X_GP * inParent[k].point - out[k].point).norm(), 0, 1e-12) << joints[k].name;
  }
}

TEST(JointReaction, StaticLegCarriesTheWeightAndTheLoadBelowIt) {
  const auto model = demoModel();
  model::Data data(*model);
  setPose(*model, data, 0.3);
  data.qdot.setZero();
  const auto joints = mechanics::findReactionJoints(*model, {"knee_r"}, "test");
  const auto tibia = model->requireBody("tibia_r", "test"), foot = model->requireBody("foot_r", "test");
  mechanics::calcPositionKinematics(*model, data);
  // A 500 N load on the foot 5 cm from its origin, plus gravity.
  mechanics::BodyLoad load{foot, Vec3(0.05, 0.0, 0.01), Vec3(30, 500, -20), Vec3(1, 2, 3)};
  mechanics::JointReactionWorkspace ws(*model);
  std::vector<mechanics::JointReaction> out(1);
  mechanics::calcJointReactions(*model, data, {load}, {}, {}, joints, mechanics::ReactionFrame::Ground, ws, out);

  // Equilibrium of tibia + foot about the knee's child-frame origin M: reaction = −(weights + load).
  const Vec3 p_GM = out[0].point;
  Vec3 force = load.force_G, moment = load.torque_G;
  const Vec3 p_GP = mechanics::getBodyTransform(*model, data, foot) * load.p_BP;
  moment += (p_GP - p_GM) % load.force_G;
  for (const auto b : {tibia, foot}) {
    const auto& body = model->body(b);
    const Vec3 w = body.mass * model->gravity();
    force += w;
    moment += (mechanics::getBodyTransform(*model, data, b) * body.massCenter - p_GM) % w;
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(out[0].force[i], -force[i], 1e-9);
    EXPECT_NEAR(out[0].moment[i], -moment[i], 1e-9);
  }
  // Re-expressed in the child: the same vector.
  mechanics::calcJointReactions(*model, data, {load}, {}, {}, joints, mechanics::ReactionFrame::Child, ws, out);
  const SimTK::Rotation R_GT = mechanics::getBodyTransform(*model, data, tibia).R();
  EXPECT_NEAR(((R_GT * out[0].force) + force).norm(), 0, 1e-9);
}

TEST(JointReaction, UnknownJointIsAnInputError) {
  const auto model = demoModel();
  test::expectInputError([&] { mechanics::findReactionJoints(*model, {"knee_x"}, "demo"); }, {"knee_x", "knee_r"});
  test::expectInputError([] { mechanics::parseReactionFrame("body"); }, {"child, parent or ground"});
}

// ---- ps, OpenSim 3.3 (reference-opensim): JointReaction with all joints, on child, in child ----

struct Series {
  double rmse = 0, peak = 0, r2 = 0;
};

Series compare(const std::vector<double>& ours, const std::vector<double>& ref) {
  Series s;
  double mean = 0;
  for (double v : ref) mean += v / static_cast<double>(ref.size());
  double res = 0, tot = 0;
  for (size_t i = 0; i < ref.size(); ++i) {
    res += (ours[i] - ref[i]) * (ours[i] - ref[i]);
    tot += (ref[i] - mean) * (ref[i] - mean);
    s.peak = std::max(s.peak, std::abs(ref[i]));
  }
  s.rmse = std::sqrt(res / static_cast<double>(ref.size()));
  s.r2 = tot > 0 ? 1 - res / tot : 0;
  return s;
}

/// A column of `t` linearly interpolated at `at` (clamped at the ends).
std::vector<double> sample(const io::Table& t, const std::string& label, const std::vector<double>& at) {
  const int c = t.requireColumn(label);
  std::vector<double> out;
  for (double x : at) {
    const auto it = std::lower_bound(t.time.begin(), t.time.end(), x);
    const size_t i = std::clamp<size_t>(static_cast<size_t>(it - t.time.begin()), 1, t.time.size() - 1);
    const double w = std::clamp((x - t.time[i - 1]) / (t.time[i] - t.time[i - 1]), 0.0, 1.0);
    out.push_back((1 - w) * t.data(static_cast<Eigen::Index>(i - 1), c) + w * t.data(static_cast<Eigen::Index>(i), c));
  }
  return out;
}

std::vector<double> magnitude(const io::Table& t, const std::string& prefix, const std::vector<double>& at) {
  const auto x = sample(t, prefix + "fx", at), y = sample(t, prefix + "fy", at), z = sample(t, prefix + "fz", at);
  std::vector<double> m(x.size());
  for (size_t i = 0; i < m.size(); ++i) m[i] = std::sqrt(x[i] * x[i] + y[i] * y[i] + z[i] * z[i]);
  return m;
}

struct PsTrial {
  io::Table ik;
  io::ExternalLoads ext;
};

PsTrial loadTrial(const std::string& trial) {
  return {io::readSto(test::dataPath("ps/ik/PS_ngait_og_" + trial + "_kinematics.mot")),
          io::readExternalLoads(test::dataPath("ps/grf/PS_ngait_og_" + trial + "_External_Forces.xml"),
                                test::dataPath("ps/grf/PS_ngait_og_" + trial + "_kinetics.mot"))};
}

const std::string kKnee = "walker_knee_l_on_tibia_l_in_tibia_l_";

/// The left knee against the reference: |F| and the six components (RMSE, peak, R²).
struct KneeComparison {
  Series magnitude;
  Series component[6];  ///< fx fy fz mx my mz
  /// Worst of |F| and the force components' RMSE, in % of the reference peak |F|.
  double worstForcePercent() const {
    double w = magnitude.rmse;
    for (int i = 0; i < 3; ++i) w = std::max(w, component[i].rmse);
    return 100 * w / magnitude.peak;
  }
};

const char* kComponents[] = {"fx", "fy", "fz", "mx", "my", "mz"};

/// Prints the knee comparison and records its figures as `<prefix>_<quantity>` (e.g. ss1_fz_rmse).
KneeComparison reportKnee(const char* what, const std::string& trial, const io::Table& ours, const io::Table& ref) {
  const std::vector<double>& at = ours.time;
  KneeComparison k;
  k.magnitude = compare(magnitude(ours, kKnee, at), magnitude(ref, kKnee, at));
  const Series& mag = k.magnitude;
  std::printf("  %s %s knee |F|: RMSE %.3g N = %.3f %% of peak %.0f N, R² %.5f\n", what, trial.c_str(), mag.rmse,
              100 * mag.rmse / mag.peak, mag.peak, mag.r2);
  MYOKNEE_FIGURE(trial + "_F_rmse", mag.rmse);
  MYOKNEE_FIGURE(trial + "_F_rmse_percent", 100 * mag.rmse / mag.peak);
  MYOKNEE_FIGURE(trial + "_F_peak", mag.peak);
  MYOKNEE_FIGURE(trial + "_F_r2", mag.r2);
  for (int i = 0; i < 6; ++i) {
    const std::string c = kComponents[i];
    const Series s = k.component[i] = compare(sample(ours, kKnee + c, at), sample(ref, kKnee + c, at));
    std::printf("    %s: RMSE %.3f (%.2f %% of its peak %.2f, %.2f %% of peak |F|), R² %.4f\n", c.c_str(), s.rmse, 100 * s.rmse / s.peak,
                s.peak, 100 * s.rmse / mag.peak, s.r2);
    MYOKNEE_FIGURE(trial + "_" + c + "_rmse", s.rmse);
    MYOKNEE_FIGURE(trial + "_" + c + "_rmse_percent_of_its_peak", 100 * s.rmse / s.peak);
    MYOKNEE_FIGURE(trial + "_" + c + "_peak", s.peak);
  }
  return k;
}

/// The left knee's total, medial and lateral contact force (Winby's split, 20 mm each side) from a
/// reaction table, against eTibia in percent of the trial (0 % the first, 100 % the last IK frame;
/// the reaction linearly interpolated). Prints and records `<trial>_<F_total|F_medial|F_lateral>_*`.
struct ETibiaScore {
  Series total, medial, lateral;
  double peakOurs[3] = {0, 0, 0};
};

ETibiaScore compareWithETibia(const char* what, const std::string& trial, const io::Table& reaction, const io::Table& ik) {
  const double bw = 75 * 9.81;
  const io::Table et = io::readSto(test::dataPath("ps/etibia/PS_ngait_og_" + trial + "_etibia.sto"));
  std::vector<double> at;
  for (int i = 0; i <= 100; ++i) at.push_back(ik.time.front() + (ik.time.back() - ik.time.front()) * i / 100.0);
  const auto fx = sample(reaction, kKnee + "fx", at), fy = sample(reaction, kKnee + "fy", at), fz = sample(reaction, kKnee + "fz", at);
  const auto mx = sample(reaction, kKnee + "mx", at);
  std::vector<double> total, medial, lateral;
  mechanics::KneeCompartmentGeometry g;
  g.side = mechanics::KneeSide::Left;
  for (size_t i = 0; i < at.size(); ++i) {
    const auto c = mechanics::calcKneeCompartmentForces(Vec3(fx[i], fy[i], fz[i]), Vec3(mx[i], 0, 0), g);
    total.push_back(c.total);
    medial.push_back(c.medial);
    lateral.push_back(c.lateral);
  }
  ETibiaScore out;
  Series* series[3] = {&out.total, &out.medial, &out.lateral};
  const char* names[3] = {"F_total", "F_medial", "F_lateral"};
  const std::vector<double>* ours[3] = {&total, &medial, &lateral};
  for (int k = 0; k < 3; ++k) {
    std::vector<double> meas;
    const int c = et.requireColumn(names[k]);
    for (Eigen::Index i = 0; i < et.rows(); ++i) meas.push_back(et.data(i, c));
    const Series s = *series[k] = compare(*ours[k], meas);
    out.peakOurs[k] = *std::max_element(ours[k]->begin(), ours[k]->end());
    std::printf("  %s %s %s vs eTibia: RMSE %.1f N = %.3f BW, R² %.3f (peak ours %.0f N, measured %.0f N)\n", what, trial.c_str(),
                names[k], s.rmse, s.rmse / bw, s.r2, out.peakOurs[k], s.peak);
    const std::string p = trial + "_" + names[k];
    MYOKNEE_FIGURE(p + "_rmse", s.rmse);
    MYOKNEE_FIGURE(p + "_rmse_bw", s.rmse / bw);
    MYOKNEE_FIGURE(p + "_r2", s.r2);
    MYOKNEE_FIGURE(p + "_peak_ours", out.peakOurs[k]);
    MYOKNEE_FIGURE(p + "_peak_measured", s.peak);
  }
  return out;
}

TEST(JointReaction, PsReferenceForcesReproduceOpenSim33) {
  MYOKNEE_REQUIRE_DATA("ps/reference-opensim/PS_ngait_og_ss3_JointReaction_ReactionLoads.sto");
  const auto model = model::compile(io::readOsim(test::dataPath("ps/models/GC5.osim")));
  // Worst force-component RMSE [N] per joint, achieved on ss1 / ss3 (0.000 where it is below 1e-3).
  const std::map<std::string, std::pair<double, double>> achieved = {
      {"ground_pelvis", {0.001, 0.000}}, {"hip_r", {0.171, 0.187}},  {"walker_knee_r", {0.165, 0.218}}, {"patellofemoral_r", {0, 0}},
      {"ankle_r", {0.044, 0.056}},       {"subtalar_r", {0.044, 0.056}}, {"mtp_r", {0, 0}},           {"hip_l", {0.669, 0.438}},
      {"walker_knee_l", {0.728, 0.557}}, {"patellofemoral_l", {0, 0}}, {"ankle_l", {0.181, 0.139}},   {"subtalar_l", {0.181, 0.139}},
      {"mtp_l", {0, 0}},                 {"back", {0, 0}}};
  for (const std::string trial : {"ss1", "ss3"}) {
    const PsTrial t = loadTrial(trial);
    const mechanics::ExternalLoadSet loads(*model, t.ext);
    const io::Table forces = io::readSto(test::dataPath("ps/reference-opensim/PS_ngait_og_" + trial + "_StaticOptimization_force.sto"));
    const io::Table ref = io::readSto(test::dataPath("ps/reference-opensim/PS_ngait_og_" + trial + "_JointReaction_ReactionLoads.sto"));
    const auto r = mechanics::runJointReactionTrial(*model, t.ik, &loads, forces, {});
    ASSERT_EQ(r.loads.rows(), ref.rows());
    for (const auto& l : r.loads.labels) EXPECT_GE(ref.column(l), 0) << l;  // OpenSim's names
    const double residual = *std::max_element(r.maxResidual.begin(), r.maxResidual.end());
    std::printf("%s, reference SO forces: worst residual %.3g N·m, actuators without a column %zu\n", trial.c_str(), residual,
                r.actuatorsNotGiven.size());
    MYOKNEE_FIGURE(trial + "_worst_residual", residual);
    MYOKNEE_FIGURE(trial + "_actuators_without_a_column", static_cast<double>(r.actuatorsNotGiven.size()));
    // OpenSim 3.3's SO met τ to about 0.1 N·m (0.106 ss1, 0.074 ss3); the force file has every actuator.
    EXPECT_LT(residual, 0.2);
    EXPECT_EQ(r.actuatorsNotGiven.size(), 0u);
    const KneeComparison k = reportKnee("reference SO", trial, r.loads, ref);
    // Achieved (ss1 / ss3): |F| 0.01 / 0.01 N, fx 0.025 / 0.021, fy 0.034 / 0.027, fz 0.728 / 0.557 N;
    // moments 0.017 / 0.014 N·m at most.
    EXPECT_LT(k.magnitude.rmse, 0.05);
    EXPECT_LT(k.component[0].rmse, 0.06);
    EXPECT_LT(k.component[1].rmse, 0.08);
    EXPECT_LT(k.component[2].rmse, 1.5);
    for (int i = 3; i < 6; ++i) EXPECT_LT(k.component[i].rmse, 0.04) << kComponents[i];
    EXPECT_GT(k.magnitude.r2, 0.99999);
    // Every joint: worst force-component RMSE near what is achieved (2× + 0.005 N), moments < 0.08 N·m.
    double worstMoment = 0;
    for (const auto& j : r.joints) {
      const std::string p = j.name + "_on_" + model->body(j.child).name + "_in_" + model->body(j.child).name + "_";
      const Series mag = compare(magnitude(r.loads, p, r.loads.time), magnitude(ref, p, r.loads.time));
      double w = 0, wm = 0;
      for (const char* c : {"fx", "fy", "fz"}) w = std::max(w, compare(sample(r.loads, p + c, r.loads.time), sample(ref, p + c, r.loads.time)).rmse);
      for (const char* c : {"mx", "my", "mz"}) wm = std::max(wm, compare(sample(r.loads, p + c, r.loads.time), sample(ref, p + c, r.loads.time)).rmse);
      std::printf("    %-18s peak |F| %7.1f N, worst force RMSE %8.4f N (%.3f %%), worst moment RMSE %.4f N·m\n", j.name.c_str(),
                  mag.peak, w, mag.peak > 0 ? 100 * w / mag.peak : 0.0, wm);
      MYOKNEE_FIGURE(trial + "_" + j.name + "_worst_force_rmse", w);
      ASSERT_EQ(achieved.count(j.name), 1u) << j.name;
      const auto& a = achieved.at(j.name);
      EXPECT_LT(w, 2 * (trial == "ss1" ? a.first : a.second) + 0.005) << j.name;
      worstMoment = std::max(worstMoment, wm);
    }
    MYOKNEE_FIGURE(trial + "_worst_moment_rmse", worstMoment);
    EXPECT_EQ(r.joints.size(), achieved.size());
    EXPECT_LT(worstMoment, 0.08);
  }
}

TEST(JointReaction, PsOwnStaticOptimizationKneeWithin5PercentAndContactVsETibia) {
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss3_etibia.sto");
  MYOKNEE_REQUIRE_DATA("ps/reference-opensim/PS_ngait_og_ss3_JointReaction_ReactionLoads.sto");
  const auto model = model::compile(io::readOsim(test::dataPath("ps/models/GC5.osim")));
  for (const std::string trial : {"ss1", "ss3"}) {
    const PsTrial t = loadTrial(trial);
    const mechanics::ExternalLoadSet loads(*model, t.ext);
    solve::StaticOptimizationSettings so;
    const auto sor = solve::runStaticOptimizationTrial(*model, t.ik, &loads, so);
    mechanics::JointReactionTrialSettings js;
    js.joints = {"walker_knee_l"};
    const auto r = mechanics::runJointReactionTrial(*model, t.ik, &loads, sor.force, js);
    const io::Table ref = io::readSto(test::dataPath("ps/reference-opensim/PS_ngait_og_" + trial + "_JointReaction_ReactionLoads.sto"));
    const auto worstRow = std::max_element(r.maxResidual.begin(), r.maxResidual.end()) - r.maxResidual.begin();
    std::printf("%s, our SO: worst residual %.3g N·m (row %ld of %zu, t = %.9f s; coordinates from %.9f s), actuators without a "
                "column %zu\n", trial.c_str(), r.maxResidual[worstRow], static_cast<long>(worstRow), r.maxResidual.size(),
                r.loads.time[worstRow], t.ik.time.front(), r.actuatorsNotGiven.size());
    // Our SO met τ to 1e-13 N·m at its rows, and the reaction is evaluated at those same rows, the
    // first of them OpenSim's resampled −2.2e-7 s (the splines extrapolate there): every row is exact.
    MYOKNEE_FIGURE(trial + "_worst_residual", r.maxResidual[worstRow]);
    MYOKNEE_FIGURE(trial + "_first_row_time", r.loads.time.front());
    EXPECT_LT(r.maxResidual[worstRow], 1e-11);
    EXPECT_EQ(r.actuatorsNotGiven.size(), 0u);
    const KneeComparison k = reportKnee("our SO", trial, r.loads, ref);
    // The check is 5 % of the peak; achieved 0.23 % (ss1) and 0.12 % (ss3).
    EXPECT_LT(k.worstForcePercent(), 0.5);
    for (int i = 3; i < 6; ++i) EXPECT_LT(k.component[i].rmse, 0.1) << kComponents[i];  // 0.047 N·m at most
    EXPECT_GT(k.magnitude.r2, 0.9999);

    // Knee contact forces against eTibia (in vivo): achieved ss1 / ss3 total RMSE 227 / 357 N,
    // R² 0.839 / 0.575; medial 222 / 301 N, R² 0.759 / 0.473; lateral 251 / 202 N, R² −0.042 / 0.035.
    const ETibiaScore e = compareWithETibia("our SO", trial, r.loads, t.ik);
    const bool ss1 = trial == "ss1";
    EXPECT_LT(e.total.rmse, ss1 ? 250 : 390);
    EXPECT_GT(e.total.r2, ss1 ? 0.80 : 0.52);
    EXPECT_LT(e.medial.rmse, ss1 ? 245 : 330);
    EXPECT_GT(e.medial.r2, ss1 ? 0.70 : 0.40);
    EXPECT_LT(e.lateral.rmse, ss1 ? 275 : 225);
    EXPECT_GT(e.lateral.r2, ss1 ? -0.15 : -0.10);
  }
}

TEST(JointReaction, PsOpenSim33ReactionVsETibia) {
  // The same split and resampling applied to OpenSim 3.3's own reaction file: an independent check
  // of the eTibia figures above (they follow from the reference to within its 0.7 N).
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss3_etibia.sto");
  MYOKNEE_REQUIRE_DATA("ps/reference-opensim/PS_ngait_og_ss3_JointReaction_ReactionLoads.sto");
  for (const std::string trial : {"ss1", "ss3"}) {
    const io::Table ik = io::readSto(test::dataPath("ps/ik/PS_ngait_og_" + trial + "_kinematics.mot"));
    const io::Table ref = io::readSto(test::dataPath("ps/reference-opensim/PS_ngait_og_" + trial + "_JointReaction_ReactionLoads.sto"));
    const ETibiaScore e = compareWithETibia("OpenSim 3.3", trial, ref, ik);
    // Achieved ss1 / ss3: total RMSE 227 / 357 N, R² 0.840 / 0.575.
    EXPECT_NEAR(e.total.rmse, trial == "ss1" ? 227 : 357, 5);
    EXPECT_NEAR(e.total.r2, trial == "ss1" ? 0.840 : 0.575, 0.01);
  }
}

}  // namespace
}  // namespace myoknee
