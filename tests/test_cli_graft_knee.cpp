// myoknee graft-knee: DM's knee grafted onto DM through the written file reproduces DM; PS's
// 12-DoF left knee from PS's implant (GC5_12dof, as scripts/make_gc5_12dof makes it) loads,
// inspects and flexes passively 0–90° converging at every step; bad inputs exit 2 and write
// nothing.
#include "cli_runner.h"
#include "figures.h"
#include "shared_data.h"

#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/joint_mechanics.h"
#include "myoknee/mechanics/passive_flexion.h"
#include "myoknee/model/insert_compartments.h"
#include "myoknee/model/data.h"
#include "myoknee/model/frame_resolver.h"
#include "myoknee/model/model.h"
#include "myoknee/model/realize.h"
#include "myoknee/muscle/path.h"
#include "myoknee/units.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

namespace fs = std::filesystem;
using namespace myoknee;
using namespace myoknee::test;

namespace {

// "tx ty tz rx ry rz" of a frame of DM in its body, as six arguments.
std::vector<std::string> poseArgs(const model::ModelSpec& spec, const std::string& frame) {
  const model::FrameResolver frames(spec);
  const SimTK::Transform X = frames.resolve(frame, "test").X_BF;
  const SimTK::Vec3 a = X.R().convertRotationToBodyFixedXYZ();
  std::vector<std::string> out;
  for (int i = 0; i < 3; ++i) out.push_back(fmt::format("{:.17g}", X.p()[i]));
  for (int i = 0; i < 3; ++i) out.push_back(fmt::format("{:.17g}", a[i]));
  return out;
}

std::vector<std::string> dmGraftArgs(const model::ModelSpec& dm, const std::string& into, const std::string& out) {
  std::vector<std::string> args{"graft-knee", "--template", dataPath("dm/DM.osim"), "--into", into, "--side", "right",
                                "--femoral-component", dataPath("dm/Geometry/Femoral Component contact.stl"), "--femoral-pose"};
  for (const auto& s : poseArgs(dm, "/bodyset/femur_r/femur_implant")) args.push_back(s);
  args.insert(args.end(), {"--tibial-insert", dataPath("dm/Geometry/Tibial Insert contact.stl"), "--tibial-pose"});
  for (const auto& s : poseArgs(dm, "/bodyset/tibia_r/tibia_implant")) args.push_back(s);
  args.insert(args.end(), {"--out", out});
  return args;
}

// PS's implant on GC5 as scripts/make_gc5_12dof places it (ps/implant/README.md §5, option B:
// both CAD frames at GC5's walker_knee_l joint frames).
std::vector<std::string> gc5GraftArgs(const std::string& out) {
  return {"graft-knee", "--template", dataPath("dm/DM.osim"), "--into", dataPath("ps/models/GC5.osim"), "--side", "left",
          "--femoral-component", dataPath("ps/implant/stl/Femoral_Component.stl"), "--femoral-pose", "-0.005474", "-0.408061", "0.000164",
          "0.013524", "-0.009517", "0.004915", "--tibial-insert", dataPath("ps/implant/stl/Tibial_Insert.stl"), "--tibial-pose",
          "-0.005447", "-0.042512", "-0.000689", "-0.010398", "-0.009408", "0.011102", "--implant-units", "mm", "--out", out};
}

mechanics::PassiveFlexionResult sweep(const model::ModelSpec& spec, double step) {
  const auto model = model::compile(spec);
  model::Data data(*model);
  mechanics::PassiveFlexionOptions o;
  o.end = 90;
  o.step = step;
  return mechanics::runPassiveFlexion(*model, data, o);
}

// Files under a folder (recursive), for "nothing was written".
std::vector<std::string> filesUnder(const fs::path& dir) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(CliGraftKnee, DmOntoDmThroughTheWrittenFileReproducesDm) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const fs::path dir = tempDir("cli-graft-dm");
  const model::ModelSpec dm = io::readOsim(dataPath("dm/DM.osim"));
  const std::string out = (dir / "DM_graft.osim").string();
  const RunResult r = runCliVector(dir, dmGraftArgs(dm, dataPath("dm/DM.osim"), out));
  std::printf("%s\n", r.output.c_str());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "Geometry" / "DM_graft_femur_implant.stl"));
  EXPECT_TRUE(fs::exists(dir / "Geometry" / "DM_graft_tibia_implant.stl"));
  EXPECT_TRUE(fs::exists(dir / "Geometry" / "DM_graft_patella_implant.stl"));
  EXPECT_TRUE(fs::exists(dir / "DM_graft_graft_report.txt"));
  const model::ModelSpec g = io::readOsim(out);
  EXPECT_EQ(g.openSimVersion, 40000);
  for (const auto& m : g.contactMeshes) EXPECT_TRUE(m.meshFound) << m.name << " " << m.meshFile;
  ASSERT_EQ(g.ligaments.size(), dm.ligaments.size());
  double slack = 0;
  for (size_t i = 0; i < dm.ligaments.size(); ++i) {
    EXPECT_EQ(g.ligaments[i].name, dm.ligaments[i].name);
    slack = std::max(slack, std::abs(g.ligaments[i].slackLength - dm.ligaments[i].slackLength));
  }
  EXPECT_LT(MYOKNEE_FIGURE("max_slack_difference_m", slack), 1e-15);
  // Passive flexion of the written model against DM's own.
  const auto a = sweep(dm, 15), b = sweep(g, 15);
  ASSERT_TRUE(a.allConverged());
  ASSERT_TRUE(b.allConverged());
  ASSERT_EQ(a.secondaryValues.cols(), b.secondaryValues.cols());
  const double kin = (a.secondaryValues - b.secondaryValues).cwiseAbs().maxCoeff();
  EXPECT_LT(MYOKNEE_FIGURE("max_secondary_difference", kin), 1e-11);
  // A second run does not overwrite.
  const RunResult again = runCliVector(dir, dmGraftArgs(dm, dataPath("dm/DM.osim"), out));
  EXPECT_EQ(again.exitCode, 2) << again.output;
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos) << again.output;
}

