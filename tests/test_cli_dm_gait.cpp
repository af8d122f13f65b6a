// DM.osim on the DM gait trial ngait_og1, end to end through the tool as a user runs it:
// passive-flexion (secondary knee coordinates as splines of flexion) → COMAK IK with those
// splines → COMAK over the right stance phase → its joint mechanics (contact forces in BW).
#include "cli_runner.h"
#include "figures.h"
#include "shared_data.h"

#include "myoknee/io/function_set.h"
#include "myoknee/io/table.h"
#include "myoknee/model/function.h"
#include "myoknee/units.h"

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
