// The study runner: one trial × variant against `myoknee so` + `jcf`, and the
// batch (parallel, a failed run recorded, SIGKILL + --resume gives the same table).
#include "cli_runner.h"
#include "figures.h"
#include "ps_study.h"
#include "score_rows.h"
#include "shared_data.h"

#include "myoknee/error.h"
#include "myoknee/io/folder_lock.h"
#include "myoknee/io/study_file.h"
#include "myoknee/io/table.h"
#include "myoknee/study/study_runner.h"
#include "myoknee/study/trial_inputs.h"
#include "myoknee/study/trial_run.h"
#include "myoknee/version.h"

#include <gtest/gtest.h>

#include <csignal>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <thread>

namespace myoknee {
namespace {

namespace fs = std::filesystem;
using test::dataPath;
using test::psStudy;
using test::psTrial;
using test::score;

/// `myoknee score`'s whole-window rows of `csv`: estimate column → (RMSE, R²).
std::map<std::string, std::pair<double, double>> wholeScores(const std::string& csv) {
  std::map<std::string, std::pair<double, double>> out;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // estimate,reference,window,samples,rmse,r2,pearson_r2,...
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    if (f.size() >= 6 && f[2] == "all") out[f[0]] = {std::stod(f[4]), std::stod(f[5])};
  }
  return out;
}

// The study's SO 1-DoF contact force equals what the commands give that docs/validation.md tells
// users to run, computed here: `myoknee so`, then `myoknee jcf` on its forces (the knee contact
// forces, frame by frame), then `myoknee score` against eTibia (the RMSE, over the body weight, and R²).
TEST(Study, PsSoContactForceEqualsSoPlusJcf) {
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss3_etibia.sto");
  const fs::path dir = test::tempDir("study-ps-so");
  test::writeText(dir / "s.xml", psStudy(psTrial("ss1", 618, "", true) + psTrial("ss3", 513, "", true), "so_1dof", test::sharedDataDir().string()));
  const study::StudySpec s = io::readStudyFile((dir / "s.xml").string());
  const std::string ps = dataPath("ps");
  for (int t = 0; t < 2; ++t) {
    const auto r = study::runTrialVariant(s.subjects[0], s.subjects[0].trials[t], s.variants[0]);
    EXPECT_EQ(r.status, "ok");
    EXPECT_EQ(r.unconverged, 0);
    const std::string name = s.subjects[0].trials[t].name;

    // The commands, on the trial's files.
    const std::string ik = ps + "/ik/PS_ngait_og_" + name + "_kinematics.mot", ext = ps + "/grf/PS_ngait_og_" + name + "_External_Forces.xml";
    const auto so = test::runCli(dir, {"so", "--model", ps + "/models/GC5.osim", "--coordinates", ik, "--external-loads", ext, "--out",
                                       (dir / name).string()});
    ASSERT_EQ(so.exitCode, 0) << so.output;
    const auto jcf = test::runCli(dir, {"jcf", "--model", ps + "/models/GC5.osim", "--coordinates", ik, "--forces",
                                        (dir / (name + "_StaticOptimization_force.sto")).string(), "--external-loads", ext,
                                        "--body-weight", "735.75", "--out", (dir / (name + "-jcf")).string()});
    ASSERT_EQ(jcf.exitCode, 0) << jcf.output;
    const io::Table cli = io::readSto((dir / (name + "-jcf") / "knee_contact_forces.sto").string());
    const io::Table* study = nullptr;
    for (const auto& [file, table] : r.tables)
      if (file == "knee_contact_forces.sto") study = &table;
    ASSERT_NE(study, nullptr);
    ASSERT_EQ(study->rows(), cli.rows());
    double worstTime = 0, worstForce = 0, peak = 0;
    for (const char* c : {"walker_knee_l_F_total", "walker_knee_l_F_medial", "walker_knee_l_F_lateral"})
      for (Eigen::Index f = 0; f < cli.rows(); ++f) {
        worstTime = std::max(worstTime, std::abs(study->time[static_cast<size_t>(f)] - cli.time[static_cast<size_t>(f)]));
        worstForce = std::max(worstForce, std::abs(study->data(f, study->requireColumn(c)) - cli.data(f, cli.requireColumn(c))));
        peak = std::max(peak, std::abs(cli.data(f, cli.requireColumn(c))));
      }
    std::printf("%s: study vs so + jcf knee contact forces, %ld frames: largest difference %.3g N (peak %.0f N), times %.3g s\n",
                name.c_str(), static_cast<long>(cli.rows()), worstForce, peak, worstTime);
    MYOKNEE_FIGURE(name + "_largest_force_difference_N", worstForce);
    EXPECT_LT(worstTime, 1e-9);
    EXPECT_LE(worstForce, 1e-12 * peak);  // 0 achieved: the .sto keeps every digit

    const std::string csv = (dir / (name + "_scores.csv")).string();
    const auto sc = test::runCli(dir, {"score", "--estimate", (dir / (name + "-jcf") / "knee_contact_forces.sto").string(), "--reference",
                                       ps + "/etibia/PS_ngait_og_" + name + "_etibia.sto", "--columns",
                                       "walker_knee_l_F_total:F_total,walker_knee_l_F_medial:F_medial,walker_knee_l_F_lateral:F_lateral",
                                       "--align", "percent", "--peak-windows", "0-50,50-100", "--out", csv});
    ASSERT_EQ(sc.exitCode, 0) << sc.output;
    const auto cliScores = wholeScores(test::readText(csv));
    const char* items[3] = {"total", "medial", "lateral"};
    for (int k = 0; k < 3; ++k) {
      const double bw = score(r.scores, "contact_force", items[k], "whole", "rmse_bw");
      const double r2 = score(r.scores, "contact_force", items[k], "whole", "r2");
      const std::string column = std::string("walker_knee_l_F_") + items[k];
      ASSERT_EQ(cliScores.count(column), 1u) << column << "\n" << test::readText(csv);
      const double cliBw = cliScores.at(column).first / 735.75, cliR2 = cliScores.at(column).second;  // RMSE in N, per body weight
      std::printf("%s SO 1-DoF %s contact RMSE %.4f BW (so + jcf + score: %.4f), R² %.4f (%.4f); first peak error %.1f N, second %.1f N\n",
                  name.c_str(), items[k], bw, cliBw, r2, cliR2, score(r.scores, "contact_force", items[k], "first_peak", "peak_error"),
                  score(r.scores, "contact_force", items[k], "second_peak", "peak_error"));
      MYOKNEE_FIGURE(name + "_" + items[k] + "_rmse_bw", bw);
      EXPECT_NEAR(bw, cliBw, 1e-5) << name << " " << items[k];  // the CSV's digits
      EXPECT_NEAR(r2, cliR2, 1e-5) << name << " " << items[k];
    }
    MYOKNEE_FIGURE(name + "_knee_angle_l_moment_rmse", score(r.scores, "moment", "knee_angle_l", "whole", "rmse"));
    MYOKNEE_FIGURE(name + "_vasmed_l_excitation_r2", score(r.scores, "excitation", "vasmed_l", "whole", "r2"));
    // The muscles meet the knee moment but for the reserves. share.
    EXPECT_LT(score(r.scores, "moment", "knee_angle_l", "whole", "rmse"), 0.1);  // 0.049 / 0.036 N·m
  }
}

// The seed's muscle model (muscle_model="seed": rigid tendon, Millard FLV, no passive fibre force,
// activation dynamics) in the uncalibrated EMG-assisted 1-DoF variant of examples/study.xml, against
// eTibia (validation.md, "Why uncalibrated EMG-assisted overestimates the knee force"). The seed's
// muscle does not bring the force down: EMG tracking with uncalibrated strengths does the harm.
TEST(Study, PsSeedMuscleModelEmgAssistedAgainstEtibia) {
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss3_etibia.sto");
  const fs::path dir = test::tempDir("study-ps-seed");
  std::string text = psStudy(psTrial("ss1", 618, "", true) + psTrial("ss3", 513, "", true), "emg_assisted_1dof", test::sharedDataDir().string(),
                             "muscle_model=\"seed\"");
  test::writeText(dir / "s.xml", text);
  const study::StudySpec s = io::readStudyFile((dir / "s.xml").string());
  const study::VariantSpec& v = s.variant("emg_assisted_1dof");
  ASSERT_EQ(v.muscleModel, "seed");
  ASSERT_TRUE(v.activationDynamics);
  // total, medial, lateral RMSE [BW] (CEINMS's muscle, the study's variant: 2.861, 1.259, 1.694 / 2.764, 1.209, 1.606).
  const double expected[2][3] = {{3.010, 1.520, 1.581}, {2.764, 1.303, 1.523}};
  for (int t = 0; t < 2; ++t) {
    const auto r = study::runTrialVariant(s.subjects[0], s.subjects[0].trials[t], v);
    EXPECT_EQ(r.status, "ok") << r.message;
    EXPECT_EQ(r.unconverged, 0);
    const std::string name = s.subjects[0].trials[t].name;
    const char* items[3] = {"total", "medial", "lateral"};
    for (int k = 0; k < 3; ++k) {
      const double bw = score(r.scores, "contact_force", items[k], "whole", "rmse_bw");
      std::printf("%s EMG-assisted 1-DoF, seed muscle: %s contact RMSE %.4f BW, peak estimate %.0f N (in vivo %.0f)\n", name.c_str(), items[k], bw,
                  score(r.scores, "contact_force", items[k], "first_peak", "peak_estimate"),
                  score(r.scores, "contact_force", items[k], "first_peak", "peak_reference"));
      MYOKNEE_FIGURE(name + "_" + items[k] + "_rmse_bw", bw);
      EXPECT_NEAR(bw, expected[t][k], 0.003) << name << " " << items[k];
    }
    // The rigid tendon without passive force meets the moments closely (CEINMS's muscle: knee 4.4 / 4.0 N·m).
    const double knee = score(r.scores, "moment", "knee_angle_l", "whole", "rmse");
    MYOKNEE_FIGURE(name + "_knee_angle_l_moment_rmse", knee);
    EXPECT_LT(knee, 0.3);  // 0.20 / 0.18 N·m
  }
}

pid_t spawnCli(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv{const_cast<char*>(MYOKNEE_CLI)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(MYOKNEE_CLI, argv.data());
    _exit(127);
  }
  return pid;
}

// A short study (SO and EMG-assisted on three ps trials, one of which fails): run through, then
// killed with SIGKILL after its first committed run and resumed; the tables are the same, and the
// failure is one row of runs.csv without stopping the others.
TEST(CliStudy, FailedRunIsReportedAndResumeAfterSigkillGivesTheSameTables) {
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss3_etibia.sto");
  const fs::path dir = test::tempDir("cli-study-resume");
  const std::string window = "start=\"0.1\" end=\"0.4\"";
  // ss9 fails: its window lies outside its coordinates.
  const std::string trials = psTrial("ss1", 618, window, true) + psTrial("ss8", 378, window, false) +
                             psTrial("ss9", 505, "start=\"5\" end=\"6\"", false);
  test::writeText(dir / "s.xml", psStudy(trials, "so_1dof emg_assisted_1dof", test::sharedDataDir().string()));
  const std::string study = (dir / "s.xml").string();

  const test::RunResult a = test::runCli(dir, {"study", study, "--out", (dir / "a").string(), "--jobs", "2"});
  EXPECT_EQ(a.exitCode, 1) << a.output;  // a failed run
  EXPECT_NE(a.output.find("[6/6]"), std::string::npos) << a.output;
  EXPECT_NE(a.output.find("left"), std::string::npos) << a.output;
  const std::string runs = test::readText(dir / "a" / "runs.csv");
  EXPECT_NE(runs.find(std::string("ps,ss9,so_1dof,failed,0,0,") + version() + ",\""), std::string::npos) << runs;
  EXPECT_NE(runs.find(std::string("ps,ss9,emg_assisted_1dof,failed,0,0,") + version() + ",\""), std::string::npos) << runs;
  EXPECT_NE(runs.find("ps,ss1,so_1dof,ok,"), std::string::npos) << runs;
  EXPECT_NE(runs.find("ps,ss8,emg_assisted_1dof,"), std::string::npos) << runs;
  const std::string scoresA = test::readText(dir / "a" / "scores.csv");
  ASSERT_EQ(scoresA.rfind("subject,trial,variant,quantity,item,window,metric,value\n", 0), 0u);
  EXPECT_NE(scoresA.find("ps,ss1,emg_assisted_1dof,contact_force,total,first_peak,peak_error,"), std::string::npos);
  EXPECT_NE(scoresA.find("ps,ss8,so_1dof,excitation,vasmed_l,whole,r2,"), std::string::npos);
  for (const char* f : {"contact_force_estimate.sto", "contact_force_reference.sto", "excitation_estimate.sto", "excitation_reference.sto",
                        "moment_estimate.sto", "moment_reference.sto", "contact_force_solution.sto", "convergence.sto", "knee_contact_forces.sto", "run.txt"})
    EXPECT_TRUE(fs::exists(dir / "a" / "ps" / "ss1" / "so_1dof" / f)) << f;
  // The report reads the study's folder as the runner wrote it: series, scores, convergence.
  const test::RunResult rep = test::runCli(dir, {"report", (dir / "a").string(), "--out", (dir / "a-report.html").string()});
  ASSERT_EQ(rep.exitCode, 0) << rep.output;
  const std::string html = test::readText(dir / "a-report.html");
  const auto count = [&](const std::string& what) {
    size_t n = 0;
    for (size_t at = html.find(what); at != std::string::npos; at = html.find(what, at + 1)) ++n;
    return n;
  };
  std::printf("report of the study: %zu SVG figures, %zu polylines\n", count("<svg"), count("<polyline"));
  // ss1 has its in vivo reference: contact force (3 items), moments (3) and excitations (16 muscles
  // with EMG) of two variants; ss8 without in vivo adds moments and excitations.
  EXPECT_EQ(rep.output.find("left out"), std::string::npos) << rep.output;
  EXPECT_EQ(count("<svg"), 101u);  // as printed: the same inputs give the same report
  EXPECT_EQ(count("<polyline"), 91u);
  EXPECT_NE(html.find("contact_force"), std::string::npos);
  // A second run into the same folder without --resume is refused.
  const test::RunResult again = test::runCli(dir, {"study", study, "--out", (dir / "a").string()});
  EXPECT_EQ(again.exitCode, 2) << again.output;
  EXPECT_NE(again.output.find("--resume"), std::string::npos) << again.output;

  // Killed after its first committed run (one job: the others are still to come).
  const fs::path b = dir / "b";
  const pid_t pid = spawnCli({"study", study, "--out", b.string(), "--jobs", "1"}, dir / "b.log");
  const fs::path first = b / "ps" / "ss1" / "so_1dof" / "run.txt";
  int status = 0;
  bool exited = false;
  for (int i = 0; i < 6000 && !fs::exists(first); ++i) {
    if (waitpid(pid, &status, WNOHANG) == pid) { exited = true; break; }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_FALSE(exited) << test::readText(dir / "b.log");
  ::kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_FALSE(fs::exists(b / "scores.csv"));  // killed mid-run
  EXPECT_FALSE(fs::exists(b / "ps" / "ss9" / "emg_assisted_1dof"));
  const test::RunResult resumed = test::runCli(dir, {"study", study, "--out", b.string(), "--resume", "--jobs", "2"});
  EXPECT_EQ(resumed.exitCode, 1) << resumed.output;
  EXPECT_EQ(test::readText(b / "scores.csv"), scoresA);
  EXPECT_EQ(test::readText(b / "runs.csv"), runs);
  for (const auto& e : fs::recursive_directory_iterator(b)) EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

// Two shards (as two processes or two mpirun ranks would run them) into one folder give the tables
// of one unsharded run: the shard that finishes last writes them; --merge writes them again.
TEST(CliStudy, TwoShardsGiveTheTablesOfOneRun) {
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss3_etibia.sto");
  const fs::path dir = test::tempDir("cli-study-shards");
  const std::string window = "start=\"0.1\" end=\"0.3\"";
  test::writeText(dir / "s.xml", psStudy(psTrial("ss1", 618, window, true) + psTrial("ss3", 513, window, true), "so_1dof emg_assisted_1dof",
                                         test::sharedDataDir().string(), "max_iterations=\"3\""));
  const std::string study = (dir / "s.xml").string();
  const test::RunResult one = test::runCli(dir, {"study", study, "--out", (dir / "one").string()});
  // Exit 1: the EMG-assisted runs (tasks 1 and 3, shard 1's) stop frames at the 3-iteration limit.
  ASSERT_EQ(one.exitCode, 1) << one.output;

  const std::string out = (dir / "sharded").string();
  const test::RunResult s0 = test::runCli(dir, {"study", study, "--out", out, "--shard", "0/2"});
  ASSERT_EQ(s0.exitCode, 0) << s0.output;
  EXPECT_NE(s0.output.find("written by the last shard"), std::string::npos) << s0.output;
  EXPECT_FALSE(fs::exists(dir / "sharded" / "scores.csv"));
  EXPECT_TRUE(fs::exists(dir / "sharded" / "ps" / "ss1" / "so_1dof" / "run.txt"));       // tasks 0 and 2
  EXPECT_FALSE(fs::exists(dir / "sharded" / "ps" / "ss1" / "emg_assisted_1dof"));        // task 1: the other shard's
  // The second shard as mpirun would start it (Open MPI's rank and size in the environment).
  ::setenv("OMPI_COMM_WORLD_RANK", "1", 1);
  ::setenv("OMPI_COMM_WORLD_SIZE", "2", 1);
  const test::RunResult s1 = test::runCli(dir, {"study", study, "--out", out});
  ::unsetenv("OMPI_COMM_WORLD_RANK");
  ::unsetenv("OMPI_COMM_WORLD_SIZE");
  ASSERT_EQ(s1.exitCode, 1) << s1.output;
  EXPECT_NE(s1.output.find("shard 1/2"), std::string::npos) << s1.output;
  EXPECT_EQ(test::readText(dir / "sharded" / "scores.csv"), test::readText(dir / "one" / "scores.csv"));
  EXPECT_EQ(test::readText(dir / "sharded" / "runs.csv"), test::readText(dir / "one" / "runs.csv"));
  fs::remove(dir / "sharded" / "scores.csv");
  const test::RunResult merged = test::runCli(dir, {"study", study, "--out", out, "--merge"});
  ASSERT_EQ(merged.exitCode, 1) << merged.output;  // a run not ok, as in the unsharded study
  EXPECT_EQ(test::readText(dir / "sharded" / "scores.csv"), test::readText(dir / "one" / "scores.csv"));
  const test::RunResult bad = test::runCli(dir, {"study", study, "--out", (dir / "x").string(), "--shard", "2/2"});
  EXPECT_EQ(bad.exitCode, 2) << bad.output;
  EXPECT_NE(bad.output.find("--shard '2/2': expected i/n with 0 ≤ i < n"), std::string::npos) << bad.output;
}

// The window from the .c3d's gait events: ps ss1 (left knee) starts at its Left Foot Strike (the
// coordinates' first frame, c3d frame 618) and ends at the Left Foot Off (stance) or the next Left
// Foot Strike (cycle), as the c3d-export summary lists them (5.8583 s and 6.2333 s in c3d time).
TEST(Study, WindowFromTheC3dGaitEvents) {
  MYOKNEE_REQUIRE_DATA("ps/c3d/PS_ngait_og_ss1.c3d");
  const fs::path dir = test::tempDir("study-window");
  test::writeText(dir / "s.xml", psStudy(psTrial("ss1", 618, "window=\"stance\"", false), "so_1dof", test::sharedDataDir().string()));
  study::StudySpec s = io::readStudyFile((dir / "s.xml").string());
  const study::SubjectSpec& ps = s.subjects.at(0);
  const io::Table q = io::readSto(ps.trials[0].coordinates);
  const study::TrialFiles files = study::readTrialFiles(ps, ps.trials[0], false);
  const auto [start, end] = study::trialWindow(ps, ps.trials[0], files, q);
  std::printf("ss1 stance %.4f–%.4f s, coordinates %.4f–%.4f s\n", start, end, q.time.front(), q.time.back());
  EXPECT_NEAR(start, 0.0, 1e-3);
  EXPECT_NEAR(end, 5.8583 - 617.0 / 120, 1e-3);
  study::TrialSpec cycle = ps.trials[0];
  cycle.window = "cycle";
  const auto [c0, c1] = study::trialWindow(ps, cycle, study::readTrialFiles(ps, cycle, false), q);
  EXPECT_NEAR(c0, 0.0, 1e-3);
  EXPECT_NEAR(c1, std::min(6.2333 - 617.0 / 120, q.time.back()), 1e-3);
  const auto r = study::runTrialVariant(ps, ps.trials[0], s.variants[0]);
  EXPECT_EQ(r.status, "ok") << r.message;
  EXPECT_EQ(r.frames, 87);  // 0–0.7167 s at 120 Hz
  std::string bad = test::readText(dir / "s.xml");
  bad.replace(bad.find("window=\"stance\""), 15, "window=\"swing\" ");
  test::writeText(dir / "bad.xml", bad);
  test::expectInputError([&] { io::readStudyFile((dir / "bad.xml").string()); }, {"bad.xml", "window=\"swing\": expected stance or cycle"});
}

// The same study under `mpirun -n 2` (Open MPI, scripts/setup): the ranks split the runs and the
// tables equal a single process's. Without mpirun the test skips (under CI it fails: setup installs it).
TEST(CliStudy, MpirunTwoRanksGiveTheTablesOfOneProcess) {
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss3_etibia.sto");
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) {
    if (std::getenv("CI")) FAIL() << "mpirun not found (scripts/setup installs openmpi-bin)";
    GTEST_SKIP() << "mpirun not found (Debian: openmpi-bin)";
  }
  const fs::path dir = test::tempDir("cli-study-mpirun");
  const std::string window = "start=\"0.1\" end=\"0.3\"";
  test::writeText(dir / "s.xml", psStudy(psTrial("ss1", 618, window, true) + psTrial("ss3", 513, window, true), "so_1dof emg_assisted_1dof",
                                         test::sharedDataDir().string(), "max_iterations=\"3\""));
  const std::string study = (dir / "s.xml").string();
  const test::RunResult one = test::runCli(dir, {"study", study, "--out", (dir / "one").string(), "--jobs", "1"});
  ASSERT_EQ(one.exitCode, 1) << one.output;  // the EMG-assisted runs stop frames at the 3-iteration limit
  // Open MPI refuses root without these (CI machines run as root); --oversubscribe: 2 ranks on any machine.
  const std::string command = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -n 2 --oversubscribe " +
                              test::quoted(MYOKNEE_CLI) + " study " + test::quoted(study) + " --out " + test::quoted((dir / "mpi").string()) +
                              " --jobs 1 > " + test::quoted((dir / "mpi.log").string()) + " 2>&1";
  const int status = std::system(command.c_str());
  const std::string log = test::readText(dir / "mpi.log");
  // The rank that writes the tables exits 1 (the study has unconverged runs), and mpirun with it;
  // the other exits 0, so that mpirun does not abort the job before the tables are written (it
  // did, under the sanitizers, when the EMG-assisted rank finished first and exited 1).
  EXPECT_NE(status, 0) << log;
  EXPECT_NE(log.find("shard 0/2"), std::string::npos) << log;
  EXPECT_NE(log.find("shard 1/2"), std::string::npos) << log;
  EXPECT_EQ(test::readText(dir / "mpi" / "scores.csv"), test::readText(dir / "one" / "scores.csv")) << log;
  EXPECT_EQ(test::readText(dir / "mpi" / "runs.csv"), test::readText(dir / "one" / "runs.csv")) << log;
}

}  // namespace
}  // namespace myoknee

