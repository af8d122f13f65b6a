// Rigid-tendon Millard force against OpenSim 3.3 static optimisation (issue 3, ps/reference-opensim):
// with the reference activations and our force at the IK kinematics (6 Hz low-pass and quintic
// splines as OpenSim's AnalyzeTool does), the reference muscle forces are reproduced.
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/muscle/millard_curves.h"
#include "myoknee/muscle/path_trial.h"
#include "myoknee/muscle/rigid_tendon.h"
#include "myoknee/signal/opensim_filter.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

using namespace myoknee;

namespace {

struct MuscleError {
  std::string name;
  int frames = 0;  // frames with a > 0.02
  double medianActive = 0, maxActive = 0;    // force = a·Fmax·fL·fV·cos α
  double medianPassive = 0, maxPassive = 0;  // force = a·Fmax·fL·fV·cos α + Fmax·fPE·cos α
  double medianNoFv = 0, maxNoFv = 0;        // force = a·Fmax·fL·cos α (isometric)
  double medianFibre = 0, maxFibre = 0;      // force = a·Fmax·fL·fV (fibre force, not projected on the tendon)
  double medianRatioTendon = 0;  // F_ref / (a·Fmax·fL·fV·cos α)
  double medianInvCos = 0;       // 1 / cos α
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<MuscleError> compareTrial(const model::Model& model, const std::string& trial) {
  const io::Table ik = io::readSto(test::dataPath("ps/ik/PS_ngait_og_" + trial + "_kinematics.mot"));
  const std::string ref = "ps/reference-opensim/PS_ngait_og_" + trial + "_StaticOptimization_";
  const io::Table act = io::readSto(test::dataPath(ref + "activation.sto"));
  const io::Table force = io::readSto(test::dataPath(ref + "force.sto"));
  EXPECT_EQ(act.time.size(), force.time.size());

  // q, q̇ at the reference times (the first is −2.2e-7 s, inside the padded spline range).
  const Eigen::MatrixXd Q = mechanics::coordinatesFromTable(model, ik);
  const signal::SplinedKinematics k = signal::splineKinematicsLikeOpenSim(ik.time, Q, 6.0, act.time);
  model::Data data(model);
  const muscle::MusclePathTrial paths = muscle::calcMusclePathTrial(model, data, k.q, k.qdot);

  std::vector<MuscleError> out;
  const auto& muscles = model.muscles();
  for (size_t m = 0; m < muscles.size(); ++m) {
    const model::Muscle& mu = muscles[m];
    const int ca = act.column(mu.name), cf = force.column(mu.name);
    if (ca < 0 || cf < 0) continue;
    const muscle::MillardCurves curves = muscle::buildMillardCurves(mu.curveParameters, mu.name);
    const muscle::RigidTendonMuscle p = muscle::rigidTendonMuscle(mu);
    std::vector<double> eA, eP, eN, eF, ratio, invCos;
    for (Eigen::Index f = 0; f < force.rows(); ++f) {
      const double a = act.data(f, ca), Fref = force.data(f, cf);
      if (a <= 0.02) continue;
      const muscle::RigidTendonState s = muscle::rigidTendonState(curves, p, paths.length(f, static_cast<Eigen::Index>(m)),
                                                                  paths.lengtheningSpeed(f, static_cast<Eigen::Index>(m)));
      eA.push_back(std::abs(muscle::rigidTendonForce(s, a, false) - Fref) / std::abs(Fref));
      eP.push_back(std::abs(muscle::rigidTendonForce(s, a, true) - Fref) / std::abs(Fref));
      eF.push_back(std::abs(a * s.activeForcePerActivation / s.cosPennation - Fref) / std::abs(Fref));
      eN.push_back(std::abs(a * s.activeForcePerActivation / s.forceVelocity - Fref) / std::abs(Fref));
      ratio.push_back(Fref / muscle::rigidTendonForce(s, a, false));
      invCos.push_back(1 / s.cosPennation);
    }
    MuscleError e;
    e.name = mu.name;
    e.frames = static_cast<int>(eA.size());
    if (!eA.empty()) {
      e.medianActive = median(eA), e.maxActive = *std::max_element(eA.begin(), eA.end());
      e.medianPassive = median(eP), e.maxPassive = *std::max_element(eP.begin(), eP.end());
      e.medianFibre = median(eF), e.maxFibre = *std::max_element(eF.begin(), eF.end());
      e.medianNoFv = median(eN), e.maxNoFv = *std::max_element(eN.begin(), eN.end());
      e.medianRatioTendon = median(ratio), e.medianInvCos = median(invCos);
    }
    out.push_back(e);
  }
  return out;
}

}  // namespace

// Which force OpenSim 3.3 writes: the four variants below were compared against the reference.
// a·Fmax·fL·fV·cos α (the tendon force of the rigid-tendon muscle, as OpenSim 4's
// calcInextensibleTendonActiveFiberForce gives it) is off by a per-muscle factor ≈ 1/cos α (exact
// for the unpennated glmin2, 10 % for vasmed with α ≈ 25°); adding the passive force makes it far
// worse (up to 30×), and dropping fV too. The reference is a·Fmax·fL·fV, the active FIBRE force
// not projected on the tendon: OpenSim 3.3's static optimisation takes the muscle's optimal force
// as its active fibre force at a = 1 (no cos α, no passive part) and writes a·that as the force.
// So this test asserts that variant and prints the others.
TEST(RigidTendonReference, ReproducesOpenSim33StaticOptimisationForces) {
  MYOKNEE_REQUIRE_DATA("ps/reference-opensim/PS_ngait_og_ss1_StaticOptimization_force.sto");
  const auto model = model::compile(io::readOsim(test::dataPath("ps/models/GC5.osim")));
  // Muscles where the thresholds do not hold, with the reason (none at present).
  const std::set<std::string> knownDeviation = {};
  for (const std::string trial : {"ss1", "ss3"}) {
    const std::vector<MuscleError> errs = compareTrial(*model, trial);
    std::printf("%s: relative error median/max %% on frames with a > 0.02, force = a·Fmax·fL·fV × ...\n"
                "  muscle        frames   fibre (asserted)    ·cos α             ·cos α + passive   ·cos α, fV = 1\n",
                trial.c_str());
    double worst[4][2] = {};
    int checked = 0;
    for (const MuscleError& e : errs) {
      if (e.frames == 0) continue;
      ++checked;
      const double v[4][2] = {{e.medianFibre, e.maxFibre}, {e.medianActive, e.maxActive},
                              {e.medianPassive, e.maxPassive}, {e.medianNoFv, e.maxNoFv}};
      std::printf("  %-14s %4d", e.name.c_str(), e.frames);
      for (int k = 0; k < 4; ++k) {
        std::printf("   %8.4f %8.4f", 100 * v[k][0], 100 * v[k][1]);
        worst[k][0] = std::max(worst[k][0], v[k][0]), worst[k][1] = std::max(worst[k][1], v[k][1]);
      }
      std::printf("\n");
      if (e.name == "vasmed_l" || e.name == "glmin2_l") {
        std::printf("    %s: F_ref / tendon force %.4f (median), 1/cos α %.4f\n", e.name.c_str(), e.medianRatioTendon, e.medianInvCos);
        MYOKNEE_FIGURE(trial + "_" + e.name + "_ratio_to_tendon_force", e.medianRatioTendon);
        MYOKNEE_FIGURE(trial + "_" + e.name + "_inverse_cos_pennation", e.medianInvCos);
      }
      if (knownDeviation.count(e.name)) continue;
      // Achieved: worst median 0.25 % (ss1) / 0.18 % (ss3), worst max 0.25 % / 0.18 %.
      EXPECT_LT(e.medianFibre, 0.005) << trial << " " << e.name;
      EXPECT_LT(e.maxFibre, 0.005) << trial << " " << e.name;
    }
    std::printf("%s: %d muscles with a > 0.02; worst median/max %%: fibre %.4f/%.4f, ·cos α %.4f/%.4f, "
                "+passive %.4f/%.4f, fV = 1 %.4f/%.4f\n",
                trial.c_str(), checked, 100 * worst[0][0], 100 * worst[0][1], 100 * worst[1][0], 100 * worst[1][1],
                100 * worst[2][0], 100 * worst[2][1], 100 * worst[3][0], 100 * worst[3][1]);
    const char* names[4] = {"fibre", "tendon", "tendon_passive", "tendon_no_fv"};
    for (int k = 0; k < 4; ++k) {
      MYOKNEE_FIGURE(trial + "_" + names[k] + "_worst_median_percent", 100 * worst[k][0]);
      MYOKNEE_FIGURE(trial + "_" + names[k] + "_worst_max_percent", 100 * worst[k][1]);
    }
    MYOKNEE_FIGURE(trial + "_muscles", checked);
    // The tendon force (·cos α) is not what OpenSim 3.3 wrote: its worst muscle is off by > 5 %.
    EXPECT_GT(worst[1][0], 0.05);
    EXPECT_GT(checked, 60);
  }
}
