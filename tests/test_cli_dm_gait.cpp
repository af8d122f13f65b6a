// DM.osim on the DM gait trial ngait_og1, end to end through the tool as a user runs it:
// passive-flexion (secondary knee coordinates as splines of flexion) → COMAK IK with those
// splines → COMAK over the right stance phase → its joint mechanics (contact forces in BW); and
// the same over the whole right gait cycle (heel strike to heel strike) with the tibia_implant
// pose in the femur_implant frame, per phase.
#include "cli_runner.h"
#include "figures.h"
#include "shared_data.h"

#include "myoknee/io/function_set.h"
#include "myoknee/io/table.h"
#include "myoknee/io/trc.h"
#include "myoknee/model/function.h"
#include "myoknee/units.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;
using namespace myoknee;
using namespace myoknee::test;

namespace {

/// |(x, y, z)| per row of the three columns `<prefix>_x|y|z`.
Eigen::VectorXd magnitude(const io::Table& t, const std::string& prefix) {
  const Eigen::Index x = t.requireColumn(prefix + "_x"), y = t.requireColumn(prefix + "_y"), z = t.requireColumn(prefix + "_z");
  Eigen::VectorXd m(t.rows());
  for (Eigen::Index r = 0; r < t.rows(); ++r) m[r] = std::sqrt(std::pow(t.data(r, x), 2) + std::pow(t.data(r, y), 2) + std::pow(t.data(r, z), 2));
  return m;
}

/// The column label starting with `start` and ending with `end` (exactly one).
std::string findLabel(const io::Table& t, const std::string& start, const std::string& end) {
  std::string found;
  for (const auto& l : t.labels)
    if (l.rfind(start, 0) == 0 && l.size() >= end.size() && l.compare(l.size() - end.size(), end.size(), end) == 0) {
      EXPECT_TRUE(found.empty()) << "two columns " << found << " and " << l;
      found = l;
    }
  EXPECT_FALSE(found.empty()) << start << "…" << end;
  return found;
}

}  // namespace

