// Inverse dynamics of whole trials against OpenSim's InverseDynamicsTool results.
#include "myoknee/error.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/osim.h"
#include "myoknee/mechanics/inverse_dynamics_trial.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <regex>

using namespace myoknee;

namespace {

struct ColumnDiff {
  std::string label;
  double rms = 0, peak = 0;
};

/// RMS difference per column of `ours` against `ref` at the reference's times (matched to 1e-6 s).
std::vector<ColumnDiff> compare(const io::Table& ours, const io::Table& ref) {
  std::vector<ColumnDiff> out;
  for (size_t c = 0; c < ref.labels.size(); ++c) {
    const int oc = ours.column(ref.labels[c]);
    if (oc < 0) continue;
    ColumnDiff d{ref.labels[c]};
    int n = 0;
    for (Eigen::Index r = 0; r < ref.rows(); ++r) {
      auto it = std::lower_bound(ours.time.begin(), ours.time.end(), ref.time[r] - 1e-6);
      if (it == ours.time.end() || std::abs(*it - ref.time[r]) > 1e-6) continue;
      const double e = ours.data(it - ours.time.begin(), oc) - ref.data(r, c);
      d.rms += e * e;
      d.peak = std::max(d.peak, std::abs(ref.data(r, c)));
      ++n;
    }
    d.rms = n ? std::sqrt(d.rms / n) : NAN;
    out.push_back(d);
  }
  return out;
}

}  // namespace

TEST(InverseDynamicsTrial, JamWalkingReproducesOpenSim) {
  MYOKNEE_REQUIRE_DATA("jam-walking/model/lenhart2015.osim");
  const auto model = model::compile(io::readOsim(test::dataPath("jam-walking/model/lenhart2015.osim")), model::CompileOptions::withoutContact());
  const io::Table q = io::readSto(test::dataPath("jam-walking/reference/results/comak/walking_values.sto"));
  const io::ExternalLoads ext = io::readExternalLoads(test::dataPath("jam-walking/motion/overground_17_ext_loads.xml"));
  const mechanics::ExternalLoadSet loads(*model, ext);
  mechanics::TrialSettings s;
  s.lowpassCutoff = 6;
  s.startTime = 1.26;
  s.endTime = 2.32;
  const io::Table id = mechanics::runInverseDynamicsTrial(*model, q, &loads, s);
  const io::Table ref = io::readSto(test::dataPath("jam-walking/reference/results/inverse-dynamics/walking_inverse_dynamics.sto"));
  ASSERT_EQ(id.rows(), ref.rows());

  // Asserted: every coordinate outside the right knee and patella (pelvis, both hips, lumbar, arms,
  // neck, the left knee and patella, ankles, subtalars, mtps), whose generalized forces do not depend
  // on the right knee's articular contact: its femoral cartilage mesh is missing from the data.
  // Achieved 2.6e-9 – 3.2e-9 (round-off of the reference's 8 significant digits).
  const std::regex rightKnee("^(knee_.*_r|pf_.*_r)_(moment|force)$");
  // The right knee and patella differ by the missing contact (with ligament wraps applied): their
  // RMS differences, asserted to stay within 2 % of what they are, so that a change shows.
  const std::map<std::string, double> rightKneeRms = {
      {"pf_flex_r_moment", 0.97},  {"pf_rot_r_moment", 0.133},  {"pf_tilt_r_moment", 0.943}, {"pf_tx_r_force", 297},
      {"pf_ty_r_force", 155},      {"pf_tz_r_force", 45.1},     {"knee_flex_r_moment", 6.97}, {"knee_add_r_moment", 13.9},
      {"knee_rot_r_moment", 3.14}, {"knee_tx_r_force", 175},    {"knee_ty_r_force", 1530},    {"knee_tz_r_force", 63.9}};
  int checked = 0, kneeChecked = 0;
  double worst = 0;
  for (const auto& d : compare(id, ref)) {
    const bool assertIt = !std::regex_match(d.label, rightKnee);
    std::printf("%-22s RMS diff %10.3g (peak |ref| %8.2f)%s\n", d.label.c_str(), d.rms, d.peak,
                assertIt ? "" : "  [right knee: no femoral cartilage mesh]");
    if (assertIt) {
      EXPECT_LT(d.rms, 1e-8) << d.label;
      worst = std::max(worst, d.rms);
      ++checked;
    } else {
      ASSERT_EQ(rightKneeRms.count(d.label), 1u) << d.label;
      EXPECT_NEAR(d.rms, rightKneeRms.at(d.label), 0.02 * rightKneeRms.at(d.label)) << d.label;
      if (d.label == "knee_flex_r_moment" || d.label == "knee_ty_r_force") MYOKNEE_FIGURE(d.label + "_rms", d.rms);
      ++kneeChecked;
    }
  }
  EXPECT_EQ(kneeChecked, 12);
  MYOKNEE_FIGURE("worst_rms_outside_right_knee", worst);
  EXPECT_EQ(checked, 52 - 12);

  // With the exact bias acceleration (not OpenSim's) the knee_l coupling moves the other columns.
  model::CompileOptions exact = model::CompileOptions::withoutContact();
  exact.customJointBias = model::CustomJointBias::Exact;
  const auto exactModel = model::compile(io::readOsim(test::dataPath("jam-walking/model/lenhart2015.osim")), exact);
  const mechanics::ExternalLoadSet exactLoads(*exactModel, ext);
  double worstExact = 0;
  for (const auto& d : compare(mechanics::runInverseDynamicsTrial(*exactModel, q, &exactLoads, s), ref))
    if (!std::regex_match(d.label, rightKnee)) worstExact = std::max(worstExact, d.rms);
  MYOKNEE_FIGURE("exact_bias_worst_rms_outside_right_knee", worstExact);
  EXPECT_GT(worstExact, 0.05);
}

