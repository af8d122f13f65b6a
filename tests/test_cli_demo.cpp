// `myoknee demo` run as a user runs it (the built binary, MYOKNEE_CLI): the pipeline on the embedded
// leg and its synthetic walking trial with the seed's muscle model, its short printed table (the
// stages, the knee contact force of each model), the files it writes, the report it names at the
// end (the study's report code on the study-layout folder it writes beside); a second run into the
// same folder is refused.
#include "myoknee/io/table.h"
#include "cli_runner.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using myoknee::test::readText;
using myoknee::test::RunResult;
using myoknee::test::runCli;
using myoknee::test::tempDir;

namespace {

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

/// The largest value of a column in the first and in the second half of stance (0.01–0.60 s, the
/// frames with a vertical ground reaction), as the demo prints them.
std::array<double, 2> stancePeaks(const myoknee::io::Table& t, const std::string& label) {
  const int c = t.requireColumn(label);
  std::array<double, 2> p{-1e300, -1e300};
  for (Eigen::Index f = 0; f < t.rows(); ++f) {
    const double time = t.time[static_cast<size_t>(f)], v = t.data(f, c);
    if (time >= 0.01 - 1e-9 && time <= 0.305 + 1e-9) p[0] = std::max(p[0], v);
    if (time >= 0.305 - 1e-9 && time <= 0.60 + 1e-9) p[1] = std::max(p[1], v);
  }
  return p;
}

/// The scores of a demo_scores_*.csv (whole series): estimate → {R², Pearson R², RMSE}.
std::map<std::string, std::vector<double>> readScores(const fs::path& file) {
  std::istringstream csv(readText(file));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("estimate,reference,window,samples,rmse,r2,pearson_r2,", 0), 0u) << line;
  std::map<std::string, std::vector<double>> scores;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    EXPECT_GE(f.size(), 7u) << line;
    if (f.size() < 7 || f[2] != "all") continue;
    scores[f[0]] = {std::stod(f[5]), std::stod(f[6]), std::stod(f[4])};
  }
  return scores;
}

}  // namespace

