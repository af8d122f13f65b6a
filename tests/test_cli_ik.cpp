// myoknee ik as COMAK's inverse kinematics: the COMAKInverseKinematicsTool setup of jam-walking
// (secondary knee coordinates coupled to knee flexion through COMAK's own functions) against
// COMAK's IK output, the flags, and bad input.
#include "cli_runner.h"
#include "figures.h"
#include "shared_data.h"

#include "myoknee/io/function_set.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/function.h"
#include "myoknee/model/model.h"
#include "myoknee/units.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

namespace fs = std::filesystem;
using namespace myoknee;
using namespace myoknee::test;

namespace {

const std::string kW = "jam-walking/";
const std::string kRef = kW + "reference/results/comak-inverse-kinematics/";

/// mm per m for translational coordinates, deg per rad otherwise (rotational and coupled ones).
double displayUnit(const model::Coordinate& c) { return c.motionType == model::MotionType::Translational ? 1e3 : kRadToDeg; }

}  // namespace

TEST(CliIk, ComakSetupOnJamWalkingAgainstComakIK) {
  MYOKNEE_REQUIRE_DATA(kW + "reference/inputs/comak_inverse_kinematics_settings.xml");
  MYOKNEE_REQUIRE_DATA(kRef + "overground_17_ik.mot");
  const fs::path dir = tempDir("cli-ik-comak");
  const fs::path out = dir / "overground_17_ik.mot";
  // The setup's model and marker paths point into the upstream repository's layout; the flags
  // give the shared copies. Everything else (tasks, time range, secondary coordinates, their
  // functions and coupled coordinate) comes from the setup.
  const RunResult r = runCli(dir, {"ik", "--setup", dataPath(kW + "reference/inputs/comak_inverse_kinematics_settings.xml"), "--model",
                                   dataPath(kW + "model/lenhart2015.osim"), "--marker-set", dataPath(kW + "model/lenhart2015_markers.xml"),
                                   "--markers", dataPath(kW + "motion/overground_17.trc"), "--out", out.string()});
  std::printf("%s\n", r.output.c_str());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("11 secondary coordinates coupled to knee_flex_r"), std::string::npos);
  EXPECT_NE(r.output.find("perform_secondary_constraint_sim is not applied"), std::string::npos);
  EXPECT_NE(r.output.find("constrained_model_file is not written"), std::string::npos);
  EXPECT_NE(r.output.find("all frames converged"), std::string::npos);

  auto model = model::compile(io::readOsim(dataPath(kW + "model/lenhart2015.osim")), model::CompileOptions::withoutContact());
  const io::Table ours = io::readSto(out.string());
  const io::Table ref = io::readSto(dataPath(kRef + "overground_17_ik.mot"));
  ASSERT_EQ(ours.rows(), ref.rows());
  const Eigen::MatrixXd qo = mechanics::coordinatesFromTable(*model, ours);
  const Eigen::MatrixXd qr = mechanics::coordinatesFromTable(*model, ref);
  const auto functions = io::readFunctionSet(dataPath(kRef + "secondary_coordinate_constraint_functions.xml"));
  const int flex = model->requireCoordinate("knee_flex_r", "test").value;

  auto rms = [&](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, int k) {
    return std::sqrt((a.col(k) - b.col(k)).squaredNorm() / static_cast<double>(a.rows())) * displayUnit(model->coordinates()[k]);
  };
  std::printf("our COMAK IK vs COMAK's overground_17_ik.mot, %ld frames, RMS difference (deg or mm):\n", static_cast<long>(ours.rows()));
  std::map<std::string, double> rmsOf;
  for (int k = 0; k < model->numCoordinates(); ++k) {
    const auto& c = model->coordinates()[k];
    if (c.locked || ref.column(c.name) < 0) continue;
    rmsOf[c.name] = rms(qo, qr, k);
    std::printf("  %-14s %8.3f\n", c.name.c_str(), rmsOf[c.name]);
  }
  // The coupling holds in our output (to the .mot's 8 decimals); COMAK's own output does not
  // follow its functions: its secondary coordinates are those of a free knee (the patella at
  // the model's defaults), so they differ from the splines at its own flexion angles.
  double ourCouplingError = 0;
  std::printf("secondary coordinate − its function of knee_flex_r, RMS (deg or mm): ours / COMAK's output\n");
  for (const io::NamedFunction& fn : functions) {
    const int k = model->requireCoordinate(fn.name.substr(fn.name.rfind('/') + 1), "test").value;
    const model::Function1D f(fn.function);
    double so = 0, sr = 0;
    for (Eigen::Index i = 0; i < qo.rows(); ++i) {
      const double eo = qo(i, k) - f.calc(qo(i, flex)), er = qr(i, k) - f.calc(qr(i, flex));
      ourCouplingError = std::max(ourCouplingError, std::abs(eo) * displayUnit(model->coordinates()[k]));
      so += eo * eo;
      sr += er * er;
    }
    const double n = static_cast<double>(qo.rows());
    const double refOff = std::sqrt(sr / n) * displayUnit(model->coordinates()[k]);
    std::printf("  %-12s %10.2g / %8.3f\n", model->coordinates()[k].name.c_str(), std::sqrt(so / n) * displayUnit(model->coordinates()[k]), refOff);
    MYOKNEE_FIGURE(model->coordinates()[k].name + "_reference_off_function", refOff);
  }
  const io::Table eo = io::readSto((dir / "overground_17_ik_marker_errors.sto").string());
  const io::Table er = io::readSto(dataPath(kRef + "walking_ik_marker_errors.sto"));
  const double meanOurs = 1e3 * eo.data.col(1).mean(), meanRef = 1e3 * er.data.col(1).mean();
  std::printf("largest |coupled coordinate − function| in our output %.2g (deg or mm); marker RMS mean %.2f mm (ours, coupled) vs "
              "%.2f mm (COMAK's output)\n", ourCouplingError, meanOurs, meanRef);

  for (const char* c : {"pelvis_tilt", "hip_flex_r", "hip_add_r", "hip_rot_r", "knee_flex_r", "ankle_flex_r", "knee_add_r", "knee_rot_r",
                        "knee_tx_r", "knee_ty_r", "knee_tz_r", "pf_flex_r", "pf_rot_r", "pf_tilt_r", "pf_tx_r", "pf_ty_r", "pf_tz_r"})
    MYOKNEE_FIGURE(std::string(c) + "_rms", rmsOf.at(c));
  MYOKNEE_FIGURE("marker_rms_mean_mm", meanOurs);
  MYOKNEE_FIGURE("reference_marker_rms_mean_mm", meanRef);
  MYOKNEE_FIGURE("coupling_error", ourCouplingError);

  // The same tasks with the knee free (--tasks reads the setup's IKTaskSet, no couplers): COMAK's
  // output is this problem's solution.
  const fs::path freeOut = dir / "free_ik.mot";
  const RunResult rf = runCli(dir, {"ik", "--tasks", dataPath(kW + "reference/inputs/comak_inverse_kinematics_settings.xml"), "--model",
                                    dataPath(kW + "model/lenhart2015.osim"), "--marker-set", dataPath(kW + "model/lenhart2015_markers.xml"),
                                    "--markers", dataPath(kW + "motion/overground_17.trc"), "--start", "0", "--end", "2.36", "--out",
                                    freeOut.string()});
  ASSERT_EQ(rf.exitCode, 0) << rf.output;
  const Eigen::MatrixXd qf = mechanics::coordinatesFromTable(*model, io::readSto(freeOut.string()));
  ASSERT_EQ(qf.rows(), qr.rows());
  double freeWorstRot = 0, freeWorstTrans = 0;
  std::string freeWorstRotName, freeWorstTransName;
  for (int k = 0; k < model->numCoordinates(); ++k) {
    const auto& c = model->coordinates()[k];
    if (c.locked || ref.column(c.name) < 0) continue;
    const double e = rms(qf, qr, k);
    const bool rot = c.motionType != model::MotionType::Translational;
    if (e > (rot ? freeWorstRot : freeWorstTrans)) (rot ? freeWorstRotName : freeWorstTransName) = c.name;
    (rot ? freeWorstRot : freeWorstTrans) = std::max(rot ? freeWorstRot : freeWorstTrans, e);
  }
  std::printf("free-knee IK vs COMAK's output: worst RMS %.3f deg (%s), %.3f mm (%s)\n", freeWorstRot, freeWorstRotName.c_str(),
              freeWorstTrans, freeWorstTransName.c_str());
  MYOKNEE_FIGURE("free_worst_rotation_rms", freeWorstRot);
  MYOKNEE_FIGURE("free_worst_translation_rms", freeWorstTrans);
  std::map<std::string, double> freeRms;
  for (const char* c : {"knee_flex_r", "hip_flex_r", "ankle_flex_r", "knee_add_r", "knee_rot_r"}) {
    freeRms[c] = rms(qf, qr, model->requireCoordinate(c, "test").value);
    std::printf("  free %s RMS %.4f deg\n", c, freeRms[c]);
    MYOKNEE_FIGURE(std::string("free_") + c + "_rms", freeRms[c]);
  }

  // Margins near what was achieved (see docs/validation.md).
  EXPECT_LT(ourCouplingError, 1e-10);
  EXPECT_NEAR(rmsOf.at("knee_flex_r"), 1.887, 0.01);
  EXPECT_NEAR(rmsOf.at("hip_flex_r"), 1.628, 0.01);
  EXPECT_NEAR(rmsOf.at("ankle_flex_r"), 3.659, 0.01);
  EXPECT_NEAR(rmsOf.at("knee_add_r"), 1.830, 0.01);
  EXPECT_NEAR(rmsOf.at("knee_tx_r"), 16.07, 0.05);
  EXPECT_NEAR(rmsOf.at("pf_flex_r"), 24.20, 0.05);
  EXPECT_NEAR(freeRms.at("knee_flex_r"), 0.124, 0.005);
  EXPECT_NEAR(freeRms.at("hip_flex_r"), 0.077, 0.005);
  EXPECT_NEAR(freeRms.at("ankle_flex_r"), 0.628, 0.01);
  EXPECT_NEAR(freeRms.at("knee_rot_r"), 0.365, 0.01);
  EXPECT_NEAR(freeWorstTrans, 0.668, 0.01);
  EXPECT_NEAR(meanOurs, 13.40, 0.01);
  EXPECT_NEAR(meanRef, 12.73, 0.01);
}