TEST(CliGraftKnee, BadInputsExitTwoAndWriteNothing) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const fs::path dir = tempDir("cli-graft-bad");
  const model::ModelSpec dm = io::readOsim(dataPath("dm/DM.osim"));
  const fs::path outDir = dir / "out";
  const std::string out = (outDir / "bad.osim").string();
  const auto expectRefused = [&](std::vector<std::string> args, const std::vector<std::string>& pieces) {
    const RunResult r = runCliVector(dir, args);
    EXPECT_EQ(r.exitCode, 2) << r.output;
    for (const auto& p : pieces) EXPECT_NE(r.output.find(p), std::string::npos) << p << " not in: " << r.output;
    EXPECT_TRUE(filesUnder(outDir).empty()) << r.output;
  };
  // A missing implant mesh.
  auto args = dmGraftArgs(dm, dataPath("dm/DM.osim"), out);
  *std::find(args.begin(), args.end(), dataPath("dm/Geometry/Tibial Insert contact.stl")) = (dir / "no_insert.stl").string();
  expectRefused(args, {"no_insert.stl", "not found"});
  // A template without a 12-DoF knee.
  args = dmGraftArgs(dm, dataPath("dm/DM.osim"), out);
  args[2] = dataPath("ps/models/GC5.osim");
  expectRefused(args, {"GC5.osim", "12-DoF knee"});
  // A side the target lacks: DM with its left thigh renamed.
  std::string text = readText(dataPath("dm/DM.osim"));
  for (size_t at = text.find("femur_l"); at != std::string::npos; at = text.find("femur_l", at)) text.replace(at, 7, "thigh_l");
  writeText(dir / "DM_no_left_femur.osim", text);
  args = dmGraftArgs(dm, (dir / "DM_no_left_femur.osim").string(), out);
  args[6] = "left";
  expectRefused(args, {"DM_no_left_femur.osim", "femur_l", "left knee"});
  // An implant in mm given as metres.
  args = gc5GraftArgs(out);
  args.erase(args.end() - 4, args.end() - 2);
  expectRefused(args, {"Femoral_Component.stl", "--implant-units mm"});
  // An existing --out is not replaced.
  fs::create_directories(outDir);
  writeText(out, "mine");
  args = dmGraftArgs(dm, dataPath("dm/DM.osim"), out);
  const RunResult r = runCliVector(dir, args);
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("--overwrite"), std::string::npos) << r.output;
  EXPECT_EQ(readText(out), "mine");
  EXPECT_EQ(filesUnder(outDir).size(), 1u);
}

