// Short runs of the whole-trial code paths whose full tests are too slow for the sanitizer stage
// (scripts/sanitizers lists those tests and, for each, the short run here that takes its path).
// Each test runs the same route — the library's solvers or the subcommands users run — on a window
// of a few frames and asserts what holds on any window: every frame converged (or reported),
// bounds kept, outputs written and the same on a second run, a resumed or sharded study's tables
// equal to one run's. The figures of docs/validation.md come from the full tests.
#include "cli_runner.h"
#include "shared_data.h"

#include "myoknee/io/emg_map.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/study_file.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/model/model.h"
#include "myoknee/muscle/path_surrogate.h"
#include "myoknee/solve/comak.h"
#include "myoknee/solve/comak_tables.h"
#include "myoknee/solve/qp.h"
#include "myoknee/solve/ipopt_qp.h"
#include "myoknee/study/neural_scores.h"
#include "myoknee/study/subject_calibration.h"
#include "myoknee/study/trial_run.h"

#include <gtest/gtest.h>

#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>
#include <thread>

namespace myoknee {
namespace {

namespace fs = std::filesystem;
using test::dataPath;
using test::readText;
using test::runCliVector;

const std::string kD = "dm-bouncy/";

/// Every file under `a` has a twin under `b` with the same bytes (but the lines holding `skip`,
/// e.g. a header naming the output folder).
void expectSameFiles(const fs::path& a, const fs::path& b) {
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const fs::path twin = b / fs::relative(e.path(), a);
    ASSERT_TRUE(fs::exists(twin)) << twin;
    EXPECT_EQ(readText(e.path()), readText(twin)) << e.path();
    ++files;
  }
  EXPECT_GT(files, 0) << a;
}

int column(const io::Table& t, const std::string& name) { return t.requireColumn(name); }

// COMAK's solver on dm-bouncy, 3 frames (0–0.02 s), four ways: the seed authors' settings (plain),
// EMG-assisted (β = 1), with activation dynamics, and both. Short run of Comak.DmBouncyAgainst…,
// Comak.EmgAssistedOnDmBouncy…, Comak.ActivationDynamicsOnDmBouncy…, Comak.EmgAssistedWithActivationDynamics….
TEST(ShortRun, ComakPlainEmgAssistedAndWithActivationDynamicsOnDmBouncy) {
  MYOKNEE_REQUIRE_DATA(kD + "trial/DM_bouncy1_1_emg.sto");
  model::ModelSpec spec = io::readOsim(dataPath(kD + "model/P1_lenhart2015.osim"));
  io::readActuatorForceSet(dataPath(kD + "model/lenhart2015_reserve_actuators.xml"), spec);
  const auto model = model::compile(spec);
  const io::Table ik = io::readSto(dataPath(kD + "trial/DM_bouncy1_1_IK.mot"));
  const mechanics::ExternalLoadSet loads(*model, io::readExternalLoads(dataPath(kD + "trial/DM_bouncy1_1_grf_Setup.xml")));
  const io::Table emg = study::emgPerMuscle(io::readSto(dataPath(kD + "trial/DM_bouncy1_1_emg.sto")),
                                            io::readEmgMap(dataPath(kD + "trial/emg_to_muscle_map.csv")));
  mechanics::TrialSettings ts;
  ts.times = {0.0, 0.01, 0.02};
  ts.inverseDynamics = ts.musclePaths = false;
  ts.electromechanicalDelay = 0;
  const mechanics::Trial trial = mechanics::prepareTrial(*model, ik, &loads, &emg, ts);
  for (int variant = 0; variant < 4; ++variant) {
    solve::ComakSettings s;
    s.muscleForce = solve::ComakMuscleForce::RigidTendon;
    s.contactEnergyWeight = 1;
    s.emgWeight = variant % 2 ? 1 : 0;
    s.activationDynamics.enabled = variant >= 2;
    const solve::ComakResult r = solve::solveComak(*model, trial, s);
    ASSERT_EQ(r.frames.size(), 3u);
    EXPECT_EQ(r.unconverged(), 0) << "variant " << variant;
    for (const auto& f : r.frames) {
      EXPECT_LT(f.maxPrimaryUdotError, s.udotTolerance);
      EXPECT_LT(f.maxSecondaryUdotError, s.udotTolerance);
    }
    const Eigen::MatrixXd a = r.activation.leftCols(static_cast<Eigen::Index>(r.muscles.size()));
    EXPECT_GE(a.minCoeff(), s.defaultLowerBound - 1e-9);
    EXPECT_LE(a.maxCoeff(), s.defaultUpperBound + 1e-9);
    EXPECT_TRUE(r.q.allFinite());
    if (s.activationDynamics.enabled) EXPECT_EQ(r.excitation.rows(), 3);
    // The output tables COMAK writes.
    EXPECT_EQ(solve::comakConvergenceTable(r).rows(), 3);
    EXPECT_EQ(solve::comakActuatorTable(*model, r, true).rows(), 3);
    EXPECT_EQ(solve::comakValuesTable(*model, r).rows(), 3);
  }
}

// myoknee comak with the seed authors' COMAKTool settings and JointMechanicsTool settings, frame
// poses and pressure maps, then with activation dynamics: 3 frames, each run twice (the same
// files). Short run of CliComak.DmBouncyWithComakSettings…, CliComak.ActivationDynamics…,
// CliComak.JointMechanicsSettings…, CliOutputSets.TwoRunsOfEverySubcommand… (comak).
TEST(ShortRun, CliComakWithItsSettingsMapsAndActivationDynamics) {
  MYOKNEE_REQUIRE_DATA(kD + "reference-comak/inputs/joint_mechanics_settings.xml");
  const fs::path dir = test::tempDir("short-cli-comak");
  const auto args = [&](const fs::path& out, std::vector<std::string> extra) {
    std::vector<std::string> a{"comak", "--settings", dataPath(kD + "reference-comak/inputs/comak_settings.xml"), "--model",
                               dataPath(kD + "model/P1_lenhart2015.osim"), "--coordinates", dataPath(kD + "trial/DM_bouncy1_1_IK.mot"),
                               "--external-loads", dataPath(kD + "trial/DM_bouncy1_1_grf_Setup.xml"), "--reserves",
                               dataPath(kD + "model/lenhart2015_reserve_actuators.xml"), "--end", "0.02", "--out", out.string()};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const std::vector<std::string> maps{"--joint-mechanics-settings", dataPath(kD + "reference-comak/inputs/joint_mechanics_settings.xml"),
                                      "--frame-pose", "/bodyset/tibia_proximal_r:/bodyset/femur_distal_r", "--vtp", "--vtp-frame",
                                      "/bodyset/tibia_proximal_r"};
  for (const char* run : {"a", "b"}) {
    const test::RunResult r = runCliVector(dir, args(dir / run, maps));
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("frame 3/3 t = 0.020 s: converged"), std::string::npos) << r.output;
  }
  expectSameFiles(dir / "a", dir / "b");
  const io::Table conv = io::readSto((dir / "a" / "walking_convergence.sto").string());
  EXPECT_EQ(conv.data.col(column(conv, "converged")).minCoeff(), 1);
  EXPECT_TRUE(fs::exists(dir / "a" / "walking_frame_poses.sto"));
  EXPECT_TRUE(fs::exists(dir / "a" / "walking_contact.pvd"));
  const test::RunResult d = runCliVector(dir, args(dir / "dynamics", {"--activation-dynamics", "--c1", "-0.6", "--c2", "-0.4"}));
  ASSERT_EQ(d.exitCode, 0) << d.output;
  EXPECT_EQ(io::readSto((dir / "dynamics" / "walking_excitations.sto").string()).rows(), 3);
}

// P1_lenhart2015 at the bouncy IK: myoknee contact (7 rows: the speeds need 6), an unknown frame
// refused; inverse dynamics with contact (myoknee id) and without (jam-walking's lenhart2015);
// the path surrogates fitted on a few frames. Short run of CliContact.*, ContactStage.P1Lenhart2015…,
// LigamentsOnModel.*, InverseDynamicsTrial.*, Cli.IdOnJamWalking…, PathSurrogate.*.
TEST(ShortRun, ContactInverseDynamicsAndPathSurrogatesOnLenhart2015) {
  MYOKNEE_REQUIRE_DATA("jam-walking/model/lenhart2015.osim");
  MYOKNEE_REQUIRE_DATA(kD + "model/P1_lenhart2015.osim");
  const fs::path dir = test::tempDir("short-contact-id");
  const std::string p1 = dataPath(kD + "model/P1_lenhart2015.osim");
  io::Table ik = io::readSto(dataPath(kD + "trial/DM_bouncy1_1_IK.mot"));
  ik.time.resize(7);
  ik.data.conservativeResize(7, Eigen::NoChange);
  io::writeSto(ik, (dir / "ik7.mot").string());
  const test::RunResult c = runCliVector(dir, {"contact", "--model", p1, "--coordinates", (dir / "ik7.mot").string(), "--out",
                                               (dir / "contact").string(), "--vtp", "--prefix", "p1", "--frame-pose",
                                               "/bodyset/patella_r:/bodyset/femur_distal_r"});
  ASSERT_EQ(c.exitCode, 0) << c.output;
  const io::Table forces = io::readSto((dir / "contact" / "p1_contact.sto").string(), true);
  EXPECT_EQ(forces.rows(), 7);
  EXPECT_GT(forces.data.col(column(forces, "tf_contact_Med.tibia_cartilage_Med.total.contact_force_y")).cwiseAbs().maxCoeff(), 0);
  EXPECT_TRUE(fs::exists(dir / "contact" / "p1_ligaments.sto"));
  const test::RunResult bad = runCliVector(dir, {"contact", "--model", p1, "--coordinates", (dir / "ik7.mot").string(), "--out",
                                                 (dir / "bad").string(), "--frame-pose", "/bodyset/nothing:/bodyset/femur_distal_r"});
  EXPECT_EQ(bad.exitCode, 2) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad"));
  // Inverse dynamics: P1 with its contact, lenhart2015 (no femoral cartilage mesh) without.
  const test::RunResult id = runCliVector(dir, {"id", "--model", p1, "--coordinates", dataPath(kD + "trial/DM_bouncy1_1_IK.mot"),
                                                "--external-loads", dataPath(kD + "trial/DM_bouncy1_1_grf_Setup.xml"), "--start", "0.1",
                                                "--end", "0.13", "--exclude", "Muscles", "--out", (dir / "id_p1.sto").string()});
  ASSERT_EQ(id.exitCode, 0) << id.output;
  EXPECT_TRUE(io::readSto((dir / "id_p1.sto").string()).data.allFinite());
  const test::RunResult jam = runCliVector(
      dir, {"id", "--model", dataPath("jam-walking/model/lenhart2015.osim"), "--coordinates",
            dataPath("jam-walking/reference/results/comak/walking_values.sto"), "--external-loads",
            dataPath("jam-walking/motion/overground_17_ext_loads.xml"), "--lowpass", "6", "--start", "1.26", "--end", "1.30", "--exclude",
            "Muscles", "--exclude", "Contacts", "--out", (dir / "id_jam.sto").string()});
  ASSERT_EQ(jam.exitCode, 0) << jam.output;
  EXPECT_TRUE(io::readSto((dir / "id_jam.sto").string()).data.allFinite());
  // Path surrogates of P1's knee muscles from 3 frames.
  const auto model = model::compile(io::readOsim(p1), model::CompileOptions::withoutContact());
  model::Data data(*model);
  const Eigen::MatrixXd Q = mechanics::coordinatesFromTable(*model, ik).topRows(3);
  muscle::PathSurrogateSettings ps;
  ps.maxFrames = 3;
  ps.samplesPerFrame = 6;
  ps.maxDegree = 3;
  const muscle::MusclePathSurrogates s = muscle::fitMusclePathSurrogates(*model, data, Q, ps);
  ASSERT_EQ(s.paths.size(), model->muscles().size());
  EXPECT_GT(s.samples, 0);
  for (const auto& path : s.paths) EXPECT_TRUE(path.coefficients.allFinite());
}

// DM's chain from the command line: passive flexion 0–20° (3 steps) → COMAK IK with its splines
// (3 frames of og1) → COMAK on those frames; jam-walking's COMAK IK setup on 3 frames; P1's
// passive flexion, and the settle alone. Short run of CliDmGait.*, CliPassiveFlexion.DMShortSweep…,
// CliIk.ComakSetupOnJamWalking…, InverseKinematicsReference.JamWalking…, PassiveFlexion.*.
TEST(ShortRun, PassiveFlexionIkAndComakChainsOnDmAndJamWalking) {
  MYOKNEE_REQUIRE_DATA("dm/trials/DM_ngait_og1_new.trc");
  MYOKNEE_REQUIRE_DATA("jam-walking/reference/inputs/comak_inverse_kinematics_settings.xml");
  const fs::path dir = test::tempDir("short-dm-chain");
  const std::string dm = dataPath("dm/DM.osim");
  test::RunResult r = runCliVector(dir, {"passive-flexion", "--model", dm, "--out", (dir / "pf").string(), "--start", "0", "--end", "20",
                                         "--step", "10", "--prefix", "dm"});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const io::Table status = io::readSto((dir / "pf" / "dm_passive_flexion_status.sto").string());
  ASSERT_EQ(status.rows(), 3);
  EXPECT_EQ(status.data.col(column(status, "converged")).sum(), 3.0);
  r = runCliVector(dir, {"ik", "--model", dm, "--markers", dataPath("dm/trials/DM_ngait_og1_new.trc"), "--zero-is-gap",
                         "--secondary-functions", (dir / "pf" / "dm_secondary_coordinate_functions.xml").string(),
                         "--secondary-coupled-coordinate", "/jointset/knee_r/knee_flex_r", "--start", "2.38", "--end", "2.44", "--out",
                         (dir / "og1_ik.mot").string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("all frames converged"), std::string::npos) << r.output;
  r = runCliVector(dir, {"comak", "--model", dm, "--coordinates", (dir / "og1_ik.mot").string(), "--external-loads",
                         dataPath("dm/trials/DM_ngait_og1_external_loads.xml"), "--reserves", dataPath("dm/DM_reserve_actuators.xml"),
                         "--start", "2.41", "--end", "2.42", "--step", "0.01", "--out", (dir / "comak").string(), "--prefix", "og1",
                         "--frame-pose", "/bodyset/tibia_r/tibia_implant:/bodyset/femur_r/femur_implant"});
  EXPECT_TRUE(r.exitCode == 0 || r.exitCode == 1) << r.output;  // 1: a frame not converged, listed in the convergence file
  const io::Table conv = io::readSto((dir / "comak" / "og1_convergence.sto").string());
  EXPECT_EQ(conv.rows(), 2);
  EXPECT_EQ(r.exitCode == 0, conv.data.col(column(conv, "converged")).minCoeff() == 1);
  EXPECT_EQ(io::readSto((dir / "comak" / "og1_frame_poses.sto").string()).rows(), 2);
  // jam-walking's COMAK IK setup (its tasks, secondary functions and coupled coordinate).
  const std::string w = "jam-walking/";
  r = runCliVector(dir, {"ik", "--setup", dataPath(w + "reference/inputs/comak_inverse_kinematics_settings.xml"), "--model",
                         dataPath(w + "model/lenhart2015.osim"), "--marker-set", dataPath(w + "model/lenhart2015_markers.xml"), "--markers",
                         dataPath(w + "motion/overground_17.trc"), "--start", "1.26", "--end", "1.28", "--out", (dir / "jam_ik.mot").string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("11 secondary coordinates coupled to knee_flex_r"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("all frames converged"), std::string::npos) << r.output;
  // P1: passive flexion 0–10° and the settle alone at 30°.
  r = runCliVector(dir, {"passive-flexion", "--model", dataPath(kD + "model/P1_lenhart2015.osim"), "--out", (dir / "pf-p1").string(),
                         "--start", "0", "--end", "10", "--step", "10", "--prefix", "p1"});
  ASSERT_EQ(r.exitCode, 0) << r.output;
}

// Static optimisation, joint reaction and EMG-assisted on P1_lenhart2015 with its reserves (its
// coupled coordinates), 10 frames (score needs 10 samples) and 4; QP against IPOPT on a few random problems. Short run of
// Trial.*OnP1Lenhart2015…, StaticOptimization.PsAgainstOpenSim33, CliSoScore.PsSs1…,
// Cli.JcfTakesMissingMuscles…, EmgAssisted.DmBouncyOnLenhart2015, QP.MatchesIpoptOnRandomFeasibleProblems.
TEST(ShortRun, StaticOptimizationJointReactionAndEmgAssistedOnP1AndQpAgainstIpopt) {
  MYOKNEE_REQUIRE_DATA(kD + "trial/DM_bouncy1_1_emg.sto");
  const fs::path dir = test::tempDir("short-so-p1");
  const std::string p1 = dataPath(kD + "model/P1_lenhart2015.osim"), t = dataPath(kD + "trial/");
  test::RunResult r = runCliVector(dir, {"so", "--model", p1, "--coordinates", t + "DM_bouncy1_1_IK.mot", "--external-loads",
                                         t + "DM_bouncy1_1_grf_Setup.xml", "--reserves", dataPath(kD + "model/lenhart2015_reserve_actuators.xml"),
                                         "--start", "0.2", "--end", "0.29", "--out", (dir / "p1").string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("0 not optimal"), std::string::npos) << r.output;
  r = runCliVector(dir, {"jcf", "--model", p1, "--coordinates", t + "DM_bouncy1_1_IK.mot", "--forces",
                         (dir / "p1_StaticOptimization_force.sto").string(), "--external-loads", t + "DM_bouncy1_1_grf_Setup.xml",
                         "--joints", "knee_r", "--body-weight", "686.5", "--out", (dir / "jcf").string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_TRUE(io::readSto((dir / "jcf" / "JointReaction_ReactionLoads.sto").string()).data.allFinite());
  r = runCliVector(dir, {"score", "--estimate", (dir / "p1_StaticOptimization_activation.sto").string(), "--reference",
                         (dir / "p1_StaticOptimization_activation.sto").string(), "--out", (dir / "self.csv").string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  {
    // A table scored against itself: every row's RMSE (the fifth field) 0 over the 11 samples.
    std::istringstream rows(readText(dir / "self.csv"));
    std::string line;
    std::getline(rows, line);
    int n = 0;
    while (std::getline(rows, line)) {
      std::vector<std::string> f;
      std::stringstream fields(line);
      for (std::string x; std::getline(fields, x, ',');) f.push_back(x);
      ASSERT_GE(f.size(), 5u) << line;
      EXPECT_EQ(f[3], "11") << line;
      EXPECT_EQ(f[4], "0") << line;
      ++n;
    }
    EXPECT_GT(n, 40);
  }
  r = runCliVector(dir, {"emg-assisted", "--model", p1, "--coordinates", t + "DM_bouncy1_1_IK.mot", "--external-loads",
                         t + "DM_bouncy1_1_grf_Setup.xml", "--emg", t + "DM_bouncy1_1_emg.sto", "--map", t + "emg_to_muscle_map.csv",
                         "--start", "0.2", "--end", "0.23", "--out", (dir / "ea").string()});
  ASSERT_TRUE(r.exitCode == 0 || r.exitCode == 1) << r.output;
  EXPECT_EQ(io::readSto((dir / "ea" / "emg_assisted_status.sto").string()).rows(), 4);
  // Our QP against IPOPT on 4 random strictly convex problems with bounds and equalities.
  std::mt19937 rng(3);
  std::normal_distribution<double> N(0, 1);
  for (int k = 0; k < 4; ++k) {
    const int n = 8 + 4 * k, m = 2 + k;
    solve::QPProblem p;
    Eigen::MatrixXd G(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) G(i, j) = N(rng);
    p.H = G.transpose() * G + Eigen::MatrixXd::Identity(n, n);
    p.g = Eigen::VectorXd::NullaryExpr(n, [&] { return N(rng); });
    p.A = Eigen::MatrixXd::NullaryExpr(m, n, [&] { return N(rng); });
    const Eigen::VectorXd x0 = Eigen::VectorXd::NullaryExpr(n, [&] { return 0.3 * N(rng); });
    p.b = p.A * x0;
    p.lower = Eigen::VectorXd::Constant(n, -1);
    p.upper = Eigen::VectorXd::Constant(n, 1);
    solve::QPSolver solver(n, m);
    const solve::QPResult ours = solver.solve(p);
    const solve::QPResult ipopt = solve::solveQPWithIpopt(p, 1e-12);
    ASSERT_EQ(ours.status, solve::QPStatus::Optimal) << k;
    ASSERT_EQ(ipopt.status, solve::QPStatus::Optimal) << k;
    EXPECT_LT((ours.x - ipopt.x).cwiseAbs().maxCoeff(), 1e-6) << k;
  }
}

/// A two-variant ps study (SO and EMG-assisted on the left leg, EMG from the trial's .c3d) of
/// short windows; ss9's window lies outside its coordinates, so its runs fail.
std::string shortPsStudy(bool withFailure) {
  const std::string d = test::sharedDataDir().string();
  const auto trial = [&](const std::string& t, int frame, const std::string& window, bool reference) {
    std::string s = "    <Trial name=\"" + t + "\" coordinates=\"ps/ik/PS_ngait_og_" + t + "_kinematics.mot\" external_loads=\"ps/grf/PS_ngait_og_" +
                    t + "_External_Forces.xml\" grf=\"ps/grf/PS_ngait_og_" + t + "_kinetics.mot\" emg=\"ps/c3d/PS_ngait_og_" + t +
                    ".c3d\" c3d_frame_at_zero=\"" + std::to_string(frame) + "\" " + window;
    if (!reference) return s + "/>\n";
    return s + ">\n      <ContactReference file=\"ps/etibia/PS_ngait_og_" + t + "_etibia.sto\"/>\n    </Trial>\n";
  };
  return "<Study name=\"short\" root=\"" + d + "\">\n"
         "  <Variant name=\"so_1dof\" solver=\"static_optimization\"/>\n"
         "  <Variant name=\"emg_assisted_1dof\" solver=\"emg_assisted\" coordinates=\"hip_flexion_l knee_angle_l ankle_angle_l\"/>\n"
         "  <Subject name=\"ps\" model=\"ps/models/GC5.osim\" emg_map=\"" + std::string(MYOKNEE_SOURCE_DIR) +
         "/examples/ps_emg_map.csv\" body_weight=\"735.75\" knee_joint=\"walker_knee_l\" moment_coordinates=\"hip_flexion_l knee_angle_l "
         "ankle_angle_l\" variants=\"so_1dof emg_assisted_1dof\">\n" +
         trial("ss1", 618, "start=\"0.1\" end=\"0.13\"", true) + trial("ss8", 378, "start=\"0.1\" end=\"0.13\"", false) +
         (withFailure ? trial("ss9", 505, "start=\"5\" end=\"6\"", false) : std::string()) + "  </Subject>\n</Study>\n";
}

// myoknee study: a run, a run killed with SIGKILL after its first committed result and resumed,
// two shards and --merge, all giving the same tables; the report of the folder; a COMAK variant
// with the seed authors' comak_settings (2 frames). Short run of CliStudy.FailedRunIsReported…,
// CliStudy.TwoShards…, CliComak.StudyVariantWithComakSettings…, Report.SyntheticStudy… (the report).
TEST(ShortRun, StudyResumedShardedMergedAndReported) {
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss1_etibia.sto");
  MYOKNEE_REQUIRE_DATA(kD + "reference-comak/inputs/comak_settings.xml");
  const fs::path dir = test::tempDir("short-study");
  test::writeText(dir / "s.xml", shortPsStudy(true));
  const std::string study = (dir / "s.xml").string();
  const test::RunResult a = runCliVector(dir, {"study", study, "--out", (dir / "a").string(), "--jobs", "2"});
  EXPECT_EQ(a.exitCode, 1) << a.output;  // the ss9 runs fail
  const std::string runs = readText(dir / "a" / "runs.csv"), scores = readText(dir / "a" / "scores.csv");
  EXPECT_NE(runs.find("ps,ss9,so_1dof,failed,"), std::string::npos) << runs;
  EXPECT_NE(runs.find("ps,ss1,emg_assisted_1dof,"), std::string::npos) << runs;
  // Killed after its first committed run, then resumed.
  const fs::path b = dir / "b";
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string out = (dir / "b.log").string();
    if (!freopen(out.c_str(), "w", stdout) || !freopen(out.c_str(), "a", stderr)) _exit(126);
    execl(MYOKNEE_CLI, MYOKNEE_CLI, "study", study.c_str(), "--out", b.c_str(), "--jobs", "1", static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  bool exited = false;
  for (int i = 0; i < 30000 && !fs::exists(b / "ps" / "ss1" / "so_1dof" / "run.txt"); ++i) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!exited) {
    ::kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
  }
  const test::RunResult resumed = runCliVector(dir, {"study", study, "--out", b.string(), "--resume", "--jobs", "2"});
  EXPECT_EQ(resumed.exitCode, 1) << resumed.output;
  EXPECT_EQ(readText(b / "scores.csv"), scores);
  EXPECT_EQ(readText(b / "runs.csv"), runs);
  // Two shards into one folder, then --merge.
  const std::string sharded = (dir / "sharded").string();
  const test::RunResult s0 = runCliVector(dir, {"study", study, "--out", sharded, "--shard", "0/2"});
  const test::RunResult s1 = runCliVector(dir, {"study", study, "--out", sharded, "--shard", "1/2"});
  EXPECT_TRUE(s0.exitCode == 0 || s0.exitCode == 1) << s0.output;
  EXPECT_TRUE(s1.exitCode == 0 || s1.exitCode == 1) << s1.output;
  EXPECT_EQ(readText(dir / "sharded" / "scores.csv"), scores);
  fs::remove(dir / "sharded" / "scores.csv");
  const test::RunResult merged = runCliVector(dir, {"study", study, "--out", sharded, "--merge"});
  EXPECT_EQ(merged.exitCode, 1) << merged.output;
  EXPECT_EQ(readText(dir / "sharded" / "scores.csv"), scores);
  // The report of the folder.
  const test::RunResult rep = runCliVector(dir, {"report", (dir / "a").string(), "--out", (dir / "report.html").string()});
  ASSERT_EQ(rep.exitCode, 0) << rep.output;
  EXPECT_NE(readText(dir / "report.html").find("<svg"), std::string::npos);
  // A COMAK variant with comak_settings: dm-bouncy, 2 frames.
  test::writeText(dir / "comak.xml",
                  "<Study name=\"comak-settings\" root=\"" + test::sharedDataDir().string() + "\">\n"
                  "  <Variant name=\"comak_jam\" solver=\"comak\" comak_settings=\"" + dataPath(kD + "reference-comak/inputs/comak_settings.xml") +
                  "\"/>\n  <Subject name=\"dm\" model=\"" + kD + "model/P1_lenhart2015.osim\" reserves=\"" + kD +
                  "model/lenhart2015_reserve_actuators.xml\" body_weight=\"686.5\" knee_joint=\"knee_r\" tibiofemoral_contact=\"tf_contact_Med "
                  "tf_contact_Lat\">\n    <Trial name=\"bouncy1\" coordinates=\"" + kD + "trial/DM_bouncy1_1_IK.mot\" external_loads=\"" + kD +
                  "trial/DM_bouncy1_1_grf_Setup.xml\" start=\"0\" end=\"0.01\"/>\n  </Subject>\n</Study>\n");
  const test::RunResult c = runCliVector(dir, {"study", (dir / "comak.xml").string(), "--out", (dir / "comak").string()});
  ASSERT_EQ(c.exitCode, 0) << c.output;
  EXPECT_EQ(io::readSto((dir / "comak" / "dm" / "bouncy1" / "comak_jam" / "solution_kinematics.sto").string()).rows(), 2);
}

// The calibrations on short windows: ps on ss1 + ss3 (0.1–0.16 s, 300 evaluations; the
// command line, twice: the same folder), then the calibrated EMG-assisted variant; dm-bouncy's
// loop with the 12-DoF knee (0–0.05 s, 2 iterations of 200 evaluations), then the calibrated
// EMG-assisted COMAK. Short run of CliCalibrate.StudySubjectWrites…, SubjectCalibration.PsOnSs1Ss3…,
// SubjectCalibration.DmBouncyLoop….
TEST(ShortRun, CalibrationsOfPsAndTheDmBouncyLoopAndTheirCalibratedRuns) {
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss3_etibia.sto");
  MYOKNEE_REQUIRE_DATA(kD + "trial/DM_bouncy1_1_emg.sto");
  const fs::path dir = test::tempDir("short-calibration");
  std::string text = readText(std::string(MYOKNEE_SOURCE_DIR) + "/examples/study.xml");
  text.replace(text.find("\"./ps_emg_map.csv\""), 18, "\"" + std::string(MYOKNEE_SOURCE_DIR) + "/examples/ps_emg_map.csv\"");
  for (const char* t : {"c3d_frame_at_zero=\"618\"", "c3d_frame_at_zero=\"513\""}) text.replace(text.find(t), std::string(t).size(), std::string(t) + " start=\"0.1\" end=\"0.16\"");
  test::writeText(dir / "study.xml", text);
  for (const char* out : {"a", "b"}) {
    const test::RunResult r = runCliVector(dir, {"calibrate", "--study", (dir / "study.xml").string(), "--root", test::sharedDataDir().string(),
                                                 "--subject", "ps", "--out", (dir / out).string(), "--max-evaluations", "300"});
    ASSERT_EQ(r.exitCode, 0) << r.output;
  }
  EXPECT_EQ(readText(dir / "a" / "calibrated_subject.xml"), readText(dir / "b" / "calibrated_subject.xml"));
  EXPECT_EQ(readText(dir / "a" / "calibrated.osim"), readText(dir / "b" / "calibrated.osim"));
  study::StudySpec spec = io::readStudyFile((dir / "study.xml").string(), test::sharedDataDir().string());
  const io::CeinmsSubject ps = study::readSubjectCalibration((dir / "a").string());
  const study::TrialRunResult cal = study::runTrialVariant(spec.subjects.at(0), spec.subjects.at(0).trials.at(0),
                                                           spec.variant("emg_assisted_1dof_calibrated"), &ps);
  EXPECT_NE(cal.status, "failed") << cal.message;
  EXPECT_EQ(cal.frames, 8);
  // dm-bouncy: the loop on 6 frames (the fewest: a second iteration takes COMAK's solved
  // kinematics as the coordinates, whose quintic splines need 6 rows).
  study::SubjectSpec dm = spec.subjects.at(1);
  dm.trials.at(0).end = 0.05;
  dm.calibrationIterations = 2;
  study::SubjectCalibrationSettings cs;
  cs.maxEvaluations = 200;
  const study::VariantSpec& variant = spec.variant("emg_assisted_comak_12dof_calibrated");
  const study::SubjectCalibration c = study::calibrateSubject(dm, variant, cs);
  EXPECT_GE(c.iterations.size(), 1u);
  EXPECT_LE(c.iterations.size(), 2u);
  for (const auto& it : c.iterations) EXPECT_EQ(it.comakFrames, 6);
  EXPECT_TRUE(std::isfinite(c.result.after.objective));
  study::writeSubjectCalibration(c, dm, (dir / "dm").string());
  const io::CeinmsSubject mtus = study::readSubjectCalibration((dir / "dm").string());
  const study::TrialRunResult run = study::runTrialVariant(dm, dm.trials.at(0), variant, &mtus);
  EXPECT_NE(run.status, "failed") << run.message;
  EXPECT_EQ(run.frames, 6);
}

}  // namespace
}  // namespace myoknee
