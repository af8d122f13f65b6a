// `myoknee couple-knee` as users run it: bad inputs (exit 2, nothing written), and DM's 1-DoF
// model from its own passive flexion run through the 1-DoF solvers on the overground trial
// ngait_og1 (IK, static optimisation and EMG-assisted, each followed by the joint reaction on
// knee_r), with the knee_r reaction scored against DM's in vivo tibial force F_total.
#include "cli_runner.h"
#include "figures.h"
#include "shared_data.h"

#include "myoknee/io/function_set.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/model/data.h"
#include "myoknee/model/function.h"
#include "myoknee/model/model.h"
#include "myoknee/model/realize.h"
#include "myoknee/muscle/path.h"
#include "myoknee/units.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace myoknee;
using namespace myoknee::test;

namespace {

/// A FunctionSet for DM's 11 secondary coordinates (constant at their defaults), optionally
/// without one coordinate or with an extra function.
std::string writeFunctions(const fs::path& dir, const std::string& name, const std::string& leaveOut, const std::string& extra) {
  const model::ModelSpec spec = io::readOsim(dataPath("dm/DM.osim"));
  std::vector<io::NamedFunction> fns;
  for (const auto& c : spec.coordinates) {
    const bool secondary = (c.joint == "knee_r" && c.name != "knee_flex_r") || c.joint == "pf_r";
    if ((secondary && c.name != leaveOut) || c.name == extra) {
      model::FunctionSpec f;
      f.kind = model::FunctionSpec::Kind::SimmSpline;
      f.x = {0, 0.5, 1.0, 1.5};
      f.y = {c.defaultValue, c.defaultValue, c.defaultValue, c.defaultValue};
      fns.push_back({io::coordinatePath(c.joint, c.name), f});
    }
  }
  const std::string path = (dir / name).string();
  io::writeFunctionSet(path, "test", fns);
  return path;
}

/// Linear interpolation of column `c` of `t` at `time`.
double at(const io::Table& t, Eigen::Index c, double time) {
  size_t i = 1;
  while (i + 1 < t.time.size() && t.time[i] < time) ++i;
  const double w = (time - t.time[i - 1]) / (t.time[i] - t.time[i - 1]);
  return (1 - w) * t.data(static_cast<Eigen::Index>(i - 1), c) + w * t.data(static_cast<Eigen::Index>(i), c);
}

/// Peaks of the first and second half of a window, and the RMSE against the reference at the
/// reference's times inside it [BW].
struct ForceScore {
  double first = 0, second = 0, rmse = 0;
  int samples = 0;
};

ForceScore scoreAgainst(const io::Table& estimate, const std::string& column, const io::Table& reference, double bodyWeight) {
  ForceScore s;
  const Eigen::Index c = estimate.requireColumn(column), r = reference.requireColumn("F_total");
  const double t0 = estimate.time.front(), t1 = estimate.time.back(), mid = (t0 + t1) / 2;
  for (size_t i = 0; i < estimate.time.size(); ++i) {
    const double v = estimate.data(static_cast<Eigen::Index>(i), c) / bodyWeight;
    (estimate.time[i] < mid ? s.first : s.second) = std::max(estimate.time[i] < mid ? s.first : s.second, v);
  }
  double sum = 0;
  for (size_t i = 0; i < reference.time.size(); ++i) {
    const double t = reference.time[i];
    if (t < t0 - 1e-9 || t > t1 + 1e-9) continue;
    sum += std::pow((at(estimate, c, t) - reference.data(static_cast<Eigen::Index>(i), r)) / bodyWeight, 2);
    ++s.samples;
  }
  s.rmse = std::sqrt(sum / s.samples);
  return s;
}

/// Peaks of the in vivo force inside [t0, t1], halves as above [BW].
std::pair<double, double> referencePeaks(const io::Table& reference, double t0, double t1, double bodyWeight) {
  const Eigen::Index r = reference.requireColumn("F_total");
  double first = 0, second = 0;
  for (size_t i = 0; i < reference.time.size(); ++i) {
    const double t = reference.time[i], v = reference.data(static_cast<Eigen::Index>(i), r) / bodyWeight;
    if (t < t0 - 1e-9 || t > t1 + 1e-9) continue;
    (t < (t0 + t1) / 2 ? first : second) = std::max(t < (t0 + t1) / 2 ? first : second, v);
  }
  return {first, second};
}

}  // namespace