TEST(CliDmGait, PassiveFlexionComakIkComakOnNgaitOg1Stance) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  MYOKNEE_REQUIRE_DATA("dm/trials/DM_ngait_og1_new.trc");
  const fs::path dir = tempDir("cli-dm-gait");
  const std::string model = dataPath("dm/DM.osim");
  const double bodyWeight = 69.98 * 9.80665;  // DM.osim's total mass (data README), N

  // 1. Passive flexion 0–60° (the trial's right knee stays within 5–30° in stance; the splines
  //    extrapolate linearly below 0°).
  const fs::path pf = dir / "pf";
  RunResult r = runCli(dir, {"passive-flexion", "--model", model, "--out", pf.string(), "--start", "0", "--end", "60", "--step", "10",
                             "--prefix", "dm"});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string functions = (pf / "dm_secondary_coordinate_functions.xml").string();

  // 2. COMAK IK with those splines. The trial writes missing markers as (0, 0, 0): --zero-is-gap.
  //    0.1 s either side of the stance window for COMAK's filter.
  const fs::path ik = dir / "og1_ik.mot";
  r = runCli(dir, {"ik", "--model", model, "--markers", dataPath("dm/trials/DM_ngait_og1_new.trc"), "--zero-is-gap", "--secondary-functions",
                   functions, "--secondary-coupled-coordinate", "/jointset/knee_r/knee_flex_r", "--start", "2.30", "--end", "3.23", "--out",
                   ik.string()});
  std::printf("%s\n", r.output.c_str());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("11 secondary coordinates coupled to /jointset/knee_r/knee_flex_r"), std::string::npos);
  const io::Table q = io::readSto(ik.string());
  const io::Table errors = io::readSto((dir / "og1_ik_marker_errors.sto").string());
  const double markerRms = 1e3 * errors.data.col(1).mean(), markerRmsMax = 1e3 * errors.data.col(1).maxCoeff();
  // The coupling holds in the written motion (8 decimals in the .mot).
  double coupling = 0;
  const Eigen::Index flex = q.requireColumn("knee_flex_r");
  for (const io::NamedFunction& fn : io::readFunctionSet(functions)) {
    const std::string name = fn.name.substr(fn.name.rfind('/') + 1);
    const bool rot = name.find("_t") == std::string::npos || name == "pf_tilt_r";  // knee_t[xyz]_r, pf_t[xyz]_r are translations
    const model::Function1D f(fn.function);
    const Eigen::Index k = q.requireColumn(name);
    for (Eigen::Index i = 0; i < q.rows(); ++i)
      coupling = std::max(coupling, std::abs((rot ? q.data(i, k) * kDegToRad : q.data(i, k)) - f.calc(q.data(i, flex) * kDegToRad)) *
                                        (rot ? kRadToDeg : 1e3));
  }
  const double flexMin = q.data.col(flex).minCoeff(), flexMax = q.data.col(flex).maxCoeff();
  std::printf("IK: %ld frames, marker RMS mean %.2f mm (max %.2f), knee flexion %.1f–%.1f deg, coupling error %.2g deg or mm\n",
              static_cast<long>(q.rows()), markerRms, markerRmsMax, flexMin, flexMax, coupling);

  // 3. COMAK over the right stance (plate 1 on calcn_r: 2.407–3.129 s), every 0.01 s.
  const fs::path out = dir / "comak";
  r = runCli(dir, {"comak", "--model", model, "--coordinates", ik.string(), "--external-loads",
                   dataPath("dm/trials/DM_ngait_og1_external_loads.xml"), "--reserves", dataPath("dm/DM_reserve_actuators.xml"), "--start",
                   "2.41", "--end", "3.12", "--step", "0.01", "--out", out.string(), "--prefix", "og1"});
  std::printf("%s\n", r.output.c_str());
  const io::Table conv = io::readSto((out / "og1_convergence.sto").string());
  const int frames = static_cast<int>(conv.rows());
  const int converged = static_cast<int>(conv.data.col(conv.requireColumn("converged")).sum());
  EXPECT_EQ(r.exitCode, converged == frames ? 0 : 1) << r.output;
  const double meanIterations = conv.data.col(conv.requireColumn("iterations")).mean();
  const double worstUdot = conv.data.col(conv.requireColumn("max_udot_error")).maxCoeff();
  for (Eigen::Index i = 0; i < conv.rows(); ++i)
    if (conv.data(i, conv.requireColumn("converged")) == 0)
      std::printf("  not converged: t = %.3f s, status %g, %g iterations, udot error %.3g\n", conv.time[i],
                  conv.data(i, conv.requireColumn("status")), conv.data(i, conv.requireColumn("iterations")),
                  conv.data(i, conv.requireColumn("max_udot_error")));

  // 4. Joint mechanics: tibiofemoral (total, medial, lateral) and patellofemoral. DM's
  //    tibia_implant frame is turned by about π about y from the tibia (orientation −3.089 0.004
  //    −3.072, body-fixed x-y-z), so its +z points medially: region 5 (+z) is medial, 4 (−z) lateral.
  const io::Table c = io::readSto((out / "og1_contact.sto").string(), true);
  const std::string tf = findLabel(c, "knee_contact.", ".total.contact_force_x");
  const std::string tfMesh = tf.substr(0, tf.size() - std::string("_x").size());
  const std::string pfLabel = findLabel(c, "pf_contact.", ".total.contact_force_x");
  const Eigen::VectorXd tfTotal = magnitude(c, tfMesh) / bodyWeight;
  const std::string regional = tfMesh.substr(0, tfMesh.find(".total.")) + ".regional.contact_force";
  const Eigen::VectorXd medial = magnitude(c, regional + "_5") / bodyWeight, lateral = magnitude(c, regional + "_4") / bodyWeight;
  const Eigen::VectorXd pfTotal = magnitude(c, pfLabel.substr(0, pfLabel.size() - 2)) / bodyWeight;
  // First and second peaks: the largest value in the first and the second half of stance.
  const Eigen::Index half = tfTotal.size() / 2;
  const double first = tfTotal.head(half).maxCoeff(), second = tfTotal.tail(tfTotal.size() - half).maxCoeff();
  std::printf("COMAK on DM og1 stance: %d frames, %d converged, %.2f iterations a frame, worst udot error %.3g; TF peaks %.2f / %.2f BW "
              "(medial %.2f, lateral %.2f BW at most), PF peak %.2f BW\n",
              frames, converged, meanIterations, worstUdot, first, second, medial.maxCoeff(), lateral.maxCoeff(), pfTotal.maxCoeff());
  // Reserves: the largest |generalized force| of any reserve actuator over the stance.
  const io::Table forces = io::readSto((out / "og1_force.sto").string());
  double reserve = 0;
  for (size_t k = 0; k < forces.labels.size(); ++k)
    if (forces.labels[k].find("_reserve") != std::string::npos)
      reserve = std::max(reserve, forces.data.col(static_cast<Eigen::Index>(k)).cwiseAbs().maxCoeff());
  std::printf("largest reserve generalized force %.3g N·m or N\n", reserve);
  MYOKNEE_FIGURE("largest_reserve", reserve);
  MYOKNEE_FIGURE("ik_marker_rms_mean_mm", markerRms);
  MYOKNEE_FIGURE("ik_coupling_error", coupling);
  MYOKNEE_FIGURE("frames", frames);
  MYOKNEE_FIGURE("converged", converged);
  MYOKNEE_FIGURE("mean_iterations", meanIterations);
  MYOKNEE_FIGURE("tf_first_peak_bw", first);
  MYOKNEE_FIGURE("tf_second_peak_bw", second);
  MYOKNEE_FIGURE("tf_medial_peak_bw", medial.maxCoeff());
  MYOKNEE_FIGURE("tf_lateral_peak_bw", lateral.maxCoeff());
  MYOKNEE_FIGURE("pf_peak_bw", pfTotal.maxCoeff());
  MYOKNEE_FIGURE("worst_udot_error", worstUdot);

  // Margins near what was achieved (docs/validation.md).
  EXPECT_NEAR(markerRms, 17.80, 0.05);
  EXPECT_LT(coupling, 1e-10);
  EXPECT_EQ(frames, 72);
  EXPECT_EQ(converged, frames);
  EXPECT_LT(worstUdot, 1.0);  // COMAK's tolerance, the convergence test itself
  EXPECT_NEAR(meanIterations, 2.89, 0.2);
  EXPECT_LT(reserve, 1e-4);
  EXPECT_NEAR(first, 2.480, 0.02);
  EXPECT_NEAR(second, 2.523, 0.02);
  EXPECT_NEAR(medial.maxCoeff(), 1.629, 0.02);
  EXPECT_NEAR(lateral.maxCoeff(), 1.259, 0.02);
  EXPECT_NEAR(pfTotal.maxCoeff(), 1.042, 0.02);
}

