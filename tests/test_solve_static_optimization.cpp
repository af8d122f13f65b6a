// Static optimisation against OpenSim 3.3 (issue 4, ps/reference-opensim): activations of the
// knee-spanning left muscles on ps GC5 with the reference's IK and ground reaction forces.
#include "myoknee/io/external_loads.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/solve/static_optimization.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace myoknee;

namespace {

const char* kKneeMuscles[] = {"bflh_l", "bfsh_l", "gaslat_l", "gasmed_l", "grac_l", "recfem_l", "sart_l",
                              "semimem_l", "semiten_l", "tfl_l", "vasint_l", "vaslat_l", "vasmed_l"};

/// R² = 1 − Σ(ours − ref)² / Σ(ref − mean ref)² over the reference rows found in `ours` (±1e-6 s).
/// Also gives the largest |ours − ref| in `maxAbs`.
double rSquared(const io::Table& ours, const io::Table& ref, const std::string& label, double& maxAbs) {
  const int co = ours.column(label), cr = ref.column(label);
  if (co < 0 || cr < 0) return NAN;
  std::vector<double> o, r;
  for (Eigen::Index i = 0; i < ref.rows(); ++i) {
    auto it = std::lower_bound(ours.time.begin(), ours.time.end(), ref.time[i] - 1e-6);
    if (it == ours.time.end() || std::abs(*it - ref.time[i]) > 1e-6) continue;
    o.push_back(ours.data(it - ours.time.begin(), co));
    r.push_back(ref.data(i, cr));
  }
  double mean = 0;
  for (double v : r) mean += v;
  mean /= static_cast<double>(r.size());
  double res = 0, tot = 0;
  maxAbs = 0;
  for (size_t i = 0; i < r.size(); ++i) maxAbs = std::max(maxAbs, std::abs(o[i] - r[i]));
  for (size_t i = 0; i < r.size(); ++i) res += (o[i] - r[i]) * (o[i] - r[i]), tot += (r[i] - mean) * (r[i] - mean);
  return 1 - res / tot;
}

struct SoRun {
  solve::StaticOptimizationResult result;
  int optimal = 0;
  double worstMomentError = 0, worstKkt = 0;
  int maxIterations = 0;
};

SoRun runTrial(const model::Model& model, const std::string& trial, const io::Table& ref, solve::MuscleForceConvention conv,
             bool subtractPassive) {
  const io::Table ik = io::readSto(test::dataPath("ps/ik/PS_ngait_og_" + trial + "_kinematics.mot"));
  const io::ExternalLoads ext = io::readExternalLoads(test::dataPath("ps/grf/PS_ngait_og_" + trial + "_External_Forces.xml"),
                                                      test::dataPath("ps/grf/PS_ngait_og_" + trial + "_kinetics.mot"));
  const mechanics::ExternalLoadSet loads(model, ext);
  solve::StaticOptimizationSettings s;
  s.trial.lowpassCutoff = 6;
  s.trial.startTime = ref.time.front() - 1e-6;
  s.trial.endTime = ref.time.back() + 1e-6;
  s.convention = conv;
  s.subtractPassive = subtractPassive;
  SoRun run;
  run.result = solve::runStaticOptimizationTrial(model, ik, &loads, s);
  for (const auto& f : run.result.frames) {
    if (f.status != solve::QPStatus::Optimal) {
      std::printf("  %s frame t = %.6f: %s, KKT residual %.3g\n", trial.c_str(), f.time, solve::toString(f.status).c_str(),
                  f.kktResidual);
      continue;
    }
    ++run.optimal;
    run.worstMomentError = std::max(run.worstMomentError, f.maxMomentError);
    run.worstKkt = std::max(run.worstKkt, f.kktResidual);
    run.maxIterations = std::max(run.maxIterations, f.iterations);
  }
  return run;
}

}  // namespace

