// `myoknee run --c3d`: one trial straight from its .c3d (IK of the markers, the force plates on the
// feet they load, EMG from the analog channels, the window from the events), on ps ss1 against the
// same run from the upstream study's own IK and GRF files, and the bad input the route rejects.
#include "cli_runner.h"
#include "figures.h"
#include "myoknee/io/score_table.h"
#include "myoknee/io/table.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

namespace fs = std::filesystem;
using myoknee::test::dataPath;
using myoknee::test::RunResult;
using myoknee::test::runCli;
using myoknee::test::tempDir;

namespace {

double scoreOf(const fs::path& folder, const std::string& quantity, const std::string& item, const std::string& metric) {
  for (const auto& r : myoknee::io::readScoreTable((folder / "scores.csv").string()).rows)
    if (r.quantity == quantity && r.item == item && r.window == "whole" && r.metric == metric) return r.value;
  ADD_FAILURE() << "no score " << quantity << " " << item << " " << metric << " in " << folder;
  return std::nan("");
}

}  // namespace

// Over the upstream IK file's frames (618–749 of the c3d, whose first frame is 611: 7/120 s to
// 1.15 s in the .c3d route's time), SO 1-DoF from the .c3d alone against eTibia, beside the same
// run from ps/ik + ps/grf.
TEST(CliRunC3d, PsSs1FromTheC3dAloneBesideTheUpstreamIkAndGrfFiles) {
  MYOKNEE_REQUIRE_DATA("ps/etibia/PS_ngait_og_ss1_etibia.sto");
  const fs::path dir = tempDir("cli-run-c3d");
  const std::string ps = dataPath("ps");
  const RunResult c = runCli(dir, {"run", "--model", ps + "/models/GC5.osim", "--c3d", ps + "/c3d/PS_ngait_og_ss1.c3d", "--rotate=-x,z,y",
                                   "--start", "0.058333", "--end", "1.15", "--solver", "so", "--knee-joint", "walker_knee_l", "--body-weight", "735.75",
                                   "--contact-reference", ps + "/etibia/PS_ngait_og_ss1_etibia.sto", "--out", (dir / "c3d").string()});
  ASSERT_EQ(c.exitCode, 0) << c.output;
  EXPECT_NE(c.output.find("inverse kinematics of 145 frames (36 markers tracked, weight 1), 0 not converged"), std::string::npos) << c.output;
  EXPECT_NE(c.output.find("force plate 1 applied to the left foot (calcn_l)"), std::string::npos) << c.output;
  const RunResult f = runCli(dir, {"run", "--model", ps + "/models/GC5.osim", "--coordinates", ps + "/ik/PS_ngait_og_ss1_kinematics.mot",
                                   "--external-loads", ps + "/grf/PS_ngait_og_ss1_External_Forces.xml", "--grf",
                                   ps + "/grf/PS_ngait_og_ss1_kinetics.mot", "--solver", "so", "--knee-joint", "walker_knee_l",
                                   "--body-weight", "735.75", "--contact-reference", ps + "/etibia/PS_ngait_og_ss1_etibia.sto", "--out",
                                   (dir / "files").string()});
  ASSERT_EQ(f.exitCode, 0) << f.output;

  // The IK it wrote against the upstream IK (OpenSim 3.3's, with its own marker weights).
  const myoknee::io::Table ours = myoknee::io::readSto((dir / "c3d" / "inverse_kinematics.mot").string());
  const myoknee::io::Table theirs = myoknee::io::readSto(ps + "/ik/PS_ngait_og_ss1_kinematics.mot");
  double ss = 0, worst = 0;
  int n = 0;
  const double offset = 7.0 / 120;  // c3d frame 618 in the .c3d route's time
  for (Eigen::Index i = 0; i < theirs.rows(); ++i) {
    const double t = theirs.time[static_cast<size_t>(i)] + offset;
    Eigen::Index j = 0;
    while (j + 1 < ours.rows() && std::abs(ours.time[static_cast<size_t>(j)] - t) > 1e-6) ++j;
    ASSERT_LT(std::abs(ours.time[static_cast<size_t>(j)] - t), 1e-6) << "no IK row at " << t;
    const double d = ours.data(j, ours.requireColumn("knee_angle_l")) - theirs.data(i, theirs.requireColumn("knee_angle_l"));
    ss += d * d;
    worst = std::max(worst, std::abs(d));
    ++n;
  }
  const double kneeRms = std::sqrt(ss / n);
  const double fromC3d = scoreOf(dir / "c3d", "contact_force", "total", "rmse_bw");
  const double fromFiles = scoreOf(dir / "files", "contact_force", "total", "rmse_bw");
  std::printf("ps ss1 c3d frames 618–749: knee_angle_l ours − upstream IK RMS %.2f°, max %.2f° (%d frames); SO contact RMSE from the .c3d %.3f BW "
              "(medial %.3f, lateral %.3f), from ps/ik + ps/grf %.3f BW\n",
              kneeRms, worst, n, fromC3d, scoreOf(dir / "c3d", "contact_force", "medial", "rmse_bw"),
              scoreOf(dir / "c3d", "contact_force", "lateral", "rmse_bw"), fromFiles);
  MYOKNEE_FIGURE("knee_angle_rms_deg", kneeRms);
  MYOKNEE_FIGURE("contact_total_rmse_bw", fromC3d);
  MYOKNEE_FIGURE("contact_medial_rmse_bw", scoreOf(dir / "c3d", "contact_force", "medial", "rmse_bw"));
  MYOKNEE_FIGURE("contact_lateral_rmse_bw", scoreOf(dir / "c3d", "contact_force", "lateral", "rmse_bw"));
  EXPECT_EQ(n, 132);
  EXPECT_NEAR(fromC3d, 0.269, 0.002);
  EXPECT_NEAR(kneeRms, 0.64, 0.02);  // degrees: our IK (36 markers, weight 1) against OpenSim 3.3 with its own weights
  EXPECT_NEAR(fromFiles, 0.309, 0.002);
}

TEST(CliRunC3d, BadInputExitsTwoAndWritesNothing) {
  MYOKNEE_REQUIRE_DATA("ps/c3d/PS_ngait_og_ss1.c3d");
  const fs::path dir = tempDir("cli-run-c3d-bad");
  const std::string ps = dataPath("ps");
  struct Case {
    std::vector<std::string> extra;
    std::string expect;
  };
  const Case cases[] = {
      {{"--c3d", ps + "/c3d/PS_ngait_og_ss1.c3d", "--coordinates", ps + "/ik/PS_ngait_og_ss1_kinematics.mot"}, "either --coordinates"},
      {{}, "either --coordinates"},
      {{"--c3d", ps + "/c3d/PS_ngait_og_ss1.c3d", "--emg", ps + "/c3d/PS_ngait_og_ss1.c3d", "--c3d-frame-at-zero", "618"}, "holds the whole trial"},
      {{"--c3d", ps + "/c3d/PS_ngait_og_ss1.c3d", "--rotate", "x,y"}, "x,y"},
      {{"--c3d", ps + "/c3d/PS_ngait_og_ss1.c3d", "--plate-feet", "4=left"}, "a plate from 1 to 3 (got 4)"},
      {{"--c3d", ps + "/c3d/PS_ngait_og_ss1.c3d", "--plate-feet", "1=up"}, "--plate-feet '1=up'"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args{"run", "--model", ps + "/models/GC5.osim", "--solver", "so", "--knee-joint", "walker_knee_l",
                                  "--body-weight", "735.75", "--out", (dir / "out").string()};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    const RunResult r = myoknee::test::runCliVector(dir, args);
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out"));
  }
}