TEST(CliIk, SecondaryFunctionFlagsAndBadSetupsStopBeforeWriting) {
  MYOKNEE_REQUIRE_DATA(kRef + "secondary_coordinate_constraint_functions.xml");
  const fs::path dir = tempDir("cli-ik-bad");
  const fs::path out = dir / "ik.mot";
  const std::string model = dataPath(kW + "model/lenhart2015.osim"), trc = dataPath(kW + "motion/overground_17.trc");
  const std::string fns = dataPath(kRef + "secondary_coordinate_constraint_functions.xml");
  // Functions without the coordinate they follow: the model's 12-DoF knee's flexion (model/knee_side.h),
  // knee_flex_r on lenhart2015; a model without a 12-DoF knee has none to give.
  RunResult r = runCli(dir, {"ik", "--model", model, "--markers", trc, "--secondary-functions", fns, "--end", "0.02", "--out",
                             (dir / "default.mot").string()});
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("11 secondary coordinates coupled to knee_flex_r"), std::string::npos) << r.output;
  if (fs::exists(dataPath("ps/models/GC5.osim"))) {
    r = runCli(dir, {"ik", "--model", dataPath("ps/models/GC5.osim"), "--markers", trc, "--secondary-functions", fns, "--out", out.string()});
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("--secondary-coupled-coordinate"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("no 12-DoF knee"), std::string::npos) << r.output;
  }
  // An independent coordinate the model does not have.
  r = runCli(dir, {"ik", "--model", model, "--markers", trc, "--secondary-functions", fns, "--secondary-coupled-coordinate", "knee_flex_x",
                   "--out", out.string()});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("knee_flex_x"), std::string::npos) << r.output;
  // A COMAK setup with an element nobody knows.
  std::ofstream(dir / "setup.xml") << "<OpenSimDocument><COMAKInverseKinematicsTool>\n<time_range>0 0.1</time_range>\n"
                                      "<secondary_sweep>1</secondary_sweep></COMAKInverseKinematicsTool></OpenSimDocument>\n";
  r = runCli(dir, {"ik", "--setup", (dir / "setup.xml").string(), "--model", model, "--markers", trc, "--out", out.string()});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("secondary_sweep"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("line 3"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(dir / "ik_marker_errors.sto"));
}

