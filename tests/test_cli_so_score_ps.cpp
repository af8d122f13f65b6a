// `myoknee so` and `myoknee score` on ps ss1, as docs/validation.md tells users to reproduce them:
// unweighted static optimisation against OpenSim 3.3's activations (every frame optimal, the six
// scored muscles within a fraction of a percent of activation), and the volume-weighted variant
// (not what the reference used: its scores are the weighting's effect).
#include "cli_runner.h"
#include "figures.h"
#include "myoknee/io/table.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using myoknee::test::dataPath;
using myoknee::test::readText;
using myoknee::test::RunResult;
using myoknee::test::runCli;
using myoknee::test::tempDir;

namespace {

const char* kColumns = "vasmed_l,vaslat_l,recfem_l,bflh_l,gasmed_l,semimem_l";

struct Score {
  int samples = 0;
  double rmse = 0, r2 = 0, pearson = 0;
};

/// Runs `myoknee so` (prefix `out` in `dir`) and `myoknee score` against OpenSim 3.3's activations;
/// returns the whole-series scores of the six columns, and the so run's output in `soOutput`.
std::map<std::string, Score> soAndScore(const fs::path& dir, const std::string& out, bool volumeWeighted, std::string& soOutput) {
  const std::string ps = dataPath("ps");
  const RunResult so =
      volumeWeighted
          ? runCli(dir, {"so", "--model", ps + "/models/GC5.osim", "--coordinates", ps + "/ik/PS_ngait_og_ss1_kinematics.mot",
                         "--external-loads", ps + "/grf/PS_ngait_og_ss1_External_Forces.xml", "--out", (dir / out).string(),
                         "--volume-weighted"})
          : runCli(dir, {"so", "--model", ps + "/models/GC5.osim", "--coordinates", ps + "/ik/PS_ngait_og_ss1_kinematics.mot",
                         "--external-loads", ps + "/grf/PS_ngait_og_ss1_External_Forces.xml", "--out", (dir / out).string()});
  soOutput = so.output;
  EXPECT_EQ(so.exitCode, 0) << so.output;
  const std::string csv = (dir / (out + "_scores.csv")).string();
  const RunResult score = runCli(dir, {"score", "--estimate", (dir / (out + "_StaticOptimization_activation.sto")).string(),
                                       "--reference", ps + "/reference-opensim/PS_ngait_og_ss1_StaticOptimization_activation.sto",
                                       "--columns", kColumns, "--out", csv});
  EXPECT_EQ(score.exitCode, 0) << score.output;
  std::printf("%s", score.output.c_str());
  std::map<std::string, Score> scores;
  std::istringstream in(readText(csv));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("estimate,reference,window,samples,rmse,r2,pearson_r2,", 0), 0u) << line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    if (f.size() < 7 || f[2] != "all") continue;
    scores[f[0]] = {std::stoi(f[3]), std::stod(f[4]), std::stod(f[5]), std::stod(f[6])};
  }
  return scores;
}

}  // namespace

TEST(CliSoScore, PsSs1ReproducesOpenSim33AndShowsTheVolumeWeighting) {
  MYOKNEE_REQUIRE_DATA("ps/reference-opensim/PS_ngait_og_ss1_StaticOptimization_activation.sto");
  const fs::path dir = tempDir("cli-so-score-ps");
  std::string output;

  // Unweighted (OpenSim's objective).
  const auto plain = soAndScore(dir, "ss1", false, output);
  EXPECT_NE(output.find("(132 frames, 0 not optimal)"), std::string::npos) << output;
  const auto status = myoknee::io::readSto((dir / "ss1_StaticOptimization_status.sto").string());
  const auto statusColumn = status.data.col(status.requireColumn("status"));
  const int optimal = static_cast<int>((statusColumn.array() == 0).count());
  MYOKNEE_FIGURE("frames_optimal", optimal);
  EXPECT_EQ(optimal, 132);  // every frame optimal
  ASSERT_EQ(plain.size(), 6u);
  double worstRmse = 0, worstR2 = 1;
  for (const auto& [name, s] : plain) {
    EXPECT_EQ(s.samples, 132) << name;
    worstRmse = std::max(worstRmse, s.rmse);
    worstR2 = std::min(worstR2, s.r2);
  }
  std::printf("unweighted: worst RMSE %.3g, worst R² %.5f over the six\n", worstRmse, worstR2);
  MYOKNEE_FIGURE("aligned_frames", plain.begin()->second.samples);
  MYOKNEE_FIGURE("unweighted_worst_rmse", worstRmse);
  MYOKNEE_FIGURE("unweighted_worst_r2", worstR2);
  EXPECT_LT(worstRmse, 0.0015);  // 0.00074 (gasmed_l)
  EXPECT_GT(worstR2, 0.9995);    // 0.99975 (bflh_l)

  // Volume weighted: not what the reference used, so the difference is the weighting's effect.
  const auto weighted = soAndScore(dir, "vw", true, output);
  EXPECT_NE(output.find("(132 frames, 0 not optimal)"), std::string::npos) << output;
  ASSERT_EQ(weighted.size(), 6u);
  // Achieved R² / Pearson R²: vasmed 0.542/0.970, vaslat 0.931/0.972, recfem 0.915/0.920,
  // bflh 0.834/0.933, gasmed 0.806/0.956, semimem 0.974/0.976 (RMSE 0.014–0.061).
  const std::map<std::string, std::pair<double, double>> achieved = {
      {"vasmed_l", {0.542, 0.970}}, {"vaslat_l", {0.931, 0.972}}, {"recfem_l", {0.915, 0.920}},
      {"bflh_l", {0.834, 0.933}},   {"gasmed_l", {0.806, 0.956}}, {"semimem_l", {0.974, 0.976}}};
  double lo = 1, hi = 0;
  for (const auto& [name, s] : weighted) {
    MYOKNEE_FIGURE("weighted_" + name + "_r2", s.r2);
    MYOKNEE_FIGURE("weighted_" + name + "_pearson_r2", s.pearson);
    lo = std::min(lo, s.rmse), hi = std::max(hi, s.rmse);
    ASSERT_EQ(achieved.count(name), 1u) << name;
    EXPECT_NEAR(s.r2, achieved.at(name).first, 0.01) << name;
    EXPECT_NEAR(s.pearson, achieved.at(name).second, 0.01) << name;
  }
  MYOKNEE_FIGURE("weighted_rmse_min", lo);
  MYOKNEE_FIGURE("weighted_rmse_max", hi);
}