namespace myoknee {

// A COMAK variant with activation dynamics: the study file reads it (and refuses its settings on
// other solvers), and the run writes and scores the excitations, from which the activations follow.
TEST(Study, ComakWithActivationDynamicsScoresTheExcitations) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_emg.sto");
  const fs::path dir = test::tempDir("study-comak-dynamics");
  std::string text = test::readText(std::string(MYOKNEE_SOURCE_DIR) + "/examples/study.xml");
  text.replace(text.find("electromechanical_delay=\"0\"/>"), 29,
               "electromechanical_delay=\"0\" activation_dynamics=\"true\" c1=\"-0.6\" c2=\"-0.4\" shape_factor=\"-1.5\"/>");
  for (size_t at; (at = text.find("\"./")) != std::string::npos;) text.replace(at + 1, 1, std::string(MYOKNEE_SOURCE_DIR) + "/examples");
  test::writeText(dir / "study.xml", text);
  const study::StudySpec s = io::readStudyFile((dir / "study.xml").string(), test::sharedDataDir().string());
  const study::SubjectSpec& dm = s.subjects.at(1);
  const study::VariantSpec* v = nullptr;
  for (const auto& x : s.variants)
    if (x.name == "emg_assisted_comak_12dof") v = &x;
  ASSERT_NE(v, nullptr);
  EXPECT_TRUE(v->activationDynamics);
  EXPECT_DOUBLE_EQ(v->c1, -0.6);
  EXPECT_DOUBLE_EQ(v->shapeFactor, -1.5);
  // Its settings belong to COMAK, and c1/c2/shape_factor to activation_dynamics="true".
  std::string onSo = text;
  onSo.replace(onSo.find("solver=\"static_optimization\""), 28, "solver=\"static_optimization\" activation_dynamics=\"true\"");
  test::writeText(dir / "so.xml", onSo);
  test::expectInputError([&] { io::readStudyFile((dir / "so.xml").string(), test::sharedDataDir().string()); },
                         {"so.xml", "activation_dynamics is a setting of solver=\"emg_assisted\" or \"comak\""});
  std::string loneC1 = text;
  loneC1.replace(loneC1.find("activation_dynamics=\"true\" "), 27, "");
  test::writeText(dir / "c1.xml", loneC1);
  test::expectInputError([&] { io::readStudyFile((dir / "c1.xml").string(), test::sharedDataDir().string()); },
                         {"c1.xml", "c1, c2 and shape_factor are settings of activation_dynamics=\"true\""});