TEST(CliCoupleKnee, BadInputsExitTwoAndWriteNothing) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const fs::path dir = tempDir("cli-couple-knee-bad");
  const std::string model = dataPath("dm/DM.osim"), out = (dir / "DM_1dof.osim").string();
  const auto expectRefused = [&](std::initializer_list<std::string> args, const std::string& message) {
    const RunResult r = runCli(dir, args);
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out)) << r.output;
  };
  // A functions file without one secondary coordinate.
  expectRefused({"couple-knee", "--model", model, "--functions", writeFunctions(dir, "missing.xml", "pf_tz_r", ""), "--out", out},
                "a function for secondary coordinate 'pf_tz_r' of joint pf_r (named pf_tz_r or /jointset/pf_r/pf_tz_r)");
  // A function of another coordinate: one of the hip, and the flexion itself.
  expectRefused({"couple-knee", "--model", model, "--functions", writeFunctions(dir, "hip.xml", "", "hip_flex_r"), "--out", out},
                "/jointset/hip_r/hip_flex_r: a function of one of the knee's secondary coordinates");
  expectRefused({"couple-knee", "--model", model, "--functions", writeFunctions(dir, "flex.xml", "", "knee_flex_r"), "--out", out},
                "this one names the flexion itself");
  // A model without that knee: a flexion it does not have, a knee without secondary coordinates,
  // a model with no such knee at all (PS's 1-DoF GC5).
  const std::string good = writeFunctions(dir, "good.xml", "", "");
  expectRefused({"couple-knee", "--model", model, "--functions", good, "--out", out, "--flexion", "knee_flex_x"},
                "a coordinate 'knee_flex_x' (the knee flexion to couple to)");
  expectRefused({"couple-knee", "--model", model, "--functions", good, "--out", out, "--flexion", "knee_flex_l"},
                "joint knee_l: a knee with secondary coordinates");
  expectRefused({"couple-knee", "--model", dataPath("ps/models/GC5.osim"), "--functions", good, "--out", out},
                "a knee joint with secondary coordinates");
  // A coordinate to lock that the coupling removes.
  expectRefused({"couple-knee", "--model", model, "--functions", good, "--out", out, "--lock", "knee_add_r"},
                "--lock knee_add_r: a coordinate other than the knee's");
  // Reserves without where to write them.
  expectRefused({"couple-knee", "--model", model, "--functions", good, "--out", out, "--reserves", dataPath("dm/DM_reserve_actuators.xml")},
                "--reserves: needs --reserves-out");
  // An existing output without --overwrite: refused before anything is read, the file unchanged.
  { std::ofstream(out) << "mine"; }
  const RunResult r = runCli(dir, {"couple-knee", "--model", model, "--functions", good, "--out", out});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("output exists; pass --overwrite to replace it"), std::string::npos) << r.output;
  EXPECT_EQ(readText(out), "mine");
  const RunResult w = runCli(dir, {"couple-knee", "--model", model, "--functions", good, "--out", out, "--overwrite"});
  EXPECT_EQ(w.exitCode, 0) << w.output;
  EXPECT_NE(readText(out), "mine");
  // Written into another folder than DM.osim's, it finds every display mesh DM.osim finds (the mesh
  // files are written relative to where the model is, issue 29 item 5).
  const auto missing = [](const myoknee::model::ModelSpec& m) {
    return std::count_if(m.warnings.begin(), m.warnings.end(), [](const std::string& x) { return x.find("not found") != std::string::npos; });
  };
  EXPECT_EQ(missing(myoknee::io::readOsim(out)), missing(myoknee::io::readOsim(model)));
  EXPECT_EQ(readText(out).find("<mesh_file>pelvis.vtp</mesh_file>"), std::string::npos) << "a bare name would not resolve from " << dir;
  fs::remove(out);
}

