// The trial stage on P1_lenhart2015 (dm-bouncy), whose left knee, ankle and patella coordinates
// are Coupled in OpenSim 4's sense (their axes follow non-linear functions): their generalized
// forces are named `_force`, and every stage that consumes the trial must use them (id, so,
// emg-assisted, jcf), not look for a `_moment` column that does not exist.
#include "myoknee/error.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/opensim_labels.h"
#include "myoknee/io/osim.h"
#include "myoknee/mechanics/joint_reaction.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/solve/static_optimization.h"

#include "cli_runner.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace myoknee;

namespace {

struct P1 {
  std::unique_ptr<const model::Model> model;
  io::Table ik;
  std::unique_ptr<mechanics::ExternalLoadSet> loads;
};

P1 loadP1(bool withReserves) {
  P1 p;
  model::ModelSpec spec = io::readOsim(test::dataPath("dm-bouncy/model/P1_lenhart2015.osim"));
  if (withReserves) io::readActuatorForceSet(test::dataPath("dm-bouncy/model/lenhart2015_reserve_actuators.xml"), spec);
  p.model = model::compile(spec);
  p.ik = io::readSto(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot"));
  p.loads = std::make_unique<mechanics::ExternalLoadSet>(*p.model,
                                                          io::readExternalLoads(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_grf_Setup.xml")));
  return p;
}

}  // namespace

TEST(Trial, P1Lenhart2015CoupledCoordinatesKeepOpenSimsNamesAndTheirForces) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  MYOKNEE_REQUIRE_DATA("dm-bouncy/reference-opensim/inverse_dynamics_6Hz/inverse_dynamics_6Hz.sto");
  const P1 p = loadP1(false);
  const mechanics::Trial t = mechanics::prepareTrial(*p.model, p.ik, p.loads.get(), nullptr, mechanics::TrialSettings{});
  // OpenSim's own file names every column by its rule; ours names them the same, in model order.
  const io::Table ref = io::readSto(test::dataPath("dm-bouncy/reference-opensim/inverse_dynamics_6Hz/inverse_dynamics_6Hz.sto"));
  const io::Table id = mechanics::inverseDynamicsTable(*p.model, t);
  std::vector<std::string> ours = id.labels, theirs = ref.labels;
  std::sort(ours.begin(), ours.end());
  std::sort(theirs.begin(), theirs.end());
  EXPECT_EQ(ours, theirs);
  int coupled = 0;
  for (const auto& c : p.model->coordinates()) coupled += c.motionType == model::MotionType::Coupled ? 1 : 0;
  EXPECT_GE(coupled, 3);  // knee_flex_l, ankle_flex_l, the left patella
  // Every free coordinate's τ comes from its own column (no couplers in this model), Coupled ones included.
  const model::CoordinateId ankle = p.model->requireCoordinate("ankle_flex_l", "test");
  ASSERT_EQ(p.model->coordinate(ankle).motionType, model::MotionType::Coupled);
  const int row = t.freeRow[static_cast<size_t>(ankle.value)];
  ASSERT_GE(row, 0);
  EXPECT_EQ(io::generalizedForceLabel("ankle_flex_l", model::MotionType::Coupled), "ankle_flex_l_force");
  const Eigen::VectorXd tau = t.freeGeneralizedForce.col(row);
  const Eigen::VectorXd fromFile = ref.data.col(ref.requireColumn("ankle_flex_l_force"));
  ASSERT_EQ(tau.size(), fromFile.size());
  EXPECT_GT(tau.cwiseAbs().maxCoeff(), 10);  // not a dropped (zero) target
  EXPECT_LT((tau - fromFile).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(Trial, StaticOptimizationAndJointReactionOnP1Lenhart2015MeetTheCoupledTargets) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const P1 p = loadP1(true);
  const mechanics::Trial t = mechanics::prepareTrial(*p.model, p.ik, p.loads.get(), nullptr, mechanics::TrialSettings{});
  const solve::StaticOptimizationResult so = solve::solveStaticOptimization(*p.model, t, solve::StaticOptimizationSettings{});
  int optimal = 0;
  double worstMomentError = 0;
  for (const auto& f : so.frames) {
    optimal += f.status == solve::QPStatus::Optimal ? 1 : 0;
    worstMomentError = std::max(worstMomentError, f.maxMomentError);
  }
  // The ankle_flex_l target is its inverse-dynamics force (once silently zero: no `_moment` column).
  const int col = so.momentTarget.requireColumn("ankle_flex_l_force");
  const int row = t.freeRow[static_cast<size_t>(p.model->requireCoordinate("ankle_flex_l", "test").value)];
  EXPECT_LT((so.momentTarget.data.col(col) - t.freeGeneralizedForce.col(row)).cwiseAbs().maxCoeff(), 1e-12);
  std::printf("P1 SO with reserves: %d of %zu frames optimal, worst moment error %.3g\n", optimal, so.frames.size(),
              worstMomentError);
  EXPECT_EQ(optimal, static_cast<int>(so.frames.size()));
  EXPECT_LT(worstMomentError, 1e-6);

  // Joint reaction with those forces: nothing is left unexplained on any free coordinate, so the
  // Coupled ones were met too.
  mechanics::JointReactionTrialSettings js;
  js.joints = {"knee_l", "ankle_l", "hip_r"};
  io::Table forces = so.force;
  forces.source = "SO forces";
  const mechanics::JointReactionTrialResult jr = mechanics::runJointReactionTrial(*p.model, p.ik, p.loads.get(), forces, js);
  double worstResidual = 0;
  for (double r : jr.maxResidual) worstResidual = std::max(worstResidual, r);
  std::printf("P1 joint reaction with our SO forces: worst unexplained generalized force %.3g\n", worstResidual);
  EXPECT_TRUE(jr.actuatorsNotGiven.empty());
  EXPECT_LT(worstResidual, 1e-6);
}

TEST(Trial, EmgAssistedOnP1Lenhart2015WithDefaultCoordinatesRunsAndSaysWhatItLeavesOut) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const std::filesystem::path dir = test::tempDir("trial-emg-p1");
  const std::string d = test::dataPath("dm-bouncy/");
  const test::RunResult r =
      test::runCli(dir, {"emg-assisted", "--model", d + "model/P1_lenhart2015.osim", "--coordinates", d + "trial/DM_bouncy1_1_IK.mot",
                         "--external-loads", d + "trial/DM_bouncy1_1_grf_Setup.xml", "--emg", d + "trial/DM_bouncy1_1_emg.sto",
                         "--map", d + "trial/emg_to_muscle_map.csv", "--end", "0.2", "--out", (dir / "out").string()});
  // Exit 0, or 1 when a frame did not converge; never the old "missing column 'knee_flex_l_moment'".
  EXPECT_TRUE(r.exitCode == 0 || r.exitCode == 1) << r.output;
  EXPECT_EQ(r.output.find("missing column"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not tracked, no muscle spans them"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not tracked, secondary knee coordinates"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("knee_ty_r"), std::string::npos) << r.output;
  const io::Table moments = io::readSto((dir / "out" / "emg_assisted_moments.sto").string());
  for (const char* c : {"hip_flex_r_moment", "knee_flex_r_moment", "ankle_flex_r_moment"}) EXPECT_GE(moments.column(c), 0) << c;
  EXPECT_LT(moments.column("knee_ty_r_force"), 0);
}

TEST(Trial, EmgOutsideItsRangeOrNamingNoMuscleIsAnInputError) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const P1 p = loadP1(false);
  mechanics::TrialSettings s;
  s.inverseDynamics = s.musclePaths = false;
  io::Table emg;
  emg.source = "emg.sto";
  emg.labels = {"no_such_muscle"};
  emg.time = p.ik.time;
  emg.data = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(emg.time.size()), 1, 0.5);
  test::expectInputError([&] { mechanics::prepareTrial(*p.model, p.ik, nullptr, &emg, s); }, {"emg.sto", "no_such_muscle", "muscle"});
  emg.labels = {"vasmed_r"};
  emg.data(3, 0) = 1.5;
  test::expectInputError([&] { mechanics::prepareTrial(*p.model, p.ik, nullptr, &emg, s); }, {"emg.sto", "vasmed_r", "[0, 1]"});
  emg.data(3, 0) = 0.5;
  for (double& t : emg.time) t += 0.5;  // starts half a second late
  test::expectInputError([&] { mechanics::prepareTrial(*p.model, p.ik, nullptr, &emg, s); }, {"emg.sto", "electromechanical delay"});
}