  // The run: bouncy1's first 0.1 s (11 frames).
  study::TrialSpec trial = dm.trials.at(0);
  trial.end = 0.1;
  const study::TrialRunResult r = study::runTrialVariant(dm, trial, *v);
  ASSERT_EQ(r.status, "ok") << r.message;
  const io::Table* u = nullptr;
  const io::Table* a = nullptr;
  for (const auto& [name, t] : r.tables) {
    if (name == "solution_excitations.sto") u = &t;
    if (name == "solution_activations.sto") a = &t;
  }
  ASSERT_NE(u, nullptr);
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(u->rows(), 11);
  // The activations are the filter (C1 −0.6, C2 −0.4: α 0.24, β1 −1, β2 0.24) and shape (A −1.5) of the excitations.
  double worst = 0;
  for (size_t j = 0; j < u->labels.size(); ++j) {
    const Eigen::Index ca = a->requireColumn(u->labels[j]), cu = static_cast<Eigen::Index>(j);
    double n1 = u->data(0, cu), n2 = n1;
    for (Eigen::Index f = 0; f < u->rows(); ++f) {
      const double n = f == 0 ? n1 : 0.24 * u->data(f, cu) + n1 - 0.24 * n2;
      if (f > 0) n2 = n1, n1 = n;
      worst = std::max(worst, std::abs(std::expm1(-1.5 * n) / std::expm1(-1.5) - a->data(f, ca)));
    }
  }
  EXPECT_LT(worst, 1e-12);
  // The excitation scores are the excitations' (not the activations') against the EMG.
  int excitationRows = 0;
  for (const auto& row : r.scores) excitationRows += row.quantity == "excitation" ? 1 : 0;
  EXPECT_GT(excitationRows, 0);
}

}  // namespace myoknee