// Issue 15.9: GC5's knee_angle_r_beta is declared rotational (an OpenSim 3.x model) but its
// CustomJoint makes it Coupled, so OpenSim 4.5's IK writes it unconverted (0.25 beside a knee
// angle of 14.13°) and its tools read it so. myoknee's ik writes OpenSim 4's rule and says so in
// the header; ps/ik (OpenSim 3.x, beta in degrees) is still read its own way.
TEST(CliIk, Gc5CoupledCoordinatesFollowOpenSim4AndPsIkIsReadAsOpenSim3) {
  MYOKNEE_REQUIRE_DATA("ps/trc/PS_ngait_og_ss1.trc");
  const fs::path dir = tempDir("cli-ik-gc5");
  const std::string model = dataPath("ps/models/GC5.osim");
  const fs::path out = dir / "ss1_ik.mot";
  const RunResult r = runCli(dir, {"ik", "--model", model, "--markers", dataPath("ps/trc/PS_ngait_og_ss1.trc"), "--start", "0", "--end",
                                   "0.05", "--out", out.string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const io::Table q = io::readSto(out.string());
  EXPECT_EQ(q.header.at("coordinateDegreesRule"), "OpenSim4");
  const int knee = q.requireColumn("knee_angle_r"), beta = q.requireColumn("knee_angle_r_beta");
  for (Eigen::Index k = 0; k < q.rows(); ++k) EXPECT_NEAR(q.data(k, beta), q.data(k, knee) * kDegToRad, 1e-9) << "row " << k;
  const auto compiled = model::compile(io::readOsim(model), model::CompileOptions::withoutContact());
  const model::Model& m = *compiled;
  const int c = static_cast<int>(m.findCoordinate("knee_angle_r_beta")->value), ck = static_cast<int>(m.findCoordinate("knee_angle_r")->value);
  EXPECT_EQ(m.coordinates()[c].motionType, model::MotionType::Rotational);
  EXPECT_EQ(m.coordinates()[c].opensim4MotionType, model::MotionType::Coupled);
  // Read back: beta equals the knee angle in radians, from our file as from ps/ik's.
  const Eigen::MatrixXd ours = mechanics::coordinatesFromTable(m, q);
  for (Eigen::Index k = 0; k < ours.rows(); ++k) EXPECT_NEAR(ours(k, c), ours(k, ck), 1e-9);
  const io::Table ps = io::readSto(dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot"));
  EXPECT_NEAR(ps.data(0, ps.requireColumn("knee_angle_r_beta")), 7.58380387, 1e-8);  // degrees, OpenSim 3.x
  const Eigen::MatrixXd theirs = mechanics::coordinatesFromTable(m, ps);
  EXPECT_NEAR(theirs(0, c), 7.58380387 * kDegToRad, 1e-9);
  EXPECT_NEAR(theirs(0, c), theirs(0, ck), 1e-12);
  std::printf("ik ss1 t=0: knee_angle_r %.4f deg, knee_angle_r_beta %.4f (unconverted); ps/ik %.4f deg\n", q.data(0, knee),
              q.data(0, beta), ps.data(0, ps.requireColumn("knee_angle_r_beta")));
}
