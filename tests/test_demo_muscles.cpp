// The demo leg's muscles act as their anatomy says, and static optimisation on the demo trial:
// warm start equals cold start, volume weighting, and moments the muscles cannot produce are
// reported (status, reserves), not hidden.
#include "myoknee/demo/demo_model.h"
#include "myoknee/model/data.h"
#include "myoknee/muscle/path_trial.h"
#include "myoknee/solve/static_optimization.h"
#include "myoknee/study/neural_scores.h"
#include "figures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace myoknee;

namespace {

std::shared_ptr<const model::Model> demoModel(bool flexionReserves = true) {
  model::ModelSpec spec = demo::makeDemoLegSpec();
  demo::addDemoMuscles(spec);
  if (!flexionReserves)
    for (auto& a : spec.actuators)
      if (a.optimalForce == 1) a.appliesForce = false;
  return model::compile(spec);
}

double momentArm(const model::Model& model, const muscle::MusclePathTrial& t, const char* muscle, const char* coordinate) {
  const int c = model.findCoordinate(coordinate)->value;
  int j = 0;
  while (model.muscles()[j].name != muscle) ++j;
  for (size_t k = 0; k < t.coordinates.size(); ++k)
    if (t.coordinates[k].value == c) return t.momentArm[k](0, j);
  return 0;
}

}  // namespace

TEST(DemoMuscles, MomentArmsHaveTheirAnatomicalSigns) {
  // At 20° hip flexion, 30° knee flexion, ankle neutral (r = −dL/dq; flexion and dorsiflexion positive).
  const auto model = demoModel();
  model::Data data(*model);
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(1, model->numCoordinates());
  q(0, model->findCoordinate("pelvis_ty")->value) = 0.93;
  q(0, model->findCoordinate("hip_flexion_r")->value) = 0.35;
  q(0, model->findCoordinate("knee_angle_r")->value) = 0.52;
  const muscle::MusclePathTrial t = muscle::calcMusclePathTrial(*model, data, q, Eigen::MatrixXd(), true);
  struct Expect {
    const char *muscle, *coordinate;
    int sign;
  };
  const Expect expected[] = {{"glmax_r", "hip_flexion_r", -1},  {"iliopsoas_r", "hip_flexion_r", 1},
                             {"recfem_r", "hip_flexion_r", 1},  {"recfem_r", "knee_angle_r", -1},
                             {"vaslat_r", "knee_angle_r", -1},  {"vasmed_r", "knee_angle_r", -1},
                             {"bflh_r", "hip_flexion_r", -1},   {"bflh_r", "knee_angle_r", 1},
                             {"semimem_r", "knee_angle_r", 1},  {"gasmed_r", "knee_angle_r", 1},
                             {"gasmed_r", "ankle_angle_r", -1}, {"soleus_r", "ankle_angle_r", -1},
                             {"tibant_r", "ankle_angle_r", 1}};
  for (const Expect& e : expected) {
    const double r = momentArm(*model, t, e.muscle, e.coordinate);
    std::printf("  %-12s %-14s r = %+.1f mm\n", e.muscle, e.coordinate, 1e3 * r);
    EXPECT_GT(e.sign * r, 0.01) << e.muscle << " on " << e.coordinate;  // at least 1 cm, the right way
    EXPECT_LT(std::abs(r), 0.08) << e.muscle << " on " << e.coordinate;
  }
  // Muscles between pelvis and leg do not act on the pelvis' own coordinates.
  EXPECT_NEAR(momentArm(*model, t, "glmax_r", "pelvis_tilt"), 0, 1e-9);
}

TEST(DemoMuscles, StaticOptimisationWarmEqualsColdAndMeetsTheMoments) {
  const auto model = demoModel();
  const demo::DemoTrial trial = demo::makeDemoTrial(*model);
  const mechanics::ExternalLoadSet loads(*model, trial.loads);
  solve::StaticOptimizationSettings s;
  s.warmStart = false;
  const auto cold = solve::runStaticOptimizationTrial(*model, trial.coordinates, &loads, s);
  s.warmStart = true;
  const auto warm = solve::runStaticOptimizationTrial(*model, trial.coordinates, &loads, s);
  s.volumeWeighted = true;
  const auto volume = solve::runStaticOptimizationTrial(*model, trial.coordinates, &loads, s);
  int itCold = 0, itWarm = 0;
  double worstMoment = 0, worstKneeReserve = 0;
  const int kneeReserve = warm.force.column("reserve_knee_angle_r");
  for (size_t f = 0; f < warm.frames.size(); ++f) {
    ASSERT_EQ(cold.frames[f].status, solve::QPStatus::Optimal) << f;
    ASSERT_EQ(warm.frames[f].status, solve::QPStatus::Optimal) << f;
    ASSERT_EQ(volume.frames[f].status, solve::QPStatus::Optimal) << f;
    itCold += cold.frames[f].iterations;
    itWarm += warm.frames[f].iterations;
    worstMoment = std::max({worstMoment, warm.frames[f].maxMomentError, volume.frames[f].maxMomentError});
    worstKneeReserve = std::max(worstKneeReserve, std::abs(warm.force.data(static_cast<Eigen::Index>(f), kneeReserve)));
  }
  const double diff = (warm.activation.data - cold.activation.data).cwiseAbs().maxCoeff();
  const double volumeDiff = (volume.activation.data - warm.activation.data).cwiseAbs().maxCoeff();
  std::printf("demo SO, %zu frames: active-set changes cold %d, warm %d; max |a_warm - a_cold| %.2e; worst |Ax - tau| %.2e;\n"
              "  largest knee reserve %.3f N m; volume weighting changes activations by up to %.3f\n",
              warm.frames.size(), itCold, itWarm, diff, worstMoment, worstKneeReserve, volumeDiff);
  MYOKNEE_FIGURE("cold_changes", itCold);
  MYOKNEE_FIGURE("warm_changes", itWarm);
  MYOKNEE_FIGURE("max_difference", diff);
  MYOKNEE_FIGURE("worst_moment_error", worstMoment);
  MYOKNEE_FIGURE("volume_weighting_change", volumeDiff);
  EXPECT_LT(diff, 5e-12);         // 4.2e-16
  EXPECT_LT(worstMoment, 3e-10);  // 9.2e-14
  EXPECT_GT(volumeDiff, 0.12);    // the weights matter: 0.13
  // Weights are Fmax·l0 over their mean: they average 1.
  double mean = 0;
  for (double w : volume.muscleWeight) mean += w;
  MYOKNEE_FIGURE("mean_weight", mean / volume.muscleWeight.size());
  EXPECT_NEAR(mean / volume.muscleWeight.size(), 1.0, 1e-12);
  // Muscles, not the 1 N·m reserve, carry the knee moment (the largest knee reserve is 0.018 N·m):
  // their share against the target.
  const int knee = warm.muscleMoment.column("knee_angle_r_moment");
  ASSERT_GE(knee, 0);
  const study::FitScore share = study::calcFit(warm.muscleMoment.data.col(knee), warm.momentTarget.data.col(knee));
  std::printf("  knee: muscles' moment vs target R² %.3f, RMSE %.2f N m (peak target %.1f N m)\n", share.r2, share.rmse,
              warm.momentTarget.data.col(knee).cwiseAbs().maxCoeff());
  EXPECT_GT(share.r2, 0.9999);  // 1.000, RMSE 0.01 N·m
  EXPECT_LT(worstKneeReserve, 0.05);  // 0.018 N·m
}