TEST(Cli, DemoRunsThePipelineAndRefusesToOverwrite) {
  const fs::path dir = tempDir("cli-demo");
  const fs::path out = dir / "demo";
  const RunResult r = runCli(dir, {"demo", "--out", out.string()});
  std::printf("%s", r.output.c_str());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  for (const char* f : {"demo_markers.trc", "demo_grf.mot", "demo_external_loads.xml", "demo_ik.mot", "demo_ik_marker_errors.sto", "demo_id.sto",
                        "demo_coordinates_true.mot", "demo_comak_values.sto", "demo_comak_activation.sto", "demo_comak_force.sto",
                        "demo_comak_contact.sto", "demo_comak_ligaments.sto", "demo_report.html", "study/scores.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;

  // The summary: at most 15 lines from its title to the report's name, which ends it.
  const size_t start = r.output.find("myoknee demo: ");
  ASSERT_NE(start, std::string::npos) << r.output;
  std::vector<std::string> summary;
  std::istringstream lines(r.output.substr(start));
  for (std::string l; std::getline(lines, l);)
    if (!l.empty()) summary.push_back(l);
  MYOKNEE_FIGURE("summary_lines", static_cast<double>(summary.size()));
  EXPECT_LE(summary.size(), 15u) << r.output;
  ASSERT_FALSE(summary.empty());
  EXPECT_EQ(summary.back().find("  report: " + (out / "demo_report.html").string()), 0u) << summary.back();
  EXPECT_EQ(r.output.find("implausible"), std::string::npos);
  EXPECT_NE(r.output.find("inverse kinematics    101/101 frames"), std::string::npos) << r.output;

  // Static optimisation: every frame optimal; active-set changes a frame from its convergence file.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex(R"(static optimisation\s+(\d+)/(\d+) optimal, reserves ≤ ([0-9.]+) N·m\s+ID moments R² ([0-9.]+) / ([0-9.]+) / ([0-9.]+))")))
      << r.output;
  EXPECT_EQ(m[1].str(), m[2].str());
  EXPECT_EQ(std::stoi(m[2].str()), 101);
  MYOKNEE_FIGURE("so_frames_optimal", std::stod(m[1].str()));
  const auto soConvergence = myoknee::io::readSto((out / "study/demo/walk/so_1dof/convergence.sto").string());
  ASSERT_EQ(soConvergence.rows(), 101);
  MYOKNEE_FIGURE("so_changes_per_frame", soConvergence.data.col(soConvergence.requireColumn("iterations")).mean());
  const auto force = myoknee::io::readSto((out / "demo_so_force.sto").string());
  std::map<std::string, double> reserve;
  for (const char* c : {"reserve_hip_flexion_r", "reserve_knee_angle_r", "reserve_ankle_angle_r"}) {
    reserve[c] = force.data.col(force.requireColumn(c)).cwiseAbs().maxCoeff();
    MYOKNEE_FIGURE(std::string("largest_") + c, reserve[c]);
  }
  for (const auto& [name, value] : reserve) EXPECT_LT(value, 0.03) << name;  // 0.017, 0.017, 0.009
  // The scores of SO (demo_scores_so.csv, whole series): R², Pearson R², RMSE per column.
  auto scores = readScores(out / "demo_scores_so.csv");
  for (const auto& [name, v] : scores) {
    MYOKNEE_FIGURE("so_" + name + "_r2", v[0]);
    MYOKNEE_FIGURE("so_" + name + "_pearson_r2", v[1]);
    MYOKNEE_FIGURE("so_" + name + "_rmse", v[2]);
  }
  EXPECT_EQ(scores.size(), 8u + 3u);  // 8 muscles with EMG, 3 moments
  // The muscles' moments follow inverse dynamics (the 1 N·m reserves take the rest), as printed.
  EXPECT_GT(scores["hip_flexion_r_moment"][0], 0.9999);
  EXPECT_GT(scores["knee_angle_r_moment"][0], 0.9999);
  EXPECT_GT(scores["ankle_angle_r_moment"][0], 0.9999);
  EXPECT_NEAR(std::stod(m[4].str()), scores["hip_flexion_r_moment"][0], 6e-4);
  EXPECT_NEAR(std::stod(m[5].str()), scores["knee_angle_r_moment"][0], 6e-4);

  // EMG-assisted with the seed's muscle: every frame converged, its moments meet inverse dynamics.
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex(R"(EMG-assisted\s+(\d+)/(\d+) converged, 8 of 10 muscles with EMG\s+ID moments R² ([0-9.]+) / ([0-9.]+) / ([0-9.]+))")))
      << r.output;
  EXPECT_EQ(m[1].str(), "101");
  EXPECT_EQ(m[2].str(), "101");
  const auto eaScores = readScores(out / "demo_scores_emg_assisted.csv");
  const char* joints[] = {"hip", "knee", "ankle"};
  const char* labels[] = {"hip_flexion_r_moment", "knee_angle_r_moment", "ankle_angle_r_moment"};
  for (int k = 0; k < 3; ++k) {
    const auto& s = eaScores.at(labels[k]);
    MYOKNEE_FIGURE(std::string("emg_assisted_") + joints[k] + "_moment_r2", s[0]);
    MYOKNEE_FIGURE(std::string("emg_assisted_") + joints[k] + "_moment_rmse", s[2]);
    EXPECT_NEAR(std::stod(m[3 + k].str()), s[0], 6e-4) << joints[k];
  }
  EXPECT_GT(eaScores.at("hip_flexion_r_moment")[0], 0.9999);  // 0.99996 / 0.12 N·m
  EXPECT_GT(eaScores.at("knee_angle_r_moment")[0], 0.998);    // 0.9989 / 0.33 N·m
  EXPECT_GT(eaScores.at("ankle_angle_r_moment")[0], 0.999);   // 0.9995 / 0.20 N·m

  // COMAK on the 12-DoF knee: every frame converged (some after a retry), the reserves idle.
  std::smatch cm;
  ASSERT_TRUE(std::regex_search(r.output, cm, std::regex(R"(COMAK, 12-DoF knee\s+(\d+)/(\d+) converged \((\d+) on a retry\), [0-9]+ ms a frame\s+reserves ≤ ([0-9.]+) N·m or N)")))
      << r.output;
  EXPECT_EQ(cm[1].str(), "101");
  EXPECT_EQ(cm[2].str(), "101");
  MYOKNEE_FIGURE("comak_frames_converged", std::stod(cm[1].str()));
  MYOKNEE_FIGURE("comak_frames_retried", std::stod(cm[3].str()));
  EXPECT_LE(std::stoi(cm[3].str()), 6);  // 2
  EXPECT_LT(std::stod(cm[4].str()), 0.01);
  const auto conv = myoknee::io::readSto((out / "demo_comak_convergence.sto").string());
  ASSERT_EQ(conv.rows(), 101);
  int retried = 0;
  for (Eigen::Index f = 0; f < conv.rows(); ++f) {
    EXPECT_EQ(conv.data(f, conv.requireColumn("converged")), 1) << conv.time[static_cast<size_t>(f)];
    EXPECT_LT(conv.data(f, conv.requireColumn("max_udot_error")), 1.0);
    retried += conv.data(f, conv.requireColumn("attempts")) > 1;
  }
  EXPECT_EQ(retried, std::stoi(cm[3].str()));

  // The knee contact force in stance, first / second peak in BW as printed, and in N from each
  // model's file (jcf's columns for SO and EMG-assisted; COMAK's articular contact).
  const double bodyWeight = 26.05 * 9.80665;
  ASSERT_NE(r.output.find("knee contact force in stance [BW = 255 N], 1st / 2nd peak"), std::string::npos) << r.output;
  ASSERT_NE(r.output.find("in vivo, walking: 2.2–2.6 BW"), std::string::npos) << r.output;
  const std::string number = R"(([-0-9.]+))";
  struct Model {
    std::string name, prefix, file, printed;
    std::map<std::string, std::array<double, 2>> expected;  // N, first and second peak (near what is achieved)
  };
  const std::vector<Model> models{
      {"so", "knee_r_F_", "demo_so_knee_contact_forces.sto", "static optimisation",
       {{"total", {561, 442}}, {"medial", {609, 438}}, {"lateral", {55, 327}}}},
      {"emg_assisted", "knee_r_F_", "demo_emg_assisted_knee_contact_forces.sto", "EMG-assisted",
       {{"total", {869, 710}}, {"medial", {811, 613}}, {"lateral", {224, 379}}}},
      {"comak", "", "demo_comak_knee_contact_forces.sto", "COMAK, 12-DoF knee",
       {{"total", {801, 677}}, {"medial", {704, 537}}, {"lateral", {198, 425}}}}};
  for (const Model& mo : models) {
    std::string pattern = mo.printed + "\\s+";
    for (const char* part : {"total", "medial", "lateral"}) pattern += std::string(part) + " " + number + " / " + number + "\\s*";
    std::smatch c;
    ASSERT_TRUE(std::regex_search(r.output, c, std::regex(pattern))) << mo.printed << "\n" << r.output;
    const auto t = myoknee::io::readSto((out / mo.file).string());
    EXPECT_EQ(t.rows(), 101);
    const char* parts[] = {"total", "medial", "lateral"};
    for (int k = 0; k < 3; ++k) {
      const auto peaks = stancePeaks(t, mo.prefix + parts[k]);
      for (int p = 0; p < 2; ++p) {
        const double printed = std::stod(c[1 + 2 * k + p].str());
        EXPECT_NEAR(printed, peaks[static_cast<size_t>(p)] / bodyWeight, 0.006) << mo.name << " " << parts[k];
        const std::string peak = p == 0 ? "_first_peak" : "_second_peak";
        MYOKNEE_FIGURE(mo.name + "_contact_" + parts[k] + peak, peaks[static_cast<size_t>(p)]);
        MYOKNEE_FIGURE(mo.name + "_contact_" + parts[k] + peak + "_bw", printed);
        const double e = mo.expected.at(parts[k])[static_cast<size_t>(p)];
        EXPECT_NEAR(peaks[static_cast<size_t>(p)], e, std::max(5.0, 0.02 * e)) << mo.name << " " << parts[k] << " peak " << p + 1;
      }
    }
    // Plausible for walking (in vivo average peaks 2.2–2.6 BW; this synthetic leg 1.7–3.4 BW).
    const auto total = stancePeaks(t, mo.prefix + "total");
    EXPECT_LT(std::max(total[0], total[1]) / bodyWeight, 3.5) << mo.name;
    EXPECT_GT(std::max(total[0], total[1]) / bodyWeight, 1.5) << mo.name;
  }
  std::smatch pf;
  ASSERT_TRUE(std::regex_search(r.output, pf, std::regex("patellofemoral " + number + " / " + number))) << r.output;
  MYOKNEE_FIGURE("comak_contact_patellofemoral_first_peak_bw", std::stod(pf[1].str()));
  MYOKNEE_FIGURE("comak_contact_patellofemoral_second_peak_bw", std::stod(pf[2].str()));

  // The report: the study's report code on the folder the demo wrote (knee force of the three
  // models without a reference, moments and excitations of SO and EMG-assisted with theirs, score
  // bars, convergence), one polyline per curve and run.
  const std::string page = readText(out / "demo_report.html");
  EXPECT_EQ(count(page, "<script"), 0);
  EXPECT_NE(page.find("Tibiofemoral contact force</h2>"), std::string::npos);
  const int lineFigures = 3 + 3 + 8, barCharts = 2 * (3 + 8), convergence = 3;
  EXPECT_EQ(count(page, "<svg"), lineFigures + barCharts + convergence);
  EXPECT_EQ(count(page, "<polyline data-label="), 3 * 3 + 3 * 3 + 8 * 3 + 3);
  EXPECT_EQ(count(page, "<rect data-label="), 2 * barCharts);
  MYOKNEE_FIGURE("report_figures", count(page, "<svg"));

  const RunResult again = runCli(dir, {"demo", "--out", out.string()});
  EXPECT_EQ(again.exitCode, 2);
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos) << again.output;
}