TEST(StaticOptimization, PsAgainstOpenSim33) {
  MYOKNEE_REQUIRE_DATA("ps/reference-opensim/PS_ngait_og_ss3_StaticOptimization_activation.sto");
  const auto model = model::compile(io::readOsim(test::dataPath("ps/models/GC5.osim")));
  for (const std::string trial : {"ss1", "ss3"}) {
    const io::Table ref =
        io::readSto(test::dataPath("ps/reference-opensim/PS_ngait_og_" + trial + "_StaticOptimization_activation.sto"));
    struct Variant {
      const char* name;
      const char* key;
      solve::MuscleForceConvention conv;
      bool passive;
    };
    const Variant variants[] = {{"fibre (3.3)", "fibre", solve::MuscleForceConvention::FibreForceOpenSim33, false},
                                {"tendon ·cos α", "tendon", solve::MuscleForceConvention::TendonForce, false},
                                {"fibre − passive", "fibre_passive", solve::MuscleForceConvention::FibreForceOpenSim33, true},
                                {"tendon − passive", "tendon_passive", solve::MuscleForceConvention::TendonForce, true}};
    // The bound that tells the conventions apart: the worst knee-muscle R² and the largest |Δa| of
    // the knee muscles. OpenSim 3.3's convention (fibre force, passive not subtracted) passes it
    // (ss1 0.9786 / 0.007, ss3 0.9886 / 0.006); the tendon force (·cos α) fails it (0.9759 / 0.040,
    // 0.9862 / 0.020), and so do both with the passive moments subtracted.
    const double r2Bound = trial == "ss1" ? 0.977 : 0.987, deltaBound = 0.012;
    for (size_t vi = 0; vi < 4; ++vi) {
      const Variant& v = variants[vi];
      const std::string key = trial + "_" + v.key;
      const SoRun run = runTrial(*model, trial, ref, v.conv, v.passive);
      const auto& frames = run.result.frames;
      std::printf("%s %-16s: %d/%zu frames optimal, max iterations %d, worst KKT %.3g, worst |Ax − τ| %.3g\n",
                  trial.c_str(), v.name, run.optimal, frames.size(), run.maxIterations, run.worstKkt,
                  run.worstMomentError);
      double worst = 1, secondWorst = 1, worstDelta = 0;
      std::string worstName;
      std::printf("  R²:");
      for (const char* mu : kKneeMuscles) {
        double maxAbs = 0;
        const double r2 = rSquared(run.result.activation, ref, mu, maxAbs);
        std::printf(" %s %.4f (max |Δa| %.3f)", mu, r2, maxAbs);
        if (r2 < worst) secondWorst = worst, worst = r2, worstName = mu;
        else if (r2 < secondWorst) secondWorst = r2;
        worstDelta = std::max(worstDelta, maxAbs);
      }
      std::printf("\n  worst %s %.4f (the others ≥ %.4f), largest max |Δa| %.3f; separating bound R² > %.3f and |Δa| < %.3f: %s\n",
                  worstName.c_str(), worst, secondWorst, worstDelta, r2Bound, deltaBound,
                  worst > r2Bound && worstDelta < deltaBound ? "passes" : "fails");
      MYOKNEE_FIGURE(key + "_worst_knee_r2", worst);
      MYOKNEE_FIGURE(key + "_other_knee_r2", secondWorst);
      MYOKNEE_FIGURE(key + "_worst_knee_max_delta_a", worstDelta);
      MYOKNEE_FIGURE(key + "_optimal", run.optimal);
      MYOKNEE_FIGURE(key + "_max_iterations", run.maxIterations);
      MYOKNEE_FIGURE(key + "_worst_kkt", run.worstKkt);
      MYOKNEE_FIGURE(key + "_worst_moment_error", run.worstMomentError);
      if (vi == 0) {
        EXPECT_EQ(worstName, "grac_l");
        EXPECT_GT(worst, r2Bound);
        EXPECT_LT(worstDelta, deltaBound);
        EXPECT_GT(secondWorst, 0.995);  // 0.997 (ss1) / 0.996 (ss3)
      } else {
        EXPECT_FALSE(worst > r2Bound && worstDelta < deltaBound) << v.name << " would pass the bound";
      }
      // Printed only: every column of the reference (all muscles and the reserve actuators).
      double worstAll = 1, worstAbs = 0;
      std::string worstAllName, worstAbsName;
      for (const std::string& label : ref.labels) {
        double maxAbs = 0;
        const double r2 = rSquared(run.result.activation, ref, label, maxAbs);
        if (std::isnan(r2)) continue;
        if (r2 < worstAll) worstAll = r2, worstAllName = label;
        if (maxAbs > worstAbs) worstAbs = maxAbs, worstAbsName = label;
      }
      std::printf("  all %zu columns: worst R² %s %.4f, worst max |Δ| %s %.4f\n", ref.labels.size(),
                  worstAllName.c_str(), worstAll, worstAbsName.c_str(), worstAbs);
      // Asserted: the frames cover the reference, every frame is optimal, every frame meets τ.
      // Achieved: KKT and |Ax − τ| ≤ 6e-13 without, ≤ 6.5e-11 with the passive moments subtracted.
      EXPECT_EQ(frames.size(), static_cast<size_t>(ref.rows()));
      EXPECT_EQ(run.optimal, static_cast<int>(frames.size())) << v.name;
      EXPECT_LT(run.worstMomentError, v.passive ? 3e-10 : 3e-12);
      EXPECT_LT(run.worstKkt, v.passive ? 3e-10 : 3e-12);
      EXPECT_LE(run.maxIterations, 90);
    }
  }
}