TEST(CliGraftKnee, Gc5TwelveDofFromPsImplantInspectsAndFlexesPassively) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  MYOKNEE_REQUIRE_DATA("ps/implant/stl/Femoral_Component.stl");
  const fs::path dir = tempDir("cli-graft-gc5");
  const std::string out = (dir / "GC5_12dof.osim").string();
  const RunResult r = runCliVector(dir, gc5GraftArgs(out));
  std::printf("%s\n", r.output.c_str());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const model::ModelSpec g = io::readOsim(out);
  EXPECT_EQ(g.openSimVersion, 40000);
  EXPECT_EQ(g.ligaments.size(), 149u);
  EXPECT_EQ(g.contacts.size(), 2u);
  for (const auto& m : g.contactMeshes) EXPECT_TRUE(m.meshFound) << m.meshFile;
  // inspect summarises it.
  const RunResult inspect = runCli(dir, {"inspect", out});
  std::printf("%s\n", inspect.output.c_str());
  EXPECT_EQ(inspect.exitCode, 0) << inspect.output;
  EXPECT_NE(inspect.output.find("knee_flex_l"), std::string::npos);
  EXPECT_NE(inspect.output.find("knee_contact"), std::string::npos);
  // passive-flexion takes the side from the model (its only 12-DoF knee is the left) or --side.
  const RunResult short1 = runCli(dir, {"passive-flexion", "--model", out, "--out", (dir / "pf").string(), "--end", "10", "--step", "5"});
  EXPECT_EQ(short1.exitCode, 0) << short1.output;
  EXPECT_NE(short1.output.find("step 3/3"), std::string::npos) << short1.output;
  EXPECT_TRUE(fs::exists(dir / "pf" / "Rajagopal_no_arms-scaled_x0.6_kneeFiso_passive_flexion_kinematics.sto"));
  const RunResult right = runCli(dir, {"passive-flexion", "--model", out, "--out", (dir / "pf_right").string(), "--side", "right"});
  EXPECT_EQ(right.exitCode, 2) << right.output;
  EXPECT_NE(right.output.find("knee_r or pf_r"), std::string::npos) << right.output;
  EXPECT_FALSE(fs::exists(dir / "pf_right"));
  // Passive flexion of the left knee, 0–90° by 5°: every step converges.
  const auto p = sweep(g, 5);
  int converged = 0;
  for (const auto& s : p.steps) converged += s.report.converged() ? 1 : 0;
  EXPECT_EQ(MYOKNEE_FIGURE("converged_steps", converged), 19);
  const auto model = model::compile(g, model::CompileOptions::withoutContact());
  const auto column = [&](const std::string& name) {
    for (size_t j = 0; j < p.secondary.size(); ++j)
      if (model->coordinate(p.secondary[j]).name == name) return static_cast<Eigen::Index>(j);
    ADD_FAILURE() << name;
    return Eigen::Index(0);
  };
  // At 0, 30, 60, 90°: knee_add, knee_rot, pf_flex, pf_tilt [deg]; knee_tx, ty, tz [mm]; TF, PF
  // contact and summed ligament force [N] (asserted within 0.05° / 0.05 mm / 1 %).
  struct Row {
    int deg;
    double add, rot, pfFlex, pfTilt, tx, ty, tz, tf, pf, ligaments;
  };
  const Row expected[] = {{0, -2.00, -0.13, 10.85, 1.40, -1.81, 6.47, -8.99, 846.7, 24.6, 678.5},
                          {30, -1.93, 0.56, 25.47, 1.22, 2.17, 9.85, -8.92, 391.6, 125.7, 341.6},
                          {60, -2.39, 0.59, 35.45, 13.74, 7.22, 9.75, -9.06, 784.4, 848.6, 806.4},
                          {90, -3.41, -1.10, 54.34, 20.91, 11.54, 5.30, -9.61, 1398.9, 2167.2, 1446.7}};
  // The tibiofemoral force split by the insert's compartments (model/insert_compartments.h) at the
  // passive equilibria: the medial dwell of PS's left insert lies on the tibia's +z side.
  const auto withContact = model::compile(g);
  int insert = -1;
  for (size_t k = 0; k < withContact->contactMeshes().size(); ++k)
    if (withContact->contactMeshes()[k].mesh.name == "tibia_implant") insert = static_cast<int>(k);
  ASSERT_GE(insert, 0);
  const model::InsertCompartments split = model::tibialInsertCompartments(*withContact, insert);
  ASSERT_TRUE(split.found);
  const SimTK::Transform& X_BM = withContact->contactMeshes()[static_cast<size_t>(insert)].X_BM;
  const SimTK::Vec3 medialDwell = X_BM * SimTK::Vec3(split.medialDwell[0], split.medialDwell[1], split.medialDwell[2]);
  const SimTK::Vec3 lateralDwell = X_BM * SimTK::Vec3(split.lateralDwell[0], split.lateralDwell[1], split.lateralDwell[2]);
  EXPECT_GT(medialDwell[2], 0.01);
  EXPECT_LT(lateralDwell[2], -0.01);
  MYOKNEE_FIGURE("dwell_separation_mm", 1e3 * (medialDwell - lateralDwell).norm());
  Eigen::MatrixXd q(static_cast<Eigen::Index>(p.steps.size()), withContact->numCoordinates());
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    for (int c = 0; c < withContact->numCoordinates(); ++c) q(i, c) = withContact->coordinate(model::CoordinateId{c}).defaultValue;
    q(i, p.flexion.value) = p.steps[static_cast<size_t>(i)].flexion;
    for (size_t j = 0; j < p.secondary.size(); ++j) q(i, p.secondary[j].value) = p.secondaryValues(i, static_cast<Eigen::Index>(j));
  }
  std::vector<double> times(static_cast<size_t>(q.rows()));
  for (size_t i = 0; i < times.size(); ++i) times[i] = static_cast<double>(i);
  const auto jm = mechanics::calcJointMechanics(*withContact, times, q, Eigen::MatrixXd::Zero(q.rows(), q.cols()));
  const io::Table tf = mechanics::tibiofemoralContact(jm.contact, {"knee_contact"}, "knee_l");
  // Medial and lateral [N] at 0, 30, 60, 90° (asserted within 1 %), and how far the mesh frame's
  // z half-spaces (regions 5 and 4, medial and lateral of the old rule for a left knee) are off.
  const double expectedSplit[4][2] = {{300.9, 547.5}, {266.1, 126.2}, {447.5, 339.0}, {703.8, 699.2}};
  double worstRegionOff = 0;
  for (int deg : {0, 30, 60, 90}) {
    const Eigen::Index i = deg / 5;
    const double m = MYOKNEE_FIGURE(fmt::format("medial_at_{}", deg), tf.data(i, 1));
    const double l = MYOKNEE_FIGURE(fmt::format("lateral_at_{}", deg), tf.data(i, 2));
    EXPECT_NEAR(m, expectedSplit[deg / 30][0], 0.01 * expectedSplit[deg / 30][0]);
    EXPECT_NEAR(l, expectedSplit[deg / 30][1], 0.01 * expectedSplit[deg / 30][1]);
    EXPECT_NEAR(tf.data(i, 0), p.contactForces.block(i, 0, 1, 3).norm(), 1e-6 * tf.data(i, 0));
    EXPECT_GE(m + l, tf.data(i, 0) * (1 - 1e-12));  // |F_m| + |F_l| ≥ |F_m + F_l|
    const double r5 = p.contactForces.block(i, 9, 1, 3).norm(), r4 = p.contactForces.block(i, 6, 1, 3).norm();
    std::printf("%d deg: medial %.1f lateral %.1f N; regions 5/4 %.1f %.1f N\n", deg, m, l, r5, r4);
    worstRegionOff = std::max({worstRegionOff, std::abs(r5 - m), std::abs(r4 - l)});
  }
  // PS's insert is DM's part, its mesh frame centred on it: the two rules agree there.
  EXPECT_LT(MYOKNEE_FIGURE("worst_region_difference_n", worstRegionOff), 0.05);
  for (const Row& e : expected) {
    const Eigen::Index i = e.deg / 5;
    const auto deg = [&](const char* c) { return MYOKNEE_FIGURE(fmt::format("{}_at_{}_deg", c, e.deg), p.secondaryValues(i, column(c)) * kRadToDeg); };
    const auto mm = [&](const char* c) { return MYOKNEE_FIGURE(fmt::format("{}_at_{}_mm", c, e.deg), p.secondaryValues(i, column(c)) * 1e3); };
    EXPECT_NEAR(deg("knee_add_l"), e.add, 0.05);
    EXPECT_NEAR(deg("knee_rot_l"), e.rot, 0.05);
    EXPECT_NEAR(deg("pf_flex_l"), e.pfFlex, 0.05);
    EXPECT_NEAR(deg("pf_tilt_l"), e.pfTilt, 0.05);
    EXPECT_NEAR(mm("knee_tx_l"), e.tx, 0.05);
    EXPECT_NEAR(mm("knee_ty_l"), e.ty, 0.05);
    EXPECT_NEAR(mm("knee_tz_l"), e.tz, 0.05);
    const double tf = MYOKNEE_FIGURE(fmt::format("tf_force_at_{}", e.deg), p.contactForces.block(i, 0, 1, 3).norm());
    const double pf = MYOKNEE_FIGURE(fmt::format("pf_force_at_{}", e.deg), p.contactForces.block(i, 12, 1, 3).norm());
    const double lig = MYOKNEE_FIGURE(fmt::format("ligament_force_sum_at_{}", e.deg), p.ligamentForces.row(i).sum());
    EXPECT_NEAR(tf, e.tf, 0.01 * e.tf);
    EXPECT_NEAR(pf, e.pf, 0.01 * e.pf + 0.5);
    EXPECT_NEAR(lig, e.ligaments, 0.01 * e.ligaments);
  }
}