// DM's 1-DoF model from DM.osim's own passive flexion (0–90°), through IK, static optimisation and
// EMG-assisted on the right stance of ngait_og1 (plate 1 on calcn_r: 2.407–3.129 s), each with the
// joint reaction on knee_r; the knee_r reaction's magnitude scored against the in vivo F_total
// (peaks of the two halves of stance, RMSE at the in vivo samples). The IK on the 1-DoF model is
// the same fit as COMAK IK on the 12-DoF model with the same functions as couplers.
TEST(CliCoupleKnee, DmOneDofSolversOnNgaitOg1Stance) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  MYOKNEE_REQUIRE_DATA("dm/trials/DM_ngait_og1_emg.sto");
  MYOKNEE_REQUIRE_DATA("dm/etibia/DM_ngait_og1_etibia.sto");
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/emg_to_muscle_map.csv");
  const fs::path dir = tempDir("cli-couple-knee-dm");
  const std::string dm = dataPath("dm/DM.osim"), trial = dataPath("dm/trials/DM_ngait_og1");
  const double bodyWeight = 69.98 * 9.80665;  // DM.osim's mass (data README), N

  // 1. Passive flexion of the 12-DoF knee, and the 1-DoF model from it: as it is (for the IK
  //    check), and with DM's left patella locked (pf_l_*: free coordinates that only the L_Patella
  //    marker moves and nothing holds in static optimisation; COMAK prescribes them).
  RunResult r = runCli(dir, {"passive-flexion", "--model", dm, "--out", (dir / "pf").string(), "--start", "0", "--end", "90", "--step", "10",
                             "--prefix", "dm"});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string functions = (dir / "pf" / "dm_secondary_coordinate_functions.xml").string();
  const std::string free = (dir / "DM_1dof_free.osim").string(), model = (dir / "DM_1dof.osim").string();
  const std::string reserves = (dir / "DM_1dof_reserves.xml").string();
  r = runCli(dir, {"couple-knee", "--model", dm, "--functions", functions, "--out", free});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = runCli(dir, {"couple-knee", "--model", dm, "--functions", functions, "--out", model, "--lock", "pf_l_r3", "pf_l_tx", "pf_l_ty",
                   "--reserves", dataPath("dm/DM_reserve_actuators.xml"), "--reserves-out", reserves});
  std::printf("%s\n", r.output.c_str());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("removed: 149 ligaments, 2 articular contacts, 11 springs, 0 actuators; 3 contact meshes"), std::string::npos);
  EXPECT_NE(r.output.find("11 actuators on removed coordinates left out"), std::string::npos);
  r = runCli(dir, {"inspect", model});
  std::printf("%s\n", r.output.substr(0, r.output.find("warnings:")).c_str());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("knee_flex_r_beta = f(knee_flex_r)"), std::string::npos);

  // The extended quadriceps: length minus tendon slack length (the rigid-tendon fibre path) against
  // the 12-DoF model's at the functions' values over 0–90° (the patellar tendon's length change).
  double fibrePathChange = 0;
  {
    const auto m12 = model::compile(io::readOsim(dm), model::CompileOptions::withoutContact());
    const auto m1 = model::compile(io::readOsim(model), model::CompileOptions::withoutContact());
    const auto fns = io::readFunctionSet(functions);
    model::Data d12(*m12), d1(*m1);
    for (double deg = 0; deg <= 90; deg += 5) {
      const double t = deg * kDegToRad;
      d12.q[m12->requireCoordinate("knee_flex_r", "test").value] = t;
      for (const auto& f : fns) d12.q[m12->requireCoordinate(f.name.substr(f.name.rfind('/') + 1), "test").value] = model::Function1D(f.function).calc(t);
      d1.q[m1->requireCoordinate("knee_flex_r", "test").value] = t;
      model::applyCouplers(*m1, d1.q);
      model::calcPositionKinematics(*m12, d12);
      model::calcPositionKinematics(*m1, d1);
      for (const char* name : {"recfem_r", "vasint_r", "vaslat_r", "vasmed_r"})
        for (size_t i = 0; i < m1->muscles().size(); ++i)
          if (m1->muscles()[i].name == name) {
            const auto &a = m1->muscles()[i], &b = m12->muscles()[i];
            muscle::calcPathState(*m1, d1, a.path, false, d1.pathState);
            muscle::calcPathState(*m12, d12, b.path, false, d12.pathState);
            fibrePathChange = std::max(fibrePathChange, std::abs((d1.pathState.length - a.parameters.tendonSlackLength) -
                                                                 (d12.pathState.length - b.parameters.tendonSlackLength)));
          }
    }
  }

  // 2. IK: the 1-DoF model as it is against COMAK IK on the 12-DoF model with the same functions as
  //    couplers (the same fit), then the 1-DoF model with the left patella locked (for the solvers).
  const std::string ikFree = (dir / "og1_ik_free.mot").string(), ik12 = (dir / "og1_ik12.mot").string(), ik = (dir / "og1_ik.mot").string();
  r = runCli(dir, {"ik", "--model", free, "--markers", trial + "_new.trc", "--zero-is-gap", "--start", "2.30", "--end", "3.23", "--out", ikFree});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = runCli(dir, {"ik", "--model", dm, "--markers", trial + "_new.trc", "--zero-is-gap", "--secondary-functions", functions,
                   "--secondary-coupled-coordinate", "/jointset/knee_r/knee_flex_r", "--start", "2.30", "--end", "3.23", "--out", ik12});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = runCli(dir, {"ik", "--model", model, "--markers", trial + "_new.trc", "--zero-is-gap", "--start", "2.30", "--end", "3.23", "--out", ik});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const io::Table q1 = io::readSto(ikFree), q12 = io::readSto(ik12);
  double ikFlexDiff = 0;
  ASSERT_EQ(q1.rows(), q12.rows());
  for (Eigen::Index i = 0; i < q1.rows(); ++i)
    ikFlexDiff = std::max(ikFlexDiff, std::abs(q1.data(i, q1.requireColumn("knee_flex_r")) - q12.data(i, q12.requireColumn("knee_flex_r"))));
  const double markerRms = 1e3 * io::readSto((dir / "og1_ik_marker_errors.sto").string()).data.col(1).mean();

  // 3. Static optimisation and its joint reaction.
  const std::string loads = trial + "_external_loads.xml";
  r = runCli(dir, {"so", "--model", model, "--coordinates", ik, "--external-loads", loads, "--reserves", reserves, "--start", "2.41", "--end",
                   "3.12", "--out", (dir / "so" ).string()});
  std::printf("%s\n", r.output.c_str());
  const io::Table soStatus = io::readSto((dir / "so_StaticOptimization_status.sto").string());
  const int soFrames = static_cast<int>(soStatus.rows());
  const int soOptimal = static_cast<int>((soStatus.data.col(soStatus.requireColumn("status")).array() == 0).count());
  EXPECT_EQ(r.exitCode, soOptimal == soFrames ? 0 : 1) << r.output;
  r = runCli(dir, {"jcf", "--model", model, "--coordinates", ik, "--forces", (dir / "so_StaticOptimization_force.sto").string(),
                   "--external-loads", loads, "--joints", "knee_r", "--out", (dir / "jcf-so").string()});
  std::printf("%s\n", r.output.c_str());
  ASSERT_EQ(r.exitCode, 0) << r.output;

  // 4. EMG-assisted (the EMG starts at 2.408 s; with the 15 ms delay the first frame is 2.425 s)
  //    and its joint reaction.
  r = runCli(dir, {"emg-assisted", "--model", model, "--coordinates", ik, "--emg", trial + "_emg.sto", "--map",
                   dataPath("dm-bouncy/trial/emg_to_muscle_map.csv"), "--external-loads", loads, "--start", "2.425", "--end", "3.12", "--out",
                   (dir / "ea").string()});
  std::printf("%s\n", r.output.c_str());
  const io::Table eaStatus = io::readSto((dir / "ea" / "emg_assisted_status.sto").string());
  const int eaFrames = static_cast<int>(eaStatus.rows());
  const int eaConverged = static_cast<int>((eaStatus.data.col(eaStatus.requireColumn("status")).array() == 0).count());
  EXPECT_EQ(r.exitCode, eaConverged == eaFrames ? 0 : 1) << r.output;
  r = runCli(dir, {"jcf", "--model", model, "--coordinates", ik, "--forces", (dir / "ea" / "emg_assisted_forces.sto").string(),
                   "--external-loads", loads, "--joints", "knee_r", "--out", (dir / "jcf-ea").string()});
  std::printf("%s\n", r.output.c_str());
  ASSERT_EQ(r.exitCode, 0) << r.output;

  // 5. Scores against the in vivo force.
  const io::Table inVivo = io::readSto(dataPath("dm/etibia/DM_ngait_og1_etibia.sto"));
  const io::Table soKnee = io::readSto((dir / "jcf-so" / "knee_contact_forces.sto").string());
  const io::Table eaKnee = io::readSto((dir / "jcf-ea" / "knee_contact_forces.sto").string());
  const ForceScore so = scoreAgainst(soKnee, "knee_r_F_total", inVivo, bodyWeight);
  const ForceScore ea = scoreAgainst(eaKnee, "knee_r_F_total", inVivo, bodyWeight);
  const auto [vivo1, vivo2] = referencePeaks(inVivo, soKnee.time.front(), soKnee.time.back(), bodyWeight);
  std::printf("DM 1-DoF on og1 right stance: quadriceps' fibre path vs 12-DoF over 0-90 deg %.2f mm; IK marker RMS %.2f mm, knee "
              "flexion 1-DoF vs 12-DoF COMAK IK %.3g deg;\n"
              "  SO %d frames, %d optimal: knee_r F_total peaks %.2f / %.2f BW, RMSE %.3f BW (%d in vivo samples)\n"
              "  EMG-assisted %d frames, %d converged: peaks %.2f / %.2f BW, RMSE %.3f BW (%d samples)\n"
              "  in vivo F_total peaks %.2f / %.2f BW\n",
              1e3 * fibrePathChange, markerRms, ikFlexDiff, soFrames, soOptimal, so.first, so.second, so.rmse, so.samples, eaFrames, eaConverged, ea.first,
              ea.second, ea.rmse, ea.samples, vivo1, vivo2);
  MYOKNEE_FIGURE("quadriceps_fibre_path_change_mm", 1e3 * fibrePathChange);
  MYOKNEE_FIGURE("ik_marker_rms_mm", markerRms);
  MYOKNEE_FIGURE("ik_flexion_vs_12dof_deg", ikFlexDiff);
  MYOKNEE_FIGURE("so_frames", soFrames);
  MYOKNEE_FIGURE("so_optimal", soOptimal);
  MYOKNEE_FIGURE("so_first_peak_bw", so.first);
  MYOKNEE_FIGURE("so_second_peak_bw", so.second);
  MYOKNEE_FIGURE("so_rmse_bw", so.rmse);
  MYOKNEE_FIGURE("ea_frames", eaFrames);
  MYOKNEE_FIGURE("ea_converged", eaConverged);
  MYOKNEE_FIGURE("ea_first_peak_bw", ea.first);
  MYOKNEE_FIGURE("ea_second_peak_bw", ea.second);
  MYOKNEE_FIGURE("ea_rmse_bw", ea.rmse);
  MYOKNEE_FIGURE("in_vivo_first_peak_bw", vivo1);
  MYOKNEE_FIGURE("in_vivo_second_peak_bw", vivo2);

  // Near what was achieved (docs/validation.md).
  EXPECT_LT(fibrePathChange * 1e3, 1.7);
  EXPECT_NEAR(markerRms, 18.06, 0.05);
  EXPECT_LT(ikFlexDiff, 1e-4);  // both IKs converge to 1e-10 in the cost, not in the coordinates
  EXPECT_EQ(soFrames, 86);
  EXPECT_EQ(soOptimal, soFrames);
  EXPECT_NEAR(so.first, 2.22, 0.02);
  EXPECT_NEAR(so.second, 1.39, 0.02);
  EXPECT_NEAR(so.rmse, 0.653, 0.01);
  EXPECT_EQ(eaFrames, 84);
  EXPECT_EQ(eaConverged, eaFrames);
  EXPECT_NEAR(ea.first, 3.76, 0.03);
  EXPECT_NEAR(ea.second, 2.91, 0.03);
  EXPECT_NEAR(ea.rmse, 1.140, 0.015);
  EXPECT_NEAR(vivo1, 1.78, 0.005);
  EXPECT_NEAR(vivo2, 2.58, 0.005);
}
