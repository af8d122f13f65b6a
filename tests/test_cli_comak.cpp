// myoknee comak from the command line: COMAK's settings file and output names, progress and
// exit codes, and the bad inputs that must stop it before anything is written.
#include "cli_runner.h"
#include "shared_data.h"
#include "vtp_reader.h"

#include "myoknee/io/table.h"
#include "myoknee/solve/solve_status.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace fs = std::filesystem;
using namespace myoknee::test;

namespace {

const std::string kD = "dm-bouncy/";

std::vector<std::string> baseArgs(const fs::path& out) {
  return {"comak",
          "--settings", dataPath(kD + "reference-comak/inputs/comak_settings.xml"),
          "--model", dataPath(kD + "model/P1_lenhart2015.osim"),
          "--coordinates", dataPath(kD + "trial/DM_bouncy1_1_IK.mot"),
          "--external-loads", dataPath(kD + "trial/DM_bouncy1_1_grf_Setup.xml"),
          "--reserves", dataPath(kD + "model/lenhart2015_reserve_actuators.xml"),
          "--out", out.string()};
}

}  // namespace

TEST(CliComak, DmBouncyWithComakSettingsWritesComakFilesAndTheJointMechanics) {
  MYOKNEE_REQUIRE_DATA(kD + "reference-comak/inputs/comak_settings.xml");
  const fs::path dir = tempDir("cli-comak");
  const fs::path out = dir / "out";
  std::vector<std::string> args = baseArgs(out);
  args.insert(args.end(), {"--end", "0.05", "--frame-pose", "/bodyset/tibia_proximal_r:/bodyset/femur_distal_r", "--vtp",
                           "--vtp-frame", "/bodyset/tibia_proximal_r"});
  const RunResult r = runCliVector(dir, args);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  // Every settings element is accounted for: the ones that do not apply are named with a reason.
  EXPECT_NE(r.output.find("udot_worse_case_tolerance does not apply"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ipopt_max_iterations"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("frame 6/6 t = 0.050 s: converged"), std::string::npos) << r.output;
  const myoknee::io::Table conv = myoknee::io::readSto((out / "walking_convergence.sto").string());
  ASSERT_EQ(conv.rows(), 6);
  EXPECT_EQ(conv.data.col(conv.requireColumn("converged")).minCoeff(), 1);
  EXPECT_LT(conv.data.col(conv.requireColumn("max_udot_error")).maxCoeff(), 1.0);
  const myoknee::io::Table act = myoknee::io::readSto((out / "walking_activations.sto").string());
  EXPECT_EQ(act.labels.size(), 44u + 16u);  // 44 muscles, 16 reserves on the primary and secondary coordinates
  EXPECT_GE(act.column("/forceset/vasmed_r"), 0);
  const myoknee::io::Table values = myoknee::io::readSto((out / "walking_values.sto").string());
  EXPECT_TRUE(values.inDegrees);
  EXPECT_GE(values.column("pf_flex_r"), 0);
  const myoknee::io::Table contact = myoknee::io::readSto((out / "walking_contact.sto").string(), true);
  EXPECT_GE(contact.column("tf_contact_Med.tibia_cartilage_Med.total.contact_force_y"), 0);
  EXPECT_GT(contact.data.col(contact.requireColumn("tf_contact_Med.tibia_cartilage_Med.total.contact_force_y")).cwiseAbs().maxCoeff(), 200);
  EXPECT_TRUE(fs::exists(out / "walking_ligaments.sto"));
  // The tibia's pose in the femur at the solution, and maps posed in the tibia: its cartilage
  // stays put while the femoral cartilage moves over it.
  const myoknee::io::Table poses = myoknee::io::readSto((out / "walking_frame_poses.sto").string());
  ASSERT_EQ(poses.rows(), 6);
  EXPECT_EQ(poses.labels.front(), "tibia_proximal_r_in_femur_distal_r.tx");
  const std::string pvd = readText(out / "walking_contact.pvd");
  EXPECT_EQ(pvdDataSetCount(pvd), 4u * 6u) << pvd.substr(0, 400);
  auto points = [&](const std::string& mesh, int frame) {
    return decodeVtp(readText(out / "vtp" / ("walking_contact_" + mesh + "_" + std::to_string(frame) + ".vtp"))).arrays.at("Points");
  };
  double tibiaMoves = 0, femurMoves = 0;
  const std::vector<double> t0 = points("tibia_cartilage_Med", 0), t5 = points("tibia_cartilage_Med", 5),
                            f0 = points("femur_cartilage", 0), f5 = points("femur_cartilage", 5);
  for (size_t i = 0; i < t0.size(); ++i) tibiaMoves = std::max(tibiaMoves, std::abs(t5[i] - t0[i]));
  for (size_t i = 0; i < f0.size(); ++i) femurMoves = std::max(femurMoves, std::abs(f5[i] - f0[i]));
  std::printf("maps in the tibia frame over 0.05 s: tibial cartilage moves %.2g m, femoral cartilage %.2g m\n", tibiaMoves, femurMoves);
  EXPECT_LT(tibiaMoves, 1e-7);
  EXPECT_GT(femurMoves, 1e-3);
  // No silent overwrite.
  const RunResult again = runCliVector(dir, args);
  EXPECT_EQ(again.exitCode, 2) << again.output;
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos);
}

TEST(CliComak, ActivationDynamicsWritesExcitationsAndActivationsSeparately) {
  MYOKNEE_REQUIRE_DATA(kD + "reference-comak/inputs/comak_settings.xml");
  const fs::path dir = tempDir("cli-comak-dynamics");
  const fs::path out = dir / "out";
  std::vector<std::string> args = baseArgs(out);
  args.insert(args.end(), {"--end", "0.05", "--activation-dynamics", "--c1", "-0.6", "--c2", "-0.4", "--shape-factor", "-1.5"});
  const RunResult r = runCliVector(dir, args);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("activation dynamics C1 -0.6, C2 -0.4, shape factor -1.5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("frame 6/6 t = 0.050 s: converged"), std::string::npos) << r.output;
  const myoknee::io::Table u = myoknee::io::readSto((out / "walking_excitations.sto").string());
  const myoknee::io::Table a = myoknee::io::readSto((out / "walking_activations.sto").string());
  ASSERT_EQ(u.labels.size(), 44u);  // the muscles only; the reserves' controls are in the activations file
  ASSERT_EQ(a.labels.size(), 44u + 16u);
  ASSERT_EQ(u.rows(), 6);
  // The activations are the filter (C1 −0.6, C2 −0.4: α = 0.24, β1 = −1, β2 = 0.24) and the shape
  // (A = −1.5) over the excitations, from rest at the first frame.
  const double alpha = 0.24, beta1 = -1.0, beta2 = 0.24, A = -1.5;
  double worst = 0, differs = 0;
  for (size_t j = 0; j < u.labels.size(); ++j) {
    const Eigen::Index ca = a.requireColumn(u.labels[j]);
    double n1 = u.data(0, static_cast<Eigen::Index>(j)), n2 = n1;
    for (Eigen::Index f = 0; f < u.rows(); ++f) {
      const double n = f == 0 ? n1 : alpha * u.data(f, static_cast<Eigen::Index>(j)) - beta1 * n1 - beta2 * n2;
      if (f > 0) n2 = n1, n1 = n;
      const double expected = std::expm1(A * n) / std::expm1(A);
      worst = std::max(worst, std::abs(expected - a.data(f, ca)));
      differs = std::max(differs, std::abs(a.data(f, ca) - u.data(f, static_cast<Eigen::Index>(j))));
    }
  }
  std::printf("activations against the filter over the written excitations: worst %.3g (.sto precision); largest |a − u| %.3f\n", worst,
              differs);
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(differs, 0.01);
  // The same from the settings file (myoknee's use_activation_dynamics element), the shape from a flag.
  {
    std::string text = readText(dataPath(kD + "reference-comak/inputs/comak_settings.xml"));
    text.replace(text.find("<max_iterations>"), 0,
                 "<use_activation_dynamics>true</use_activation_dynamics>\n<activation_c1>-0.6</activation_c1>\n"
                 "<activation_c2>-0.4</activation_c2>\n");
    writeText(dir / "settings.xml", text);
    std::vector<std::string> fromFile = baseArgs(dir / "out-settings");
    fromFile[2] = (dir / "settings.xml").string();
    fromFile.insert(fromFile.end(), {"--end", "0.05", "--shape-factor", "-1.5"});
    const RunResult s = runCliVector(dir, fromFile);
    ASSERT_EQ(s.exitCode, 0) << s.output;
    EXPECT_NE(s.output.find("activation dynamics C1 -0.6, C2 -0.4, shape factor -1.5"), std::string::npos) << s.output;
    // The same excitations as with the flags (the headers differ only by the settings file named).
    const auto rows = [](const std::string& t) { return t.substr(t.find("endheader")); };
    EXPECT_EQ(rows(readText(dir / "out-settings" / "walking_excitations.sto")), rows(readText(out / "walking_excitations.sto")));
  }
  // A filter coefficient outside (−1, 1), or filter flags without the option: exit 2, nothing written.
  for (const std::vector<std::string>& extra : {std::vector<std::string>{"--activation-dynamics", "--c1", "1.2"},
                                                std::vector<std::string>{"--c2", "-0.3"}}) {
    std::vector<std::string> bad = baseArgs(dir / "bad");
    bad.insert(bad.end(), extra.begin(), extra.end());
    const RunResult b = runCliVector(dir, bad);
    EXPECT_EQ(b.exitCode, 2) << b.output;
    EXPECT_NE(b.output.find(extra.size() == 3 ? "-1 < C1, C2 < 1" : "need --activation-dynamics"), std::string::npos) << b.output;
    EXPECT_FALSE(fs::exists(dir / "bad"));
  }
}

// JAM's JointMechanicsTool settings drive the joint-mechanics outputs: the seed authors' file with
// its lists edited to two ligaments and one contact pair, and its maps switched on.
TEST(CliComak, JointMechanicsSettingsSelectTheTablesAndTheMaps) {
  MYOKNEE_REQUIRE_DATA(kD + "reference-comak/inputs/joint_mechanics_settings.xml");
  const fs::path dir = tempDir("cli-comak-jm");
  std::string text = readText(dataPath(kD + "reference-comak/inputs/joint_mechanics_settings.xml"));
  const auto set = [&](const std::string& element, const std::string& value) {
    const size_t at = text.find("<" + element + ">"), end = text.find("</" + element + ">");
    ASSERT_NE(at, std::string::npos) << element;
    text.replace(at + element.size() + 2, end - at - element.size() - 2, value);
  };
  set("contacts", "/forceset/tf_contact_Med");
  set("ligaments", "/forceset/MCLd1 /forceset/PT1");
  set("ligament_outputs", "all");
  set("write_vtp_files", "true");
  writeText(dir / "jm.xml", text);
  const fs::path out = dir / "out";
  std::vector<std::string> args = baseArgs(out);
  args.insert(args.end(), {"--end", "0.02", "--joint-mechanics-settings", (dir / "jm.xml").string()});
  const RunResult r = runCliVector(dir, args);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("input_states_file is not read"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("normalize_to_cycle is not applied"), std::string::npos) << r.output;
  const myoknee::io::Table contact = myoknee::io::readSto((out / "walking_contact.sto").string(), true);
  for (const auto& l : contact.labels) EXPECT_EQ(l.rfind("tf_contact_Med.", 0), 0u) << l;
  EXPECT_GT(contact.labels.size(), 50u);
  const myoknee::io::Table ligaments = myoknee::io::readSto((out / "walking_ligaments.sto").string());
  ASSERT_EQ(ligaments.labels.size(), 12u);  // 2 ligaments × 6 outputs
  EXPECT_EQ(ligaments.labels.front(), "MCLd1.force_total");
  // The maps, posed in output_position_frame (/bodyset/tibia_proximal_r): the tibial cartilage stays put.
  const auto points = [&](int frame) {
    return decodeVtp(readText(out / "vtp" / ("walking_contact_tibia_cartilage_Med_" + std::to_string(frame) + ".vtp"))).arrays.at("Points");
  };
  const std::vector<double> p0 = points(0), p2 = points(2);
  double moves = 0;
  for (size_t i = 0; i < p0.size(); ++i) moves = std::max(moves, std::abs(p2[i] - p0[i]));
  EXPECT_LT(moves, 1e-7);
  EXPECT_TRUE(fs::exists(out / "walking_contact.pvd"));

  // Bad settings stop the run before anything is written: an unknown element, a ligament the model lacks.
  std::string unknown = text;
  unknown.replace(unknown.find("<contacts>"), 0, "<contactz>all</contactz>\n");
  writeText(dir / "unknown.xml", unknown);
  std::string noLigament = text;
  noLigament.replace(noLigament.find("/forceset/PT1"), 13, "/forceset/ACLx");
  writeText(dir / "noligament.xml", noLigament);
  for (const auto& [file, pieces] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"unknown.xml", {"unknown.xml", "contactz", "line", "unknown element of JointMechanicsTool"}},
           {"noligament.xml", {"noligament.xml", "ligaments", "ACLx"}}}) {
    std::vector<std::string> bad = baseArgs(dir / "bad");
    bad.insert(bad.end(), {"--end", "0.02", "--joint-mechanics-settings", (dir / file).string()});
    const RunResult b = runCliVector(dir, bad);
    EXPECT_EQ(b.exitCode, 2) << b.output;
    for (const auto& piece : pieces) EXPECT_NE(b.output.find(piece), std::string::npos) << piece << "\n" << b.output;
    EXPECT_FALSE(fs::exists(dir / "bad"));
  }
}