// Issue 26 item 3: the left knee through passive flexion, COMAK IK and COMAK with the side taken
// from the model (no --side, no --secondary-coupled-coordinate, COMAK's secondary coordinates by
// default): GC5_12dof on PS ss1's early stance, every frame converging.
TEST(CliGraftKnee, Gc5TwelveDofLeftKneeThroughComakIkAndComak) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  MYOKNEE_REQUIRE_DATA("ps/implant/stl/Femoral_Component.stl");
  MYOKNEE_REQUIRE_DATA("ps/trc/PS_ngait_og_ss1.trc");
  const fs::path dir = tempDir("cli-graft-gc5-comak");
  const std::string osim = (dir / "GC5_12dof.osim").string();
  ASSERT_EQ(runCliVector(dir, gc5GraftArgs(osim)).exitCode, 0);
  const RunResult pf = runCli(dir, {"passive-flexion", "--model", osim, "--out", (dir / "pf").string(), "--prefix", "GC5_12dof", "--end", "90",
                                    "--step", "10"});
  ASSERT_EQ(pf.exitCode, 0) << pf.output;
  const std::string functions = (dir / "pf" / "GC5_12dof_secondary_coordinate_functions.xml").string();
  const std::string ik = (dir / "ik" / "ss1_ik.mot").string();
  fs::create_directories(dir / "ik");
  const RunResult ikRun = runCli(dir, {"ik", "--model", osim, "--markers", dataPath("ps/trc/PS_ngait_og_ss1.trc"), "--secondary-functions",
                                       functions, "--start", "0.05", "--end", "0.20", "--out", ik});
  std::printf("%s\n", ikRun.output.c_str());
  ASSERT_EQ(ikRun.exitCode, 0) << ikRun.output;
  EXPECT_NE(ikRun.output.find("coupled to knee_flex_l"), std::string::npos) << ikRun.output;
  const RunResult comak = runCli(
      dir, {"comak", "--model", osim, "--coordinates", ik, "--external-loads", dataPath("ps/grf/PS_ngait_og_ss1_External_Forces.xml"), "--grf",
            dataPath("ps/grf/PS_ngait_og_ss1_kinetics.mot"), "--primary", "hip_flexion_l", "hip_adduction_l", "hip_rotation_l", "knee_flex_l",
            "ankle_angle_l", "--start", "0.10", "--end", "0.14", "--step", "0.01", "--out", (dir / "comak").string()});
  std::printf("%s\n", comak.output.c_str());
  ASSERT_EQ(comak.exitCode, 0) << comak.output;
  const io::Table conv = io::readSto((dir / "comak" / "comak_convergence.sto").string());
  const io::Table values = io::readSto((dir / "comak" / "comak_values.sto").string());
  const io::Table contact = io::readSto((dir / "comak" / "comak_contact.sto").string(), true);  // centres NaN without contact
  ASSERT_EQ(conv.rows(), 5);
  EXPECT_EQ(MYOKNEE_FIGURE("comak_converged", conv.data.col(conv.requireColumn("converged")).sum()), 5);
  EXPECT_NEAR(MYOKNEE_FIGURE("comak_mean_iterations", conv.data.col(conv.requireColumn("iterations")).mean()), 3.8, 0.3);
  // The left knee's 11 secondary coordinates were solved (they moved off the passive-flexion path's values).
  for (const char* c : {"knee_add_l", "knee_tx_l", "pf_flex_l", "pf_tz_l"}) EXPECT_GE(values.column(c), 0) << c;
  EXPECT_LT(values.column("knee_add_r"), 0);
  const io::Table tf = mechanics::tibiofemoralContact(contact, {"knee_contact"}, "knee_l");
  for (Eigen::Index f = 0; f < tf.rows(); ++f) {
    EXPECT_GT(tf.data(f, 1), 0);
    EXPECT_GT(tf.data(f, 2), 0);
  }
  const double bw = 75.0 * 9.80665;
  // Over 0.10–0.14 s (10–14 % of ss1's window; in vivo about 2.0 BW total, 1.1 medial, 1.0 lateral there).
  EXPECT_NEAR(MYOKNEE_FIGURE("tf_total_peak_bw", tf.data.col(0).maxCoeff() / bw), 2.513, 0.02);
  EXPECT_NEAR(MYOKNEE_FIGURE("tf_medial_peak_bw", tf.data.col(1).maxCoeff() / bw), 1.710, 0.02);
  EXPECT_NEAR(MYOKNEE_FIGURE("tf_lateral_peak_bw", tf.data.col(2).maxCoeff() / bw), 0.806, 0.02);
}