TEST(DemoMuscles, MomentsTheMusclesCannotProduceAreReported) {
  // The ground reaction ×30: a knee moment beyond what the muscles can give at full activation.
  auto run = [](bool reserves) {
    const auto model = demoModel(reserves);
    demo::DemoTrial trial = demo::makeDemoTrial(*model);
    trial.loads.data.data.leftCols(3) *= 30;
    trial.loads.data.data.rightCols(3) *= 30;
    const mechanics::ExternalLoadSet loads(*model, trial.loads);
    return solve::runStaticOptimizationTrial(*model, trial.coordinates, &loads, solve::StaticOptimizationSettings{});
  };
  const auto without = run(false), with = run(true);
  int infeasible = 0, saturated = 0;
  double worstReserve = 0;
  std::string worstReserveName;
  for (size_t f = 0; f < without.frames.size(); ++f) {
    if (without.frames[f].status != solve::QPStatus::Infeasible) continue;
    ++infeasible;
    // With reserves the same frame is optimal, and the reserves say how much was missing.
    const auto& fr = with.frames[f];
    EXPECT_EQ(fr.status, solve::QPStatus::Optimal);
    EXPECT_LT(fr.maxMomentError, 1e-6);
    for (const char* r : {"reserve_hip_flexion_r", "reserve_knee_angle_r", "reserve_ankle_angle_r"}) {
      const double v = std::abs(with.force.data(static_cast<Eigen::Index>(f), with.force.column(r)));
      if (v > worstReserve) worstReserve = v, worstReserveName = r;
    }
    EXPECT_GE(fr.maxReserveColumn, 10);  // the largest actuator force is named (a pelvis residual here)
    saturated += (with.activation.data.row(static_cast<Eigen::Index>(f)).head(10).array() >= 1 - 1e-9).any() ? 1 : 0;
  }
  std::printf("GRF x30: %d of %zu frames infeasible without flexion reserves; with them optimal, %d with a muscle at a = 1, "
              "largest flexion reserve %.1f N m (%s)\n",
              infeasible, without.frames.size(), saturated, worstReserve, worstReserveName.c_str());
  MYOKNEE_FIGURE("infeasible", infeasible);
  MYOKNEE_FIGURE("frames", without.frames.size());
  MYOKNEE_FIGURE("saturated", saturated);
  MYOKNEE_FIGURE("largest_reserve", worstReserve);
  EXPECT_EQ(infeasible, 57);
  EXPECT_EQ(saturated, 57);
  EXPECT_NEAR(worstReserve, 634.7, 6);
  EXPECT_EQ(worstReserveName, "reserve_ankle_angle_r");
}

TEST(DemoMuscles, SyntheticEmgMapsChannelsToMuscles) {
  std::vector<double> t;
  for (int k = 0; k <= 100; ++k) t.push_back(0.01 * k);
  const demo::DemoEmg emg = demo::makeDemoEmg(t);
  const io::Table perMuscle = study::emgPerMuscle(emg.envelopes, emg.map);
  EXPECT_EQ(perMuscle.labels.size(), 8u);
  // Soleus peaks in mid-to-late stance (35 % of the cycle), tibialis anterior at heel strike.
  Eigen::Index kSol = 0, kTa = 0;
  perMuscle.data.col(perMuscle.column("soleus_r")).maxCoeff(&kSol);
  perMuscle.data.col(perMuscle.column("tibant_r")).maxCoeff(&kTa);
  EXPECT_EQ(kSol, 35);
  EXPECT_LE(kTa, 5);
  EXPECT_GT(perMuscle.data.minCoeff(), 0.0);
  EXPECT_LT(perMuscle.data.maxCoeff(), 1.0);
}