namespace myoknee {
namespace {

/// A study of dm-bouncy's bouncy1 (0–`end` s) with one SO variant: a run of about a second.
std::string dmSoStudy(const std::string& end = "0.03") {
  return "<Study name=\"s\" root=\"" + test::sharedDataDir().string() + "\">\n"
         "  <Variant name=\"so\" solver=\"static_optimization\"/>\n"
         "  <Subject name=\"dm\" model=\"dm-bouncy/model/P1_lenhart2015.osim\" reserves=\"dm-bouncy/model/lenhart2015_reserve_actuators.xml\" "
         "body_weight=\"686.5\" knee_joint=\"knee_r\">\n"
         "    <Trial name=\"bouncy1\" coordinates=\"dm-bouncy/trial/DM_bouncy1_1_IK.mot\" start=\"0\" end=\"" + end + "\"/>\n"
         "  </Subject>\n</Study>\n";
}

// Names that would share a folder, name a file the study writes or be a path are refused when the
// study's runs are listed, naming the study file (issue 29: two runs in one folder, scores.csv
// with one trial's rows twice).
TEST(StudyTasks, RefusesRunsThatWouldShareAFolderOrLeaveTheOutput) {
  study::StudySpec spec;
  spec.source = "s.xml";
  spec.variants.resize(1);
  spec.variants[0].name = "so";
  spec.subjects.resize(1);
  spec.subjects[0].name = "dm";
  spec.subjects[0].variants = {"so"};
  spec.subjects[0].trials.resize(2);
  spec.subjects[0].trials[0].name = "walk";
  spec.subjects[0].trials[1].name = "run";
  EXPECT_EQ(study::studyTasks(spec, "out").size(), 2u);
  auto refused = [&](study::StudySpec s, const std::vector<std::string>& pieces) {
    test::expectInputError([&] { study::studyTasks(s, "out"); }, pieces);
  };
  study::StudySpec c = spec;
  c.subjects[0].trials[1].name = "Walk";
  refused(c, {"s.xml: runs dm/walk/so and dm/Walk/so would share one result folder"});
  c = spec;
  c.subjects[0].trials[1].name = "calibration_12dof";
  refused(c, {"s.xml: trial name 'calibration_12dof' of subject dm is the name of the subject's calibration folder"});
  c = spec;
  c.subjects[0].name = "Study.xml";
  refused(c, {"subject name 'Study.xml' is the name of a file the study writes beside the subjects"});
  c = spec;
  c.subjects[0].trials[0].name = "../x";
  refused(c, {"s.xml: trial name '../x' cannot be a file or folder name"});
  c = spec;
  c.variants[0].name = c.subjects[0].variants[0] = "/abs";
  refused(c, {"variant name '/abs' cannot be a file or folder name"});
  c = spec;
  c.variants.clear();
  c.subjects[0].variants.clear();
  refused(c, {"s.xml: no <Variant>: a study runs every trial with every variant, so this one runs nothing"});
  c = spec;
  c.subjects[0].trials.clear();
  refused(c, {"s.xml: no <Trial> in any <Subject>"});
}

// --resume continues the study it was started with: a changed study file is refused, saying what
// changed (issue 29: the results of the old file were kept as the new one's); restored, it resumes.
TEST(CliStudy, ResumeRefusesAChangedStudyFileAndSaysWhatChanged) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_IK.mot");
  const fs::path dir = test::tempDir("cli-study-resume-changed");
  const std::string study = (dir / "s.xml").string(), out = (dir / "out").string();
  test::writeText(study, dmSoStudy());
  const test::RunResult a = test::runCli(dir, {"study", study, "--out", out});
  ASSERT_EQ(a.exitCode, 0) << a.output;
  EXPECT_EQ(test::readText(dir / "out" / "study.xml"), dmSoStudy());
  const std::string record = test::readText(dir / "out" / "study.txt");
  EXPECT_NE(record.find("study_file=" + study + "\n"), std::string::npos) << record;
  EXPECT_NE(record.find("fnv1a64="), std::string::npos) << record;
  test::writeText(study, dmSoStudy("0.04"));
  const test::RunResult changed = test::runCli(dir, {"study", study, "--out", out, "--resume"});
  EXPECT_EQ(changed.exitCode, 2) << changed.output;
  EXPECT_NE(changed.output.find("myoknee study: error: " + study + ": --resume: the study file has changed since the study in " + out +
                                " was started"),
            std::string::npos)
      << changed.output;
  EXPECT_NE(changed.output.find("line 4: was '    <Trial name=\"bouncy1\" coordinates=\"dm-bouncy/trial/DM_bouncy1_1_IK.mot\" start=\"0\" "
                                "end=\"0.03\"/>', now '    <Trial name=\"bouncy1\" coordinates=\"dm-bouncy/trial/DM_bouncy1_1_IK.mot\" start=\"0\" "
                                "end=\"0.04\"/>' (1 line differ)"),
            std::string::npos)
      << changed.output;
  EXPECT_EQ(test::readText(dir / "out" / "study.xml"), dmSoStudy());  // the record is the study's, untouched
  test::writeText(study, dmSoStudy());
  const test::RunResult resumed = test::runCli(dir, {"study", study, "--out", out, "--resume"});
  EXPECT_EQ(resumed.exitCode, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("(1 resumed from earlier)"), std::string::npos) << resumed.output;
  // The messages of a folder that holds results (issue 29: "no result folder yet" when it held some).
  const test::RunResult again = test::runCli(dir, {"study", study, "--out", out});
  EXPECT_EQ(again.exitCode, 2) << again.output;
  EXPECT_NE(again.output.find(out + ": holds the results of a study already (its scores.csv); choose another --out, or pass --resume"),
            std::string::npos) << again.output;
  fs::remove(dir / "out" / "scores.csv");
  const test::RunResult partial = test::runCli(dir, {"study", study, "--out", out});
  EXPECT_NE(partial.output.find(out + ": holds results of a study already (" + out + "/dm/bouncy1/so); pass --resume to continue that study"),
            std::string::npos) << partial.output;
}

// One writer per output folder: a study into a folder another holds is refused, naming the process
// (issue 29: a second concurrent run replaced the first's outputs without --overwrite).
TEST(CliStudy, ASecondWriterIntoTheFolderOfARunningStudyIsRefused) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_IK.mot");
  const fs::path dir = test::tempDir("cli-study-lock");
  const std::string study = (dir / "s.xml").string(), out = (dir / "out").string();
  test::writeText(study, dmSoStudy());
  {
    const io::FolderLock running(out);  // this process plays the running study
    const test::RunResult second = test::runCli(dir, {"study", study, "--out", out});
    EXPECT_EQ(second.exitCode, 2) << second.output;
    EXPECT_NE(second.output.find("myoknee study: error: " + out + ": another myoknee run (process " + std::to_string(::getpid()) +
                                 ") is writing this output folder"),
              std::string::npos)
        << second.output;
    EXPECT_FALSE(fs::exists(dir / "out" / "dm"));
    const test::RunResult shard = test::runCli(dir, {"study", study, "--out", out, "--shard", "0/2"});
    EXPECT_EQ(shard.exitCode, 2) << shard.output;
  }
  const test::RunResult after = test::runCli(dir, {"study", study, "--out", out});
  EXPECT_EQ(after.exitCode, 0) << after.output;
}