TEST(InverseDynamicsTrial, P1Lenhart2015WithContactReproducesOpenSim451OnEveryColumn) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  MYOKNEE_REQUIRE_DATA("dm-bouncy/reference-opensim/inverse_dynamics_6Hz/inverse_dynamics_6Hz.sto");
  const auto model = model::compile(io::readOsim(test::dataPath("dm-bouncy/model/P1_lenhart2015.osim")));
  const io::Table q = io::readSto(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot"));
  const io::ExternalLoads ext = io::readExternalLoads(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_grf_Setup.xml"));
  const mechanics::ExternalLoadSet loads(*model, ext);
  for (const auto& [cutoff, file] : std::vector<std::pair<double, std::string>>{
           {6.0, "inverse_dynamics_6Hz/inverse_dynamics_6Hz.sto"}, {-1.0, "inverse_dynamics_raw/inverse_dynamics_raw.sto"}}) {
    mechanics::TrialSettings s;
    s.lowpassCutoff = cutoff;
    const io::Table id = mechanics::runInverseDynamicsTrial(*model, q, &loads, s);
    const io::Table ref = io::readSto(test::dataPath("dm-bouncy/reference-opensim/" + file));
    ASSERT_EQ(id.rows(), ref.rows());
    // Every column: the right knee and patella include ligaments, springs and articular contact.
    const std::regex rightKnee("^(knee_.*_r|pf_.*_r)_(moment|force)$");
    double worstKnee = 0, worstOther = 0;
    int columns = 0;
    for (const auto& d : compare(id, ref)) {
      const bool knee = std::regex_match(d.label, rightKnee);
      std::printf("%-6s %-22s RMS diff %10.3g (peak |ref| %8.2f)\n", cutoff > 0 ? "6 Hz" : "raw", d.label.c_str(), d.rms, d.peak);
      (knee ? worstKnee : worstOther) = std::max(knee ? worstKnee : worstOther, d.rms);
      ++columns;
    }
    const std::string tag = cutoff > 0 ? "6Hz" : "raw";
    MYOKNEE_FIGURE(tag + "_worst_rms_outside_right_knee", worstOther);
    MYOKNEE_FIGURE(tag + "_worst_rms_right_knee", worstKnee);
    EXPECT_EQ(columns, 52);
    EXPECT_LT(worstOther, 1e-8);
    EXPECT_LT(worstKnee, 0.035);
  }
}

TEST(InverseDynamicsTrial, TimeRangeOutsideTheDataIsAnInputError) {
  MYOKNEE_REQUIRE_DATA("jam-walking/model/lenhart2015.osim");
  const auto model = model::compile(io::readOsim(test::dataPath("jam-walking/model/lenhart2015.osim")), model::CompileOptions::withoutContact());
  const io::Table q = io::readSto(test::dataPath("jam-walking/reference/results/comak/walking_values.sto"));
  mechanics::TrialSettings s;
  s.startTime = 5.0;
  s.endTime = 6.0;
  try {
    mechanics::runInverseDynamicsTrial(*model, q, nullptr, s);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("walking_values.sto"), std::string::npos) << e.what();
  }
}

