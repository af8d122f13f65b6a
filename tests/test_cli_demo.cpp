// `myoknee demo` run as a user runs it (the built binary, MYOKNEE_CLI): the pipeline on the embedded
// leg and its synthetic walking trial, the printed knee contact forces and moment scores, and the
// files it writes; a second run into the same folder is refused.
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

TEST(Cli, DemoRunsThePipelineAndRefusesToOverwrite) {
  const fs::path dir = tempDir("cli-demo");
  const fs::path out = dir / "demo";
  const RunResult r = runCli(dir, {"demo", "--out", out.string()});
  std::printf("%s", r.output.c_str());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  for (const char* f : {"demo_markers.trc", "demo_grf.mot", "demo_external_loads.xml", "demo_ik.mot",
                        "demo_ik_marker_errors.sto", "demo_id.sto", "demo_coordinates_true.mot"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_NE(r.output.find("0 not converged"), std::string::npos) << r.output;
  // Static optimisation: every frame optimal (asserted), active-set changes a frame, reserves.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex(R"(static optimisation \(10 muscles\): (\d+)/(\d+) frames optimal, ([0-9.]+) active-set)")))
      << r.output;
  EXPECT_EQ(m[1].str(), m[2].str());
  EXPECT_EQ(std::stoi(m[2].str()), 101);
  MYOKNEE_FIGURE("so_frames_optimal", std::stod(m[1].str()));
  MYOKNEE_FIGURE("so_changes_per_frame", std::stod(m[3].str()));  // as printed, 1 decimal
  const auto force = myoknee::io::readSto((out / "demo_so_force.sto").string());
  std::map<std::string, double> reserve;
  for (const char* c : {"reserve_hip_flexion_r", "reserve_knee_angle_r", "reserve_ankle_angle_r"}) {
    reserve[c] = force.data.col(force.requireColumn(c)).cwiseAbs().maxCoeff();
    MYOKNEE_FIGURE(std::string("largest_") + c, reserve[c]);
  }
  // The scores of SO (demo_scores_so.csv, whole series): R², Pearson R², RMSE per column.
  std::istringstream csv(readText(out / "demo_scores_so.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("estimate,reference,window,samples,rmse,r2,pearson_r2,", 0), 0u) << line;
  std::map<std::string, std::vector<double>> scores;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    ASSERT_GE(f.size(), 7u) << line;
    if (f[2] != "all") continue;
    scores[f[0]] = {std::stod(f[5]), std::stod(f[6]), std::stod(f[4])};
    MYOKNEE_FIGURE("so_" + f[0] + "_r2", scores[f[0]][0]);
    MYOKNEE_FIGURE("so_" + f[0] + "_pearson_r2", scores[f[0]][1]);
    MYOKNEE_FIGURE("so_" + f[0] + "_rmse", scores[f[0]][2]);
  }
  EXPECT_EQ(scores.size(), 8u + 3u);  // 8 muscles with EMG, 3 moments
  // The muscles' moments follow inverse dynamics (R² 1.000 on all three, RMSE 0.005, 0.007,
  // 0.004 N·m; the 1 N·m reserves take at most 0.017, 0.017, 0.009 N·m).
  EXPECT_GT(scores["hip_flexion_r_moment"][0], 0.9999);
  EXPECT_GT(scores["knee_angle_r_moment"][0], 0.9999);
  EXPECT_GT(scores["ankle_angle_r_moment"][0], 0.9999);
  for (const auto& [name, value] : reserve) EXPECT_LT(value, 0.03) << name;
  // The knee contact force of both solutions (the knee_r reaction, Winby's split), first / second
  // peak of stance as printed, in N and BW, and the same figures in the contact files.
  const double bodyWeight = 26.05 * 9.80665;
  ASSERT_NE(r.output.find("BW = the model's weight, 255 N"), std::string::npos) << r.output;
  const std::string number = R"(([-0-9.]+))";
  auto contactLine = [&](const std::string& name, const std::string& file) {
    std::string pattern = name + ":\\s+";
    for (const char* part : {"total", "medial", "lateral"})
      pattern += std::string(part) + " " + number + " / " + number + " N \\(" + number + " / " + number + " BW\\),? ?";
    std::smatch c;
    EXPECT_TRUE(std::regex_search(r.output, c, std::regex(pattern))) << name << "\n" << r.output;
    std::map<std::string, std::array<double, 4>> peaks;  // N first, second; BW first, second (as printed)
    const char* parts[] = {"total", "medial", "lateral"};
    for (int k = 0; k < 3 && c.size() == 13; ++k) {
      peaks[parts[k]] = {std::stod(c[1 + 4 * k].str()), std::stod(c[2 + 4 * k].str()), std::stod(c[3 + 4 * k].str()),
                         std::stod(c[4 + 4 * k].str())};
      EXPECT_NEAR(std::stod(c[3 + 4 * k].str()), peaks[parts[k]][0] / bodyWeight, 0.006) << name << " " << parts[k];
      EXPECT_NEAR(std::stod(c[4 + 4 * k].str()), peaks[parts[k]][1] / bodyWeight, 0.006) << name << " " << parts[k];
    }
    // The file: jcf's columns, and its largest total over stance is the larger printed peak.
    const auto t = myoknee::io::readSto((out / file).string());
    for (const char* col : {"knee_r_F_total", "knee_r_F_compressive", "knee_r_F_medial", "knee_r_F_lateral", "knee_r_F_total_BW",
                            "knee_r_F_compressive_BW", "knee_r_F_medial_BW", "knee_r_F_lateral_BW"})
      EXPECT_GE(t.column(col), 0) << file << " " << col;
    EXPECT_EQ(t.rows(), 101);
    double stanceMax = 0;
    for (Eigen::Index f = 0; f < t.rows(); ++f)
      if (t.time[static_cast<size_t>(f)] <= 0.6 + 1e-9) stanceMax = std::max(stanceMax, t.data(f, t.requireColumn("knee_r_F_total")));
    EXPECT_NEAR(stanceMax, std::max(peaks["total"][0], peaks["total"][1]), 0.5) << file;
    return peaks;
  };
  const auto soContact = contactLine("static optimisation", "demo_so_knee_contact_forces.sto");
  const auto eaContact = contactLine("EMG-assisted", "demo_emg_assisted_knee_contact_forces.sto");
  for (const auto& [prefix, peaks] : {std::pair{std::string("so"), &soContact}, std::pair{std::string("emg_assisted"), &eaContact}})
    for (const auto& [part, p] : *peaks) {
      MYOKNEE_FIGURE(prefix + "_contact_" + part + "_first_peak", p[0]);
      MYOKNEE_FIGURE(prefix + "_contact_" + part + "_second_peak", p[1]);
      MYOKNEE_FIGURE(prefix + "_contact_" + part + "_first_peak_bw", p[2]);
      MYOKNEE_FIGURE(prefix + "_contact_" + part + "_second_peak_bw", p[3]);
    }
  // Near what is achieved (N, ±1.5 %, at least 3 N): SO 561 / 441 total (2.20 / 1.73 BW), 614 / 438
  // medial, 55 / 327 lateral; EMG-assisted 1887 / 1813, 1141 / 1260, 760 / 639.
  const std::map<std::string, std::array<double, 2>> soExpected{{"total", {561, 441}}, {"medial", {614, 438}}, {"lateral", {55, 327}}};
  const std::map<std::string, std::array<double, 2>> eaExpected{{"total", {1887, 1813}}, {"medial", {1141, 1260}}, {"lateral", {760, 639}}};
  for (const auto& [part, e] : soExpected)
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(soContact.at(part)[k], e[k], std::max(3.0, 0.015 * e[k])) << "SO " << part << " peak " << k + 1;
  for (const auto& [part, e] : eaExpected)
    for (int k = 0; k < 2; ++k)
      EXPECT_NEAR(eaContact.at(part)[k], e[k], std::max(3.0, 0.015 * e[k])) << "EMG-assisted " << part << " peak " << k + 1;
  // Muscle moments vs inverse dynamics as printed (R² / RMSE): SO as its CSV, EMG-assisted hip and
  // knee close (R² 0.999, 0.990), its ankle not (the passive gastrocnemius and soleus; R² 0.064).
  auto momentLine = [&](const std::string& name) {
    std::smatch c;
    const std::string pattern = name + ":\\s+hip " + number + " / " + number + " N·m, knee " + number + " / " + number + " N·m, ankle " +
                                number + " / " + number + " N·m";
    EXPECT_TRUE(std::regex_search(r.output, c, std::regex(pattern))) << name << "\n" << r.output;
    std::vector<double> v;
    for (size_t k = 1; k < c.size(); ++k) v.push_back(std::stod(c[k].str()));
    v.resize(6, std::nan(""));
    return v;
  };
  const auto soMoments = momentLine("static optimisation"), eaMoments = momentLine("EMG-assisted");
  EXPECT_NEAR(soMoments[0], scores["hip_flexion_r_moment"][0], 6e-4);
  EXPECT_NEAR(soMoments[3], scores["knee_angle_r_moment"][2], 6e-3);
  const char* joints[] = {"hip", "knee", "ankle"};
  for (int k = 0; k < 3; ++k) {
    MYOKNEE_FIGURE(std::string("emg_assisted_") + joints[k] + "_moment_r2", eaMoments[2 * k]);
    MYOKNEE_FIGURE(std::string("emg_assisted_") + joints[k] + "_moment_rmse", eaMoments[2 * k + 1]);
  }
  EXPECT_GT(eaMoments[0], 0.997);  // hip 0.999 / 0.46 N·m
  EXPECT_LT(eaMoments[1], 0.5);
  EXPECT_GT(eaMoments[2], 0.985);  // knee 0.990 / 0.98 N·m
  EXPECT_LT(eaMoments[3], 1.1);
  EXPECT_NEAR(eaMoments[4], 0.064, 0.03);
  EXPECT_NEAR(eaMoments[5], 8.36, 0.2);
  // The explanation: the knee follows normal gait, its extension moment in stance (loading response).
  std::smatch ext;
  ASSERT_TRUE(std::regex_search(r.output, ext, std::regex(R"(extension moment in stance peaks at (\d+) N·m \(([0-9.]+) s\))"))) << r.output;
  EXPECT_EQ(ext[1].str(), "17");
  EXPECT_EQ(ext[2].str(), "0.16");
  EXPECT_EQ(r.output.find("flexes under load"), std::string::npos) << r.output;
  // COMAK on the 12-DoF knee: every frame converged (some after a retry), the secondary reserves
  // idle, its contact peaks as printed and in its file, the patellofemoral contact.
  std::smatch cm;
  ASSERT_TRUE(std::regex_search(r.output, cm, std::regex(R"(COMAK on a 12-DoF knee \(10 muscles; 11 secondary coordinates solved with them, held by contact and 7 ligaments\):\s+(\d+)/(\d+) frames converged \((\d+) after a retry\), [0-9]+ ms a frame; largest reserve ([0-9.]+) N·m or N)")))
      << r.output;
  EXPECT_EQ(cm[1].str(), "101");
  EXPECT_EQ(cm[2].str(), "101");
  MYOKNEE_FIGURE("comak_frames_converged", std::stod(cm[1].str()));
  MYOKNEE_FIGURE("comak_frames_retried", std::stod(cm[3].str()));
  EXPECT_LE(std::stoi(cm[3].str()), 12);  // 8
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
  for (const char* f : {"demo_comak_values.sto", "demo_comak_activation.sto", "demo_comak_force.sto", "demo_comak_contact.sto",
                        "demo_comak_ligaments.sto"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  {
    std::string pattern = "COMAK, 12-DoF knee:\\s+";
    for (const char* part : {"total", "medial", "lateral"})
      pattern += std::string(part) + " " + number + " / " + number + " N \\(" + number + " / " + number + " BW\\),? ?";
    pattern += "\\s+patellofemoral " + number + " / " + number + " N";
    std::smatch c;
    ASSERT_TRUE(std::regex_search(r.output, c, std::regex(pattern))) << r.output;
    // Near what is achieved (±2 %, at least 5 N): total 788 / 949, medial 697 / 543, lateral 160 / 496,
    // patellofemoral 278 / 237 N.
    const char* names[] = {"total", "medial", "lateral", "patellofemoral"};
    const double expected[4][2] = {{788, 949}, {697, 543}, {160, 496}, {278, 237}};
    const int group[4] = {1, 5, 9, 13};
    for (int k = 0; k < 4; ++k)
      for (int p = 0; p < 2; ++p) {
        const double v = std::stod(c[group[k] + p].str());
        MYOKNEE_FIGURE(std::string("comak_contact_") + names[k] + (p == 0 ? "_first_peak" : "_second_peak"), v);
        EXPECT_NEAR(v, expected[k][p], std::max(5.0, 0.02 * expected[k][p])) << names[k] << " peak " << p + 1;
      }
    const auto t = myoknee::io::readSto((out / "demo_comak_knee_contact_forces.sto").string());
    ASSERT_EQ(t.rows(), 101);
    double stanceMax = 0;
    for (Eigen::Index f = 0; f < t.rows(); ++f)
      if (t.time[static_cast<size_t>(f)] <= 0.6 + 1e-9) stanceMax = std::max(stanceMax, t.data(f, t.requireColumn("total")));
    EXPECT_NEAR(stanceMax, std::max(std::stod(c[1].str()), std::stod(c[2].str())), 0.5);
  }
  // Its explanation names the patellar tendon against the quadriceps and the gastrocnemius / soleus split.
  std::smatch why;
  ASSERT_TRUE(std::regex_search(r.output, why, std::regex(R"(\((\d+) N of tendon for (\d+) N of quadriceps at the first peak)"))) << r.output;
  EXPECT_GT(std::stod(why[1].str()), std::stod(why[2].str()));  // 518 N for 400 N
  MYOKNEE_FIGURE("comak_patellar_tendon_first_peak", std::stod(why[1].str()));
  MYOKNEE_FIGURE("comak_quadriceps_first_peak", std::stod(why[2].str()));
  // The EMG scores stay in the CSV files, not on the screen.
  EXPECT_EQ(r.output.find("activation vs synthetic EMG:"), std::string::npos) << r.output;
  const RunResult again = runCli(dir, {"demo", "--out", out.string()});
  EXPECT_EQ(again.exitCode, 2);
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos) << again.output;
}