// An output the study cannot write is exit 2 with the path and the reason (issue 29: "internal
// error", exit 3). As root, chmod does not stop writes: a path under a file stops them for anyone;
// a read-only folder is tried as the unprivileged user `nobody` when setpriv can switch to it.
TEST(CliStudy, AnOutputThatCannotBeWrittenIsExitTwoWithThePathAndTheReason) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_IK.mot");
  const fs::path dir = test::tempDir("cli-study-unwritable");
  const std::string study = (dir / "s.xml").string();
  test::writeText(study, dmSoStudy());
  test::writeText(dir / "a-file", "x");
  const test::RunResult under = test::runCli(dir, {"study", study, "--out", (dir / "a-file" / "out").string()});
  EXPECT_EQ(under.exitCode, 2) << under.output;
  EXPECT_NE(under.output.find("myoknee study: error: " + (dir / "a-file" / "out").string() + ": " + (dir / "a-file").string() +
                              " is not a folder, so the output cannot be written there"),
            std::string::npos)
      << under.output;
  if (::geteuid() != 0 || std::system("setpriv --reuid=65534 --regid=65534 --clear-groups true 2>/dev/null") != 0) {
    std::printf("read-only folder as an unprivileged user: not tried (needs root and setpriv)\n");
    return;
  }
  fs::create_directories(dir / "ro");
  fs::permissions(dir / "ro", fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  const fs::path log = dir / "ro.log";
  const std::string cmd = "setpriv --reuid=65534 --regid=65534 --clear-groups " + test::quoted(MYOKNEE_CLI) + " study " + test::quoted(study) +
                          " --out " + test::quoted((dir / "ro" / "out").string()) + " > " + test::quoted(log.string()) + " 2>&1";
  const int status = std::system(cmd.c_str());
  const std::string output = test::readText(log);
  EXPECT_EQ(WEXITSTATUS(status), 2) << output;
  EXPECT_NE(output.find("myoknee study: error: " + (dir / "ro" / "out").string() + ": folder " + (dir / "ro").string() + " is not writable"),
            std::string::npos)
      << output;
  EXPECT_TRUE(fs::is_empty(dir / "ro"));
}