TEST(InverseDynamicsTrial, PsGaitMomentsArePlausible) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const auto model = model::compile(io::readOsim(test::dataPath("ps/models/GC5.osim")));
  const double mass = model->totalMass();
  for (const std::string trial : {"ss1", "ss3"}) {
    const io::Table q = io::readSto(test::dataPath("ps/ik/PS_ngait_og_" + trial + "_kinematics.mot"));
    const io::ExternalLoads ext = io::readExternalLoads(test::dataPath("ps/grf/PS_ngait_og_" + trial + "_External_Forces.xml"));
    const mechanics::ExternalLoadSet loads(*model, ext);
    mechanics::TrialSettings s;
    s.lowpassCutoff = 6;
    const io::Table id = mechanics::runInverseDynamicsTrial(*model, q, &loads, s);
    auto range = [&](const std::string& label) {
      const auto col = id.data.col(id.requireColumn(label));
      return std::make_pair(col.minCoeff() / mass, col.maxCoeff() / mass);
    };
    const auto knee = range("knee_angle_l_moment"), ankle = range("ankle_angle_l_moment"), hip = range("hip_flexion_l_moment");
    std::printf("PS %s (left, instrumented knee): knee moment %.3f..%.3f, ankle %.3f..%.3f, hip flexion %.3f..%.3f N·m/kg\n",
                trial.c_str(), knee.first, knee.second, ankle.first, ankle.second, hip.first, hip.second);
    const std::pair<double, double>* ranges[3] = {&knee, &ankle, &hip};
    const char* names[3] = {"knee", "ankle", "hip_flexion"};
    // Achieved (N·m/kg): ss1 knee −0.491…0.396, ankle −1.571…0.169, hip −0.901…0.901; ss3 knee
    // −1.108…0.152, ankle −1.394…0.720, hip −0.737…0.684: asserted to 0.005 N·m/kg.
    const double expected[2][3][2] = {{{-0.491, 0.396}, {-1.571, 0.169}, {-0.901, 0.901}},
                                      {{-1.108, 0.152}, {-1.394, 0.720}, {-0.737, 0.684}}};
    for (int k = 0; k < 3; ++k) {
      MYOKNEE_FIGURE(trial + "_" + names[k] + "_min", ranges[k]->first);
      MYOKNEE_FIGURE(trial + "_" + names[k] + "_max", ranges[k]->second);
      EXPECT_NEAR(ranges[k]->first, expected[trial == "ss1" ? 0 : 1][k][0], 0.005) << trial << " " << names[k];
      EXPECT_NEAR(ranges[k]->second, expected[trial == "ss1" ? 0 : 1][k][1], 0.005) << trial << " " << names[k];
    }
    // Healthy-range gait: peak knee moments of a few tenths of a N·m/kg, ankle plantarflexion
    // moment of about 1.0–2.0 N·m/kg (sign: OpenSim's, dorsiflexion positive).
    EXPECT_GT(std::max(-knee.first, knee.second), 0.2);
    EXPECT_LT(std::max(-knee.first, knee.second), 1.5);
    EXPECT_GT(-ankle.first, 1.0);
    EXPECT_LT(-ankle.first, 2.0);
  }
}

TEST(InverseDynamicsTrial, ExternalLoadOnAMissingBodyIsAnInputError) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const auto model = model::compile(io::readOsim(test::dataPath("ps/models/GC5.osim")));
  io::ExternalLoads ext = io::readExternalLoads(test::dataPath("ps/grf/PS_ngait_og_ss1_External_Forces.xml"));
  ext.forces[0].appliedToBody = "calcn_x";
  try {
    mechanics::ExternalLoadSet loads(*model, ext);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("External_Forces.xml"), std::string::npos) << m;
    EXPECT_NE(m.find("calcn_x"), std::string::npos) << m;
  }
}
