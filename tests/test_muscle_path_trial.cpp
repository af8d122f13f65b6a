// Batch path stage over a trial, and the myoknee muscles command writing MuscleAnalysis files.
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/muscle/path.h"
#include "myoknee/muscle/path_trial.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>

using namespace myoknee;

TEST(MusclePathTrial, BatchEqualsPerFrameAndSpeedIsMinusRqdot) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const auto model = model::compile(io::readOsim(test::dataPath("dm-bouncy/model/P1_lenhart2015.osim")), model::CompileOptions::withoutContact());
  const Eigen::MatrixXd Q = mechanics::coordinatesFromTable(*model, io::readSto(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot")));
  const Eigen::MatrixXd q = Q.topRows(20);
  Eigen::MatrixXd qdot = Eigen::MatrixXd::Zero(q.rows(), q.cols());
  for (Eigen::Index f = 1; f + 1 < q.rows(); ++f) qdot.row(f) = (q.row(f + 1) - q.row(f - 1)) / 0.02;
  model::Data data(*model);
  const muscle::MusclePathTrial t = muscle::calcMusclePathTrial(*model, data, q, qdot, false);
  ASSERT_EQ(t.length.rows(), 20);
  ASSERT_EQ(t.length.cols(), 44);
  std::printf("lenhart2015: %zu coordinates spanned by its 44 muscles; a wrap active in %d of 20 frames\n",
              t.coordinates.size(), t.framesWithWrap);
  double maxSpeedErr = 0;
  for (Eigen::Index f = 0; f < q.rows(); ++f)
    for (int m = 0; m < 44; ++m) {
      double s = 0;
      for (size_t c = 0; c < t.coordinates.size(); ++c) s -= t.momentArm[c](f, m) * qdot(f, t.coordinates[c].value);
      maxSpeedErr = std::max(maxSpeedErr, std::abs(s - t.lengtheningSpeed(f, m)));
    }
  // Both come from the same segment directions, so this is an identity check of the batch.
  std::printf("max |v − (−Σ r q̇)| = %.3g m/s\n", maxSpeedErr);
  EXPECT_LT(maxSpeedErr, 1e-12);
  data.q = q.row(5).transpose();
  mechanics::applyCouplers(*model, data.q);
  mechanics::calcPositionKinematics(*model, data);
  muscle::calcPathState(*model, data, model->muscles()[7].path, false, data.pathState);
  EXPECT_DOUBLE_EQ(data.pathState.length, t.length(5, 7));
}

namespace {

/// True when the path has a PathWrap over an ellipsoid (OpenSim iterates its tangent points and
/// sums the surface curve in 1-mm chords; ours are exact, see muscle/wrap_ellipsoid.h).
bool wrapsAnEllipsoid(const model::Model& model, const muscle::GeometryPath& path) {
  for (const auto& w : path.wraps)
    if (model.wrapObjects()[static_cast<size_t>(w.object)].kind == muscle::WrapObject::Kind::Ellipsoid) return true;
  return false;
}

}  // namespace

TEST(MusclePathTrial, P1Lenhart2015EqualsOpenSim451MuscleAnalysis) {
  // OpenSim 4.5.1's MuscleAnalysis at the same prescribed, unfiltered kinematics (reference-opensim):
  // lengths and the moment arms about the 16 coordinates it reports, every muscle, every frame.
  const std::string dir = "dm-bouncy/reference-opensim/analyze_raw/";
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  MYOKNEE_REQUIRE_DATA(dir + "analyze_raw_MuscleAnalysis_Length.sto");
  const auto model = model::compile(io::readOsim(test::dataPath("dm-bouncy/model/P1_lenhart2015.osim")),
                                    model::CompileOptions::withoutContact());
  const Eigen::MatrixXd Q = mechanics::coordinatesFromTable(*model, io::readSto(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot")));
  model::Data data(*model);
  const muscle::MusclePathTrial t = muscle::calcMusclePathTrial(*model, data, Q, Eigen::MatrixXd(), true);
  const io::Table refLength = io::readSto(test::dataPath(dir + "analyze_raw_MuscleAnalysis_Length.sto"));
  ASSERT_EQ(refLength.rows(), Q.rows());
  const std::vector<std::string> coords{"knee_flex_r", "hip_flex_r", "hip_add_r", "hip_rot_r", "ankle_flex_r", "knee_add_r",
                                        "knee_rot_r",  "knee_tx_r",  "knee_ty_r", "knee_tz_r", "pf_flex_r",   "pf_rot_r",
                                        "pf_tilt_r",   "pf_tx_r",    "pf_ty_r",   "pf_tz_r"};
  std::vector<io::Table> refArm;
  for (const auto& c : coords) refArm.push_back(io::readSto(test::dataPath(dir + "analyze_raw_MuscleAnalysis_MomentArm_" + c + ".sto")));
  // Per muscle: signed length difference (ours − OpenSim) and worst moment-arm difference.
  double exactLength = 0, exactArm = 0, ellipsoidArm = 0, ellipsoidLengthMin = 0, ellipsoidLengthMax = 0;
  std::string worstArmMuscle;
  int ellipsoidMuscles = 0;
  for (size_t j = 0; j < model->muscles().size(); ++j) {
    const auto& mu = model->muscles()[j];
    const int col = refLength.requireColumn(mu.name);
    const bool ellipsoid = wrapsAnEllipsoid(*model, mu.path);
    ellipsoidMuscles += ellipsoid;
    double dMin = 0, dMax = 0, arm = 0;
    for (Eigen::Index f = 0; f < Q.rows(); ++f) {
      const double d = t.length(f, static_cast<Eigen::Index>(j)) - refLength.data(f, col);
      dMin = std::min(dMin, d);
      dMax = std::max(dMax, d);
      for (size_t c = 0; c < coords.size(); ++c) {
        const auto cid = model->requireCoordinate(coords[c], "test");
        double ours = 0;
        for (size_t pc = 0; pc < t.coordinates.size(); ++pc)
          if (t.coordinates[pc] == cid) ours = t.momentArm[pc](f, static_cast<Eigen::Index>(j));
        arm = std::max(arm, std::abs(ours - refArm[c].data(f, refArm[c].requireColumn(mu.name))));
      }
    }
    if (ellipsoid) {
      ellipsoidLengthMin = std::min(ellipsoidLengthMin, dMin);
      ellipsoidLengthMax = std::max(ellipsoidLengthMax, dMax);
      if (arm > ellipsoidArm) ellipsoidArm = arm, worstArmMuscle = mu.name;
      // OpenSim's chords are never longer than the surface curve: ours is at least OpenSim's.
      EXPECT_GT(dMin, -1e-9) << mu.name;
      EXPECT_LT(dMax, 3e-6) << mu.name;
      EXPECT_LT(arm, 6e-6) << mu.name;
    } else {
      exactLength = std::max({exactLength, -dMin, dMax});
      exactArm = std::max(exactArm, arm);
      EXPECT_LT(std::max(-dMin, dMax), 2e-10) << mu.name;
      EXPECT_LT(arm, 2e-10) << mu.name;
    }
  }
  std::printf("P1 muscles vs OpenSim 4.5.1, 97 frames, 16 coordinates: %d ellipsoid-wrapped muscles: length ours − OpenSim "
              "%.3g … %.3g m, moment arm %.3g m (%s); the other %d: length %.3g m, moment arm %.3g m\n",
              ellipsoidMuscles, ellipsoidLengthMin, ellipsoidLengthMax, ellipsoidArm, worstArmMuscle.c_str(),
              static_cast<int>(model->muscles().size()) - ellipsoidMuscles, exactLength, exactArm);
  MYOKNEE_FIGURE("ellipsoid_muscles", ellipsoidMuscles);
  MYOKNEE_FIGURE("ellipsoid_length_excess_m", ellipsoidLengthMax);
  MYOKNEE_FIGURE("ellipsoid_moment_arm_m", ellipsoidArm);
  MYOKNEE_FIGURE("other_length_m", exactLength);
  MYOKNEE_FIGURE("other_moment_arm_m", exactArm);
}

TEST(MusclesCommand, WritesMuscleAnalysisFiles) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const auto dir = test::tempDir("muscles-cli");
  const std::string cmd = std::string(MYOKNEE_CLI) + " muscles --model " + test::dataPath("ps/models/GC5.osim") +
                          " --coordinates " + test::dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot") + " --out " +
                          (dir / "ma").string() + " --prefix ss1 > " + (dir / "log.txt").string() + " 2>&1";
  int status = std::system(cmd.c_str());
  ASSERT_EQ(WEXITSTATUS(status), 0);
  const io::Table len = io::readSto((dir / "ma" / "ss1_MuscleAnalysis_Length.sto").string());
  const io::Table knee = io::readSto((dir / "ma" / "ss1_MuscleAnalysis_MomentArm_knee_angle_r.sto").string());
  EXPECT_EQ(len.labels.size(), 80u);
  EXPECT_GE(len.column("vasint_r"), 0);
  const int vas = knee.column("vasint_r"), bf = knee.column("bflh_r");
  ASSERT_GE(vas, 0);
  ASSERT_GE(bf, 0);
  // Knee extensor and flexor have opposite moment arms about knee_angle_r (OpenSim sign: extension −).
  std::printf("GC5 first frame: vasint_r knee moment arm %.4f m, bflh_r %.4f m, vasint_r length %.4f m\n",
              knee.data(0, vas), knee.data(0, bf), len.data(0, len.column("vasint_r")));
  EXPECT_LT(knee.data(0, vas) * knee.data(0, bf), 0);
  // A second run refuses to overwrite.
  status = std::system(cmd.c_str());
  EXPECT_NE(WEXITSTATUS(status), 0);
}