TEST(CliComak, AFrameThatCannotConvergeIsReportedAndTheExitCodeSaysSo) {
  MYOKNEE_REQUIRE_DATA(kD + "model/P1_lenhart2015.osim");
  // No reserves and a primary coordinate no muscle spans (lumbar_ext): the moments cannot be met.
  const fs::path dir = tempDir("cli-comak-fail");
  const fs::path out = dir / "out";
  const RunResult r = runCliVector(dir, {"comak", "--model", dataPath(kD + "model/P1_lenhart2015.osim"), "--coordinates",
                                         dataPath(kD + "trial/DM_bouncy1_1_IK.mot"), "--external-loads",
                                         dataPath(kD + "trial/DM_bouncy1_1_grf_Setup.xml"), "--primary", "hip_flex_r", "knee_flex_r",
                                         "lumbar_ext", "--end", "0.02", "--out", out.string()});
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("QP failed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("did not converge"), std::string::npos) << r.output;
  const myoknee::io::Table conv = myoknee::io::readSto((out / "comak_convergence.sto").string());
  EXPECT_EQ(conv.data.col(conv.requireColumn("converged")).maxCoeff(), 0);
  // 3: QP failed, the code every solver writes for it (solve/solve_status.h).
  EXPECT_EQ(conv.data.col(conv.requireColumn("status")).minCoeff(), static_cast<int>(myoknee::solve::SolveStatus::QPFailed));
}

TEST(CliComak, BadInputsStopBeforeAnythingIsWritten) {
  MYOKNEE_REQUIRE_DATA(kD + "reference-comak/inputs/comak_settings.xml");
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const fs::path dir = tempDir("cli-comak-bad");
  // A settings file with an element COMAK does not have.
  {
    std::string text = readText(dataPath(kD + "reference-comak/inputs/comak_settings.xml"));
    text.replace(text.find("<max_iterations>"), 0, "<max_iterationz>25</max_iterationz>\n");
    writeText(dir / "bad_settings.xml", text);
    std::vector<std::string> args = baseArgs(dir / "out1");
    args[2] = (dir / "bad_settings.xml").string();
    const RunResult r = runCliVector(dir, args);
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("max_iterationz"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("line"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out1"));
  }
  // A model without secondary knee coordinates (GC5: 1-DoF knees).
  {
    const RunResult r = runCliVector(dir, {"comak", "--model", dataPath("ps/models/GC5.osim"), "--coordinates",
                                           dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot"), "--primary", "knee_angle_l", "--out",
                                           (dir / "out2").string()});
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("secondary knee coordinates"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out2"));
  }
  // An EMG map naming a muscle the model does not have.
  {
    writeText(dir / "map.csv", "emg_channel,muscle\nvasmed,vasmed_r\nrf,rectus_femoris_r\n");
    std::vector<std::string> args = baseArgs(dir / "out3");
    args.insert(args.end(), {"--emg", dataPath(kD + "trial/DM_bouncy1_1_emg.sto"), "--map", (dir / "map.csv").string()});
    const RunResult r = runCliVector(dir, args);
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("rectus_femoris_r"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("map.csv"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out3"));
  }
}

namespace {

/// A study of dm-bouncy's bouncy1 (0–0.03 s) with COMAK variants on the seed authors' settings file.
std::string settingsStudy(const std::string& settings, const std::string& variantAttributes = "") {
  return "<Study name=\"comak-settings\" root=\"" + sharedDataDir().string() + "\">\n"
         "  <Variant name=\"comak_jam\" solver=\"comak\" comak_settings=\"" + settings + "\"/>\n" +
         (variantAttributes.empty() ? std::string()
                                    : "  <Variant name=\"comak_jam_step\" solver=\"comak\" comak_settings=\"" + settings + "\" " + variantAttributes + "/>\n") +
         "  <Subject name=\"dm\" model=\"" + kD + "model/P1_lenhart2015.osim\" reserves=\"" + kD + "model/lenhart2015_reserve_actuators.xml\"\n"
         "           body_weight=\"686.5\" knee_joint=\"knee_r\" tibiofemoral_contact=\"tf_contact_Med tf_contact_Lat\">\n"
         "    <Trial name=\"bouncy1\" coordinates=\"" + kD + "trial/DM_bouncy1_1_IK.mot\" external_loads=\"" + kD +
         "trial/DM_bouncy1_1_grf_Setup.xml\" start=\"0\" end=\"0.03\"/>\n"
         "  </Subject>\n</Study>\n";
}

double largestDifference(const myoknee::io::Table& a, const myoknee::io::Table& b) {
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.data.rows(), b.data.rows());
  EXPECT_EQ(a.data.cols(), b.data.cols());
  if (a.data.rows() != b.data.rows() || a.data.cols() != b.data.cols()) return INFINITY;
  return (a.data - b.data).cwiseAbs().maxCoeff();
}

}  // namespace

// A study's COMAK variant with comak_settings runs what `myoknee comak --settings` runs on the same
// trial: the same activations and kinematics, to the last bit (one mapping, the same solver). A
// variant attribute written beside the file wins (step 0.015 s: 3 frames, not the file's 0.01 s: 4),
// and the file's per-trial entries are named in the run's log.
TEST(CliComak, StudyVariantWithComakSettingsGivesWhatComakSettingsGives) {
  MYOKNEE_REQUIRE_DATA(kD + "reference-comak/inputs/comak_settings.xml");
  const fs::path dir = tempDir("cli-comak-study-settings");
  const std::string settings = dataPath(kD + "reference-comak/inputs/comak_settings.xml");
  writeText(dir / "study.xml", settingsStudy(settings, "step=\"0.015\""));
  const RunResult st = runCliVector(dir, {"study", (dir / "study.xml").string(), "--out", (dir / "study").string(), "--jobs", "2"});
  ASSERT_EQ(st.exitCode, 0) << st.output;
  std::vector<std::string> args = baseArgs(dir / "comak");
  args.insert(args.end(), {"--end", "0.03"});
  const RunResult cm = runCliVector(dir, args);
  ASSERT_EQ(cm.exitCode, 0) << cm.output;

  const fs::path run = dir / "study" / "dm" / "bouncy1" / "comak_jam";
  const myoknee::io::Table q = myoknee::io::readSto((run / "solution_kinematics.sto").string());
  const myoknee::io::Table a = myoknee::io::readSto((run / "solution_activations.sto").string());
  const myoknee::io::Table qc = myoknee::io::readSto((dir / "comak" / "walking_values.sto").string());
  const myoknee::io::Table ac = myoknee::io::readSto((dir / "comak" / "walking_activations.sto").string());
  ASSERT_EQ(q.rows(), 4);  // 0, 0.01, 0.02, 0.03 s: the file's time_step
  EXPECT_EQ(q.labels, qc.labels);
  for (size_t c = 0; c < a.labels.size(); ++c) EXPECT_EQ("/forceset/" + a.labels[c], ac.labels.at(c));
  // Measured: 0 (bit-identical; the .sto files hold shortest round-trip decimals).
  EXPECT_EQ(largestDifference(q, qc), 0.0);
  EXPECT_EQ(largestDifference(a, ac), 0.0);
  // The file's per-trial entries and the settings that do not apply are named in the run's log.
  const std::string log = readText(run / "log.txt");
  EXPECT_NE(log.find("model_file, coordinates_file, external_loads_file, start_time, stop_time, results_directory, results_prefix not used"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("force_set_file Bindings/Java/Matlab/examples/JAM/models/GCD/lenhart2015/lenhart2015_reserve_actuators.xml not used "
                     "(the subject's reserves " + dataPath(kD + "model/lenhart2015_reserve_actuators.xml") + ")"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("udot_worse_case_tolerance does not apply"), std::string::npos) << log;

  // The variant that writes step: 0, 0.015, 0.03 s.
  const fs::path stepRun = dir / "study" / "dm" / "bouncy1" / "comak_jam_step";
  EXPECT_EQ(myoknee::io::readSto((stepRun / "solution_kinematics.sto").string()).rows(), 3);
  EXPECT_NE(readText(stepRun / "log.txt").find("variant comak_jam_step replaces its values with step"), std::string::npos);
}