// The same chain over the whole gait cycle of the right leg: from the right heel strike on plate 1
// to the next right heel strike (off the plates, found from the R_Heel marker), with the pose of
// /bodyset/tibia_r/tibia_implant in /bodyset/femur_r/femur_implant (translations and body-fixed
// x-y-z angles), and figures per phase (stance: plate 1 loaded; swing: the rest). Every frame's
// convergence is printed; an unconverged one would be listed with its status.
TEST(CliDmGait, TibiaImplantPoseInTheFemurImplantOverTheGaitCycleOfNgaitOg1) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  MYOKNEE_REQUIRE_DATA("dm/trials/DM_ngait_og1_new.trc");
  MYOKNEE_REQUIRE_DATA("dm/trials/DM_ngait_og1_grf.sto");
  const fs::path dir = tempDir("cli-dm-gait-cycle");
  const std::string model = dataPath("dm/DM.osim");
  const double bodyWeight = 69.98 * 9.80665;

  // 0. The cycle. Heel strike and toe off of the right foot: plate 1's vertical force above 20 N.
  const io::Table grf = io::readSto(dataPath("dm/trials/DM_ngait_og1_grf.sto"));
  const Eigen::Index fy = grf.requireColumn("ground_force_1_vy");
  double strike = -1, toeOff = -1;
  for (Eigen::Index i = 1; i < grf.rows(); ++i) {
    if (strike < 0 && grf.data(i, fy) > 20 && grf.data(i - 1, fy) <= 20) strike = grf.time[static_cast<size_t>(i)];
    if (strike > 0 && toeOff < 0 && grf.data(i, fy) <= 20 && grf.data(i - 1, fy) > 20) toeOff = grf.time[static_cast<size_t>(i)];
  }
  ASSERT_GT(strike, 0);
  ASSERT_GT(toeOff, strike);
  //    The next strike: the heel's horizontal speed (central differences of R_Heel) falls back to
  //    its speed at the plate's strike, after the swing (0.2 s past toe off).
  const io::MarkerTable trc = io::readTrc(dataPath("dm/trials/DM_ngait_og1_new.trc"));
  const int heel = trc.marker("R_Heel");
  ASSERT_GE(heel, 0);
  const auto heelSpeed = [&](Eigen::Index i) {
    const Eigen::Vector3d d = trc.position(i + 1, heel) - trc.position(i - 1, heel);
    return std::hypot(d.x(), d.z()) / (trc.time[static_cast<size_t>(i + 1)] - trc.time[static_cast<size_t>(i - 1)]);
  };
  const auto speedAt = [&](double t) {
    Eigen::Index i = 1;
    while (trc.time[static_cast<size_t>(i + 1)] < t) ++i;
    const double w = (t - trc.time[static_cast<size_t>(i)]) / (trc.time[static_cast<size_t>(i + 1)] - trc.time[static_cast<size_t>(i)]);
    return (1 - w) * heelSpeed(i) + w * heelSpeed(i + 1);
  };
  const double strikeSpeed = speedAt(strike);
  double nextStrike = -1;
  for (Eigen::Index i = 1; i + 2 < static_cast<Eigen::Index>(trc.time.size()); ++i) {
    if (trc.time[static_cast<size_t>(i)] < toeOff + 0.2) continue;
    const double s0 = heelSpeed(i), s1 = heelSpeed(i + 1);
    if (s0 > strikeSpeed && s1 <= strikeSpeed) {
      nextStrike = trc.time[static_cast<size_t>(i)] + (s0 - strikeSpeed) / (s0 - s1) * (trc.time[static_cast<size_t>(i + 1)] - trc.time[static_cast<size_t>(i)]);
      break;
    }
  }
  ASSERT_GT(nextStrike, toeOff);
  std::printf("right foot: strike %.4f s, toe off %.4f s (plate 1), next strike %.4f s (R_Heel speed back to %.2f m/s); cycle %.3f s\n",
              strike, toeOff, nextStrike, strikeSpeed, nextStrike - strike);
  // COMAK's frames: every 0.01 s from the first after the strike to the last before the next one.
  const double first = std::ceil(strike * 100 - 1e-9) / 100, last = std::floor(nextStrike * 100 + 1e-9) / 100;

  // 1. Passive flexion 0–90° (swing flexes the knee beyond stance's 5–30°).
  const fs::path pf = dir / "pf";
  RunResult r = runCli(dir, {"passive-flexion", "--model", model, "--out", pf.string(), "--start", "0", "--end", "90", "--step", "10",
                             "--prefix", "dm"});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string functions = (pf / "dm_secondary_coordinate_functions.xml").string();

  // 2. COMAK IK, 0.1 s either side for the filter.
  const fs::path ik = dir / "og1_ik.mot";
  r = runCli(dir, {"ik", "--model", model, "--markers", dataPath("dm/trials/DM_ngait_og1_new.trc"), "--zero-is-gap", "--secondary-functions",
                   functions, "--secondary-coupled-coordinate", "/jointset/knee_r/knee_flex_r", "--start", fmt::format("{:.2f}", first - 0.11),
                   "--end", fmt::format("{:.2f}", last + 0.11), "--out", ik.string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const io::Table q = io::readSto(ik.string());
  const Eigen::Index flex = q.requireColumn("knee_flex_r");

  // 3. COMAK over the cycle with the implant pose.
  const fs::path out = dir / "comak";
  r = runCli(dir, {"comak", "--model", model, "--coordinates", ik.string(), "--external-loads",
                   dataPath("dm/trials/DM_ngait_og1_external_loads.xml"), "--reserves", dataPath("dm/DM_reserve_actuators.xml"), "--start",
                   fmt::format("{:.2f}", first), "--end", fmt::format("{:.2f}", last), "--step", "0.01", "--out", out.string(), "--prefix",
                   "og1", "--frame-pose", "/bodyset/tibia_r/tibia_implant:/bodyset/femur_r/femur_implant"});
  const io::Table conv = io::readSto((out / "og1_convergence.sto").string());
  const io::Table pose = io::readSto((out / "og1_frame_poses.sto").string());
  const io::Table c = io::readSto((out / "og1_contact.sto").string(), true);
  const io::Table values = io::readSto((out / "og1_values.sto").string());
  const io::Table forces = io::readSto((out / "og1_force.sto").string());
  ASSERT_EQ(pose.rows(), conv.rows());
  const std::string tf = findLabel(c, "knee_contact.", ".total.contact_force_x");
  const Eigen::VectorXd tfTotal = magnitude(c, tf.substr(0, tf.size() - 2)) / bodyWeight;
  const int frames = static_cast<int>(conv.rows());
  const int converged = static_cast<int>(conv.data.col(conv.requireColumn("converged")).sum());
  EXPECT_EQ(r.exitCode, converged == frames ? 0 : 1) << r.output;

  // Per frame: convergence, flexion, the pose (mm, deg) and the tibiofemoral force.
  const char* axes[] = {"tx", "ty", "tz", "rx", "ry", "rz"};
  std::vector<Eigen::Index> poseCol;
  for (const char* a : axes) poseCol.push_back(pose.requireColumn(std::string("tibia_implant_in_femur_implant.") + a));
  const Eigen::Index vFlex = values.requireColumn("knee_flex_r");
  std::printf("  t [s]  phase   conv it  ü err   flex°   tx mm   ty mm   tz mm   rx°     ry°     rz°    TF BW\n");
  for (Eigen::Index i = 0; i < conv.rows(); ++i) {
    const bool stance = conv.time[static_cast<size_t>(i)] < toeOff;
    std::printf("  %.2f  %-6s  %d   %2.0f  %6.3f  %6.1f", conv.time[static_cast<size_t>(i)], stance ? "stance" : "swing",
                static_cast<int>(conv.data(i, conv.requireColumn("converged"))), conv.data(i, conv.requireColumn("iterations")),
                conv.data(i, conv.requireColumn("max_udot_error")), values.data(i, vFlex));
    for (int k = 0; k < 6; ++k) std::printf("  %6.2f", pose.data(i, poseCol[static_cast<size_t>(k)]) * (k < 3 ? 1e3 : 1.0));
    std::printf("  %5.2f\n", tfTotal[i]);
  }
  for (Eigen::Index i = 0; i < conv.rows(); ++i)
    if (conv.data(i, conv.requireColumn("converged")) == 0)
      std::printf("  not converged: t = %.2f s, status %g, %g iterations, udot error %.3g (primary %.3g, secondary %.3g)\n",
                  conv.time[static_cast<size_t>(i)], conv.data(i, conv.requireColumn("status")), conv.data(i, conv.requireColumn("iterations")),
                  conv.data(i, conv.requireColumn("max_udot_error")), conv.data(i, conv.requireColumn("max_primary_udot_error")),
                  conv.data(i, conv.requireColumn("max_secondary_udot_error")));

  // Per phase: frames, converged, iterations, worst ü error, flexion range, pose ranges, TF peak;
  // asserted near what was achieved (docs/validation.md): 0.2 iterations, 0.02 BW, 0.1 mm or deg.
  struct Achieved {
    int frames;
    double iterations, tfPeak, flexMin, flexMax, lo[6], hi[6];
  };
  const Achieved stanceAchieved{72, 2.90, 2.523, 3.21, 42.71, {8.27, -40.89, 0.03, -0.40, -0.75, 2.52}, {28.64, -33.20, 0.49, 0.83, 1.83, 41.99}};
  const Achieved swingAchieved{47, 3.87, 1.100, -0.15, 59.87, {5.04, -41.00, -0.10, 0.07, -2.63, -0.93}, {34.73, -26.73, 0.07, 2.06, -0.88, 59.11}};
  std::printf("cycle %.2f–%.2f s: %d frames, %d converged; knee flexion in the IK %.1f–%.1f deg\n", first, last, frames, converged,
              q.data.col(flex).minCoeff(), q.data.col(flex).maxCoeff());
  for (const bool stance : {true, false}) {
    const std::string phase = stance ? "stance" : "swing";
    int n = 0, ok = 0;
    double iterations = 0, worst = 0, tfPeak = 0, flexMin = 1e9, flexMax = -1e9, reserve = 0, rzMinusFlexion = 0;
    std::vector<double> lo(6, 1e9), hi(6, -1e9);
    for (Eigen::Index i = 0; i < conv.rows(); ++i) {
      if ((conv.time[static_cast<size_t>(i)] < toeOff) != stance) continue;
      ++n;
      ok += static_cast<int>(conv.data(i, conv.requireColumn("converged")));
      iterations += conv.data(i, conv.requireColumn("iterations"));
      worst = std::max(worst, conv.data(i, conv.requireColumn("max_udot_error")));
      tfPeak = std::max(tfPeak, tfTotal[i]);
      flexMin = std::min(flexMin, values.data(i, vFlex));
      flexMax = std::max(flexMax, values.data(i, vFlex));
      for (size_t k = 0; k < forces.labels.size(); ++k)
        if (forces.labels[k].find("_reserve") != std::string::npos)
          reserve = std::max(reserve, std::abs(forces.data(i, static_cast<Eigen::Index>(k))));
      rzMinusFlexion = std::max(rzMinusFlexion, std::abs(pose.data(i, poseCol[5]) - values.data(i, vFlex)));
      for (int k = 0; k < 6; ++k) {
        const double v = pose.data(i, poseCol[static_cast<size_t>(k)]) * (k < 3 ? 1e3 : 1.0);
        lo[static_cast<size_t>(k)] = std::min(lo[static_cast<size_t>(k)], v);
        hi[static_cast<size_t>(k)] = std::max(hi[static_cast<size_t>(k)], v);
      }
    }
    std::printf("%s: %d frames, %d converged, %.2f iterations a frame, worst ü error %.3g; flexion %.1f–%.1f deg; TF peak %.2f BW; "
                "largest reserve %.3g N·m or N; |rz − flexion| at most %.2f deg\n",
                phase.c_str(), n, ok, iterations / n, worst, flexMin, flexMax, tfPeak, reserve, rzMinusFlexion);
    MYOKNEE_FIGURE(phase + "_largest_reserve", reserve);
    MYOKNEE_FIGURE(phase + "_rz_minus_flexion_deg", rzMinusFlexion);
    EXPECT_LT(reserve, 1e-4) << phase;                 // 3.8e-6 and 2.0e-6 achieved
    EXPECT_LT(rzMinusFlexion, 0.9) << phase;           // 0.72° and 0.81° achieved
    const Achieved& want = stance ? stanceAchieved : swingAchieved;
    EXPECT_EQ(n, want.frames) << phase;
    EXPECT_EQ(ok, n) << phase;
    EXPECT_LT(worst, 1.0) << phase;
    EXPECT_NEAR(iterations / n, want.iterations, 0.2) << phase;
    EXPECT_NEAR(tfPeak, want.tfPeak, 0.02) << phase;
    EXPECT_NEAR(flexMin, want.flexMin, 0.1) << phase;
    EXPECT_NEAR(flexMax, want.flexMax, 0.1) << phase;
    for (int k = 0; k < 6; ++k) {
      EXPECT_NEAR(lo[static_cast<size_t>(k)], want.lo[k], 0.1) << phase << " " << axes[k];
      EXPECT_NEAR(hi[static_cast<size_t>(k)], want.hi[k], 0.1) << phase << " " << axes[k];
    }
    MYOKNEE_FIGURE(phase + "_frames", n);
    MYOKNEE_FIGURE(phase + "_converged", ok);
    MYOKNEE_FIGURE(phase + "_mean_iterations", iterations / n);
    MYOKNEE_FIGURE(phase + "_worst_udot_error", worst);
    MYOKNEE_FIGURE(phase + "_tf_peak_bw", tfPeak);
    MYOKNEE_FIGURE(phase + "_flexion_min_deg", flexMin);
    MYOKNEE_FIGURE(phase + "_flexion_max_deg", flexMax);
    for (int k = 0; k < 6; ++k) {
      std::printf("  %s %.2f to %.2f %s\n", axes[k], lo[static_cast<size_t>(k)], hi[static_cast<size_t>(k)], k < 3 ? "mm" : "deg");
      MYOKNEE_FIGURE(phase + "_" + axes[k] + "_min", lo[static_cast<size_t>(k)]);
      MYOKNEE_FIGURE(phase + "_" + axes[k] + "_max", hi[static_cast<size_t>(k)]);
    }
  }
  MYOKNEE_FIGURE("strike_s", strike);
  MYOKNEE_FIGURE("toe_off_s", toeOff);
  MYOKNEE_FIGURE("next_strike_s", nextStrike);
  MYOKNEE_FIGURE("frames", frames);
  MYOKNEE_FIGURE("converged", converged);
  EXPECT_NEAR(strike, 2.4067, 1e-3);
  EXPECT_NEAR(toeOff, 3.1258, 1e-3);
  EXPECT_NEAR(nextStrike, 3.594, 5e-3);
  EXPECT_EQ(frames, 119);
  EXPECT_EQ(converged, frames);
}