TEST(StaticOptimization, PsWarmStartEqualsColdStart) {
  MYOKNEE_REQUIRE_DATA("ps/ik/PS_ngait_og_ss1_kinematics.mot");
  const auto model = model::compile(io::readOsim(test::dataPath("ps/models/GC5.osim")));
  const io::Table ik = io::readSto(test::dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot"));
  const io::ExternalLoads ext = io::readExternalLoads(test::dataPath("ps/grf/PS_ngait_og_ss1_External_Forces.xml"),
                                                      test::dataPath("ps/grf/PS_ngait_og_ss1_kinetics.mot"));
  const mechanics::ExternalLoadSet loads(*model, ext);
  solve::StaticOptimizationSettings s;
  s.warmStart = false;
  const auto cold = solve::runStaticOptimizationTrial(*model, ik, &loads, s);
  s.warmStart = true;
  const auto warm = solve::runStaticOptimizationTrial(*model, ik, &loads, s);
  ASSERT_EQ(cold.frames.size(), warm.frames.size());
  long itCold = 0, itWarm = 0;
  int maxCold = 0, maxWarm = 0;
  for (size_t f = 0; f < warm.frames.size(); ++f) {
    ASSERT_EQ(cold.frames[f].status, solve::QPStatus::Optimal) << f;
    ASSERT_EQ(warm.frames[f].status, solve::QPStatus::Optimal) << f;
    itCold += cold.frames[f].iterations, itWarm += warm.frames[f].iterations;
    maxCold = std::max(maxCold, cold.frames[f].iterations), maxWarm = std::max(maxWarm, warm.frames[f].iterations);
  }
  const double diff = (warm.activation.data - cold.activation.data).cwiseAbs().maxCoeff();
  std::printf("ps ss1 SO, %zu frames: active-set changes cold %ld (max %d a frame), warm %ld (max %d); max |a_warm - a_cold| %.2e\n",
              warm.frames.size(), itCold, maxCold, itWarm, maxWarm, diff);
  MYOKNEE_FIGURE("cold_changes", itCold);
  MYOKNEE_FIGURE("cold_max_changes", maxCold);
  MYOKNEE_FIGURE("warm_changes", itWarm);
  MYOKNEE_FIGURE("warm_max_changes", maxWarm);
  MYOKNEE_FIGURE("max_difference", diff);
  EXPECT_LT(diff, 1e-14);            // achieved 1.8e-15
  EXPECT_LT(10 * itWarm, itCold);    // 397 against 7981
}