// A disk that fills during the study (here: a file size limit, SIGXFSZ ignored, so a write fails as
// on a full disk) stops it with exit 2, naming the file and not its temporary, and leaves no empty
// run folders behind (issue 29).
TEST(CliStudy, AFullDiskStopsTheStudyAndLeavesNoEmptyRunFolders) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_IK.mot");
  const fs::path dir = test::tempDir("cli-study-full-disk");
  const std::string study = (dir / "s.xml").string(), out = (dir / "out").string();
  test::writeText(study, dmSoStudy());
  const fs::path log = dir / "full.log";
  // bash's ulimit -f counts KiB: 4 KiB hold the study's record, not a run's tables.
  const std::string inner = "trap '' XFSZ; ulimit -f 4; exec " + test::quoted(MYOKNEE_CLI) + " study " + test::quoted(study) + " --out " + test::quoted(out);
  const std::string cmd = "bash -c " + test::quoted(inner) + " > " + test::quoted(log.string()) + " 2>&1";
  const int status = std::system(cmd.c_str());
  const std::string output = test::readText(log);
  EXPECT_EQ(WEXITSTATUS(status), 2) << output;
  EXPECT_NE(output.find("myoknee study: error: " + out + "/dm/bouncy1/so/"), std::string::npos) << output;
  EXPECT_NE(output.find(": write failed"), std::string::npos) << output;
  EXPECT_EQ(output.find(".tmp-"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(dir / "out" / "dm")) << "an empty run folder was left";
  EXPECT_FALSE(fs::exists(dir / "out" / "scores.csv"));
}

}  // namespace
}  // namespace myoknee
