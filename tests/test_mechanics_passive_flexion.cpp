// Passive flexion 0→90° on DM and P1_lenhart2015: every step converges; the figures (time and
// Newton iterations per step; tibial rotation, anterior translation, patellar flexion and tilt
// against flexion) are printed; the secondary coordinates are compared with dm-bouncy's COMAK-IK
// values at the same flexion; the fitted FunctionSet round-trips through its file.
#include "myoknee/mechanics/passive_flexion.h"

#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/function.h"
#include "myoknee/units.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdio>

using namespace myoknee;

namespace {

int column(const model::Model& m, const mechanics::PassiveFlexionResult& r, const char* name) {
  for (size_t j = 0; j < r.secondary.size(); ++j)
    if (m.coordinate(r.secondary[j]).name == name) return static_cast<int>(j);
  return -1;
}

/// What a sweep is expected to give (near what it achieved; asserted).
struct Expected {
  /// knee_rot_r [deg], knee_tx_r [mm], pf_flex_r [deg], pf_tilt_r [deg] at 0, 15, …, 90°.
  double kinematics[7][4];
  /// IK − passive at the IK's flexion: mean and rms of each secondary coordinate, by name [deg or mm].
  std::vector<std::pair<const char*, std::pair<double, double>>> comak;
  double meanIterations, maxIterations;  ///< bounds on the Newton iterations per step
  double fitRot, fitTrans;               ///< bounds on the spline fit error up to fitCheckEnd [deg, mm]
};

/// fitCheckEnd: the spline is asserted against midpoint equilibria up to this flexion [deg]; beyond
/// it the error is printed (and recorded) only.
void sweepAndCompare(const std::string& modelPath, const char* label, double fitCheckEnd, const Expected& expected) {
  const auto model = model::compile(io::readOsim(modelPath));
  model::Data data(*model);
  mechanics::PassiveFlexionOptions o;
  // Newton only: without the settle fallback every step must converge.
  o.equilibrium.settleFallback = false;
  const auto r = mechanics::runPassiveFlexion(*model, data, o);
  // The side and flexion coordinate from the model: its right knee.
  EXPECT_EQ(model->coordinate(r.flexion).name, "knee_flex_r");

  const int rot = column(*model, r, "knee_rot_r"), tx = column(*model, r, "knee_tx_r");
  const int pflex = column(*model, r, "pf_flex_r"), ptilt = column(*model, r, "pf_tilt_r");
  ASSERT_GE(rot, 0);
  ASSERT_EQ(r.steps.size(), 19u);
  std::printf("%s passive flexion (activation %.2f, passive muscle force, gravity; no settle fallback):\n", label, o.activation);
  std::printf("  flex  status                 iters  settle  evals   ms    knee_rot  knee_tx   pf_flex  pf_tilt  |F_tf|  |F_pf|\n");
  double seconds = 0;
  int iterations = 0, maxIterations = 0, minIterations = 1000, converged = 0, settled = 0;
  double tfMin = 1e30, tfMax = 0, tfMinAt = 0, rotMin = 1e30, rotMax = -1e30, txMin = 1e30, txMax = -1e30;
  for (size_t i = 0; i < r.steps.size(); ++i) {
    const auto& s = r.steps[i];
    const Eigen::Index ii = static_cast<Eigen::Index>(i);
    const double ftf = r.contactForces.block(ii, 0, 1, 3).norm();
    const double fpf = r.contactForces.cols() >= 24 ? r.contactForces.block(ii, r.contactForces.cols() - 12, 1, 3).norm() : 0;
    const double vRot = r.secondaryValues(ii, rot) * kRadToDeg, vTx = 1e3 * r.secondaryValues(ii, tx);
    const double vFlex = r.secondaryValues(ii, pflex) * kRadToDeg, vTilt = r.secondaryValues(ii, ptilt) * kRadToDeg;
    std::printf("  %4.0f  %-22s %5d  %6d  %5d  %6.0f  %7.2f°  %6.2fmm  %7.2f°  %6.2f°  %6.1f  %6.1f\n", s.flexion * kRadToDeg,
                mechanics::toString(s.report.status), s.report.newtonIterations, s.report.settleSteps,
                s.report.residualEvaluations, 1e3 * s.seconds, vRot, vTx, vFlex, vTilt, ftf, fpf);
    seconds += s.seconds;
    iterations += s.report.newtonIterations;
    maxIterations = std::max(maxIterations, s.report.newtonIterations);
    minIterations = std::min(minIterations, s.report.newtonIterations);
    converged += s.report.status == mechanics::EquilibriumStatus::Converged;
    settled += s.report.settleSteps;
    if (ftf < tfMin) tfMin = ftf, tfMinAt = s.flexion * kRadToDeg;
    tfMax = std::max(tfMax, ftf);
    rotMin = std::min(rotMin, vRot), rotMax = std::max(rotMax, vRot);
    txMin = std::min(txMin, vTx), txMax = std::max(txMax, vTx);
    if (i % 3 == 0) {
      const int a = static_cast<int>(s.flexion * kRadToDeg + 0.5);
      const double values[4] = {vRot, vTx, vFlex, vTilt};
      const char* names[4] = {"knee_rot_r", "knee_tx_r", "pf_flex_r", "pf_tilt_r"};
      for (int k = 0; k < 4; ++k) {
        MYOKNEE_FIGURE(std::string(names[k]) + "_at_" + std::to_string(a), values[k]);
        EXPECT_NEAR(values[k], expected.kinematics[i / 3][k], 0.05) << label << " " << names[k] << " at " << a << "°";
      }
    }
    EXPECT_TRUE(s.report.converged()) << label << " step " << i << ": " << mechanics::toString(s.report.status)
                                      << ", residual " << s.report.maxForceResidual << " N / " << s.report.maxMomentResidual
                                      << " N·m";
  }
  const double meanIterations = double(iterations) / r.steps.size();
  std::printf("%s: %zu steps, %d converged by Newton (%d settle steps), %.1f Newton iterations per step (%d–%d, first %d) and "
              "%.0f ms per step (wall time, shared machine)\n", label, r.steps.size(), converged, settled, meanIterations,
              minIterations, maxIterations, r.steps[0].report.newtonIterations, 1e3 * seconds / r.steps.size());
  const Eigen::Index last = static_cast<Eigen::Index>(r.steps.size()) - 1;
  const double pf90 = r.contactForces.block(last, r.contactForces.cols() - 12, 1, 3).norm();
  std::printf("%s: tibiofemoral force %.1f (at %.0f°) – %.1f N, patellofemoral %.1f N at 90°; knee_rot_r %.2f … %.2f°, "
              "knee_tx_r range %.2f mm, 0→90° %.2f mm; pf_flex_r / flexion at 90° %.3f; pf_tilt_r 0→90° %.2f°\n", label, tfMin,
              tfMinAt, tfMax, pf90, rotMin, rotMax, txMax - txMin, 1e3 * (r.secondaryValues(last, tx) - r.secondaryValues(0, tx)),
              r.secondaryValues(last, pflex) / r.steps.back().flexion,
              (r.secondaryValues(last, ptilt) - r.secondaryValues(0, ptilt)) * kRadToDeg);
  MYOKNEE_FIGURE("converged_by_newton", converged);
  MYOKNEE_FIGURE("settle_steps", settled);
  MYOKNEE_FIGURE("mean_iterations", meanIterations);
  MYOKNEE_FIGURE("min_iterations", minIterations);
  MYOKNEE_FIGURE("max_iterations", maxIterations);
  MYOKNEE_FIGURE("first_step_iterations", r.steps[0].report.newtonIterations);
  MYOKNEE_FIGURE("tf_force_min", tfMin);
  MYOKNEE_FIGURE("tf_force_max", tfMax);
  MYOKNEE_FIGURE("tf_force_min_at", tfMinAt);
  MYOKNEE_FIGURE("pf_force_at_90", pf90);
  MYOKNEE_FIGURE("knee_rot_r_min", rotMin);
  MYOKNEE_FIGURE("knee_rot_r_max", rotMax);
  MYOKNEE_FIGURE("knee_tx_r_range", txMax - txMin);
  MYOKNEE_FIGURE("knee_tx_r_0_to_90", 1e3 * (r.secondaryValues(last, tx) - r.secondaryValues(0, tx)));
  MYOKNEE_FIGURE("pf_flex_over_flexion_at_90", r.secondaryValues(last, pflex) / r.steps.back().flexion);
  MYOKNEE_FIGURE("pf_tilt_r_0_to_90", (r.secondaryValues(last, ptilt) - r.secondaryValues(0, ptilt)) * kRadToDeg);
  MYOKNEE_FIGURE("pf_tilt_r_at_85", r.secondaryValues(last - 1, ptilt) * kRadToDeg);
  EXPECT_EQ(converged, static_cast<int>(r.steps.size())) << label << ": every step converges by Newton alone";
  EXPECT_EQ(settled, 0);
  EXPECT_LT(meanIterations, expected.meanIterations);
  EXPECT_LE(maxIterations, expected.maxIterations);

  // The fitted splines through their file, then against COMAK-IK at the IK's flexion angles.
  const auto fit = mechanics::fitSecondaryFunctions(*model, r);
  const auto path = (test::tempDir(std::string("passive-flexion-") + label) / "f.xml").string();
  io::writeFunctionSet(path, "fit", fit);
  const auto back = io::readFunctionSet(path);
  ASSERT_EQ(back.size(), r.secondary.size());
  // Fit error: the splines against equilibria solved halfway between the steps (with the settle
  // fallback: DM's midpoint at 87.5°, where its patella turns fast, needs it).
  {
    mechanics::EquilibriumOptions midOptions = o.equilibrium;
    midOptions.settleFallback = true;
    mechanics::EquilibriumWorkspace ws(*model, midOptions);
    mechanics::EquilibriumLoads loads;
    loads.defaultActivation = o.activation;
    const int flexId = r.flexion.value;  // the coordinate the sweep chose (knee_flex_r)
    double maxRot = 0, maxTrans = 0, maxRotBeyond = 0, maxTransBeyond = 0;
    for (size_t i = 0; i + 1 < r.steps.size(); ++i) {
      const double mid = 0.5 * (r.steps[i].flexion + r.steps[i + 1].flexion);
      for (size_t j = 0; j < r.secondary.size(); ++j)
        data.q[r.secondary[j].value] = r.secondaryValues(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
      data.q[flexId] = mid;
      const auto rep = mechanics::solveKneeEquilibrium(*model, data, loads, midOptions, ws);
      ASSERT_TRUE(rep.converged()) << label << " midpoint " << mid * kRadToDeg;
      if (rep.settleSteps > 0) std::printf("  midpoint %.1f deg: Newton needed the settle (%d steps)\n", mid * kRadToDeg, rep.settleSteps);
      for (size_t j = 0; j < r.secondary.size(); ++j) {
        const model::Coordinate& c = model->coordinate(r.secondary[j]);
        const double e = std::abs(model::Function1D(fit[j].function).calc(mid) - data.q[r.secondary[j].value]);
        if (e * (c.motionType == model::MotionType::Rotational ? kRadToDeg : 1e3) > 0.5)
          std::printf("  midpoint %.1f deg: %s spline %.4f, equilibrium %.4f (%s units)\n", mid * kRadToDeg, c.name.c_str(),
                      model::Function1D(fit[j].function).calc(mid), data.q[r.secondary[j].value], "SI");
        const bool checked = mid * kRadToDeg <= fitCheckEnd;
        double& m = c.motionType == model::MotionType::Rotational ? (checked ? maxRot : maxRotBeyond)
                                                                  : (checked ? maxTrans : maxTransBeyond);
        m = std::max(m, e * (c.motionType == model::MotionType::Rotational ? kRadToDeg : 1e3));
      }
    }
    std::printf("%s spline fit vs equilibria halfway between the steps: max error %.3f deg, %.3f mm up to %.0f deg; "
                "%.3f deg, %.3f mm beyond\n", label, maxRot, maxTrans, fitCheckEnd, maxRotBeyond, maxTransBeyond);
    MYOKNEE_FIGURE("fit_max_rotation_error", maxRot);
    MYOKNEE_FIGURE("fit_max_translation_error", maxTrans);
    MYOKNEE_FIGURE("fit_max_rotation_error_beyond", maxRotBeyond);
    EXPECT_LT(maxRot, expected.fitRot);
    EXPECT_LT(maxTrans, expected.fitTrans);
  }
  const io::Table ik = io::readSto(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot"));
  const Eigen::MatrixXd Q = mechanics::coordinatesFromTable(*model, ik);
  const int flex = model->requireCoordinate("knee_flex_r", "test").value;
  std::printf("%s vs COMAK-IK (dm-bouncy DM_bouncy1_1_IK.mot, knee flexion %.0f–%.0f°): IK − passive at the same flexion\n",
              label, Q.col(flex).minCoeff() * kRadToDeg, Q.col(flex).maxCoeff() * kRadToDeg);
  int compared = 0;
  for (size_t j = 0; j < r.secondary.size(); ++j) {
    const model::Coordinate& c = model->coordinate(r.secondary[j]);
    const io::NamedFunction* nf = io::findFunction(back, c.name);
    ASSERT_NE(nf, nullptr);
    const model::Function1D fn(nf->function);
    EXPECT_NEAR(fn.calc(r.steps[3].flexion), r.secondaryValues(3, static_cast<Eigen::Index>(j)), 1e-12);
    const double unit = c.motionType == model::MotionType::Rotational ? kRadToDeg : 1e3;
    double sum = 0, sum2 = 0, maxAbs = 0;
    int n = 0;
    for (Eigen::Index f = 0; f < Q.rows(); ++f) {
      const double x = Q(f, flex);
      if (x < r.steps.front().flexion || x > r.steps.back().flexion) continue;
      const double e = (Q(f, r.secondary[j].value) - fn.calc(x)) * unit;
      sum += e;
      sum2 += e * e;
      maxAbs = std::max(maxAbs, std::abs(e));
      ++n;
    }
    ASSERT_EQ(n, 97) << c.name;
    const double mean = sum / n, rms = std::sqrt(sum2 / n);
    std::printf("  %-10s mean %8.2f  rms %8.2f  max %8.2f %s (%d frames)\n", c.name.c_str(), mean, rms, maxAbs,
                c.motionType == model::MotionType::Rotational ? "deg" : "mm", n);
    MYOKNEE_FIGURE("comak_ik_" + c.name + "_mean", mean);
    MYOKNEE_FIGURE("comak_ik_" + c.name + "_rms", rms);
    for (const auto& [name, mr] : expected.comak)
      if (c.name == name) {
        EXPECT_NEAR(mean, mr.first, 0.05) << label << " " << name;
        EXPECT_NEAR(rms, mr.second, 0.05) << label << " " << name;
        ++compared;
      }
  }
  EXPECT_EQ(compared, 11);
  for (const char* n : {"knee_ty_r", "knee_tz_r"})
    MYOKNEE_FIGURE(std::string("default_") + n + "_mm", 1e3 * model->coordinate(model->requireCoordinate(n, "test")).defaultValue);
}

}  // namespace

TEST(PassiveFlexion, DMConvergesAtEveryStep) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_IK.mot");
  // DM's patellar tilt turns fast between 85° and 90° (11.0° → 14.9°): 5° steps do not resolve it.
  const Expected e{{{0.34, -4.68, -2.52, 1.36},
                    {-2.27, -0.98, 14.61, 0.70},
                    {-1.05, 1.80, 25.02, 0.94},
                    {0.37, 5.14, 33.72, 2.53},
                    {1.85, 8.17, 41.64, 6.68},
                    {3.18, 10.25, 52.96, 9.17},
                    {3.34, 11.02, 61.81, 14.85}},
                   {{"knee_add_r", {1.98, 1.98}}, {"knee_rot_r", {2.25, 2.65}}, {"knee_tx_r", {4.54, 5.26}},
                    {"knee_ty_r", {-7.88, 7.93}}, {"knee_tz_r", {8.00, 8.00}}, {"pf_flex_r", {-5.04, 7.61}},
                    {"pf_rot_r", {1.45, 1.78}},   {"pf_tilt_r", {-6.00, 6.04}}, {"pf_tx_r", {0.13, 0.30}},
                    {"pf_ty_r", {3.97, 4.26}},    {"pf_tz_r", {5.95, 5.96}}},
                   11.0, 24, 0.4, 0.3};
  sweepAndCompare(test::dataPath("dm/DM.osim"), "DM", 85, e);
}

TEST(PassiveFlexion, P1Lenhart2015ConvergesAtEveryStep) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const Expected e{{{0.38, 4.03, 6.96, -5.15},
                    {-2.59, 4.86, 13.41, -6.77},
                    {-3.86, 4.24, 22.18, -5.25},
                    {-2.39, 4.34, 32.32, -4.03},
                    {-0.29, 4.12, 42.11, -3.12},
                    {-0.83, 3.58, 55.81, -1.58},
                    {-3.42, 2.22, 68.38, 1.94}},
                   {{"knee_add_r", {0.07, 0.10}}, {"knee_rot_r", {3.34, 3.42}}, {"knee_tx_r", {-0.63, 0.67}},
                    {"knee_ty_r", {0.19, 0.36}},  {"knee_tz_r", {-0.06, 0.07}}, {"pf_flex_r", {-4.88, 5.52}},
                    {"pf_rot_r", {0.51, 0.53}},   {"pf_tilt_r", {0.90, 0.93}},  {"pf_tx_r", {-0.05, 0.09}},
                    {"pf_ty_r", {-0.66, 0.98}},   {"pf_tz_r", {0.37, 0.53}}},
                   6.5, 10, 0.15, 0.05};
  sweepAndCompare(test::dataPath("dm-bouncy/model/P1_lenhart2015.osim"), "P1_lenhart2015", 90, e);
}

TEST(PassiveFlexion, ComakIkSecondaryCoordinatesAreFunctionsOfKneeFlexion) {
  // dm-bouncy's IK: each secondary coordinate against a least-squares quintic in knee_flex_r; the
  // residual is at the file's rounding, so they are COMAK-IK's coupler splines.
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const auto model = model::compile(io::readOsim(test::dataPath("dm-bouncy/model/P1_lenhart2015.osim")), model::CompileOptions::withoutContact());
  const Eigen::MatrixXd Q = mechanics::coordinatesFromTable(*model, io::readSto(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot")));
  const Eigen::VectorXd x = Q.col(model->requireCoordinate("knee_flex_r", "test").value);
  Eigen::MatrixXd V(x.size(), 6);
  for (int k = 0; k < 6; ++k) V.col(k) = x.array().pow(k);
  for (const char* n : {"knee_rot_r", "knee_tx_r", "pf_flex_r"}) {
    const auto& c = model->coordinate(model->requireCoordinate(n, "test"));
    const Eigen::VectorXd y = Q.col(model->requireCoordinate(n, "test").value);
    const Eigen::VectorXd coef = V.colPivHouseholderQr().solve(y);
    const double unit = c.motionType == model::MotionType::Rotational ? kRadToDeg : 1e3;
    const double rms = std::sqrt((V * coef - y).squaredNorm() / y.size()) * unit;
    std::printf("dm-bouncy IK %s: rms deviation from a quintic in knee flexion %.3g %s\n", n, rms,
                c.motionType == model::MotionType::Rotational ? "deg" : "mm");
    MYOKNEE_FIGURE(std::string(n) + "_quintic_rms", rms);
    EXPECT_LT(rms, std::string(n) == "knee_rot_r" ? 0.01 : std::string(n) == "knee_tx_r" ? 0.1 : 0.05);  // 0.0027°, 0.027 mm, 0.019°
  }
}

TEST(PassiveFlexion, SettleAloneReachesNewtonsEquilibriumOnP1) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const auto model = model::compile(io::readOsim(test::dataPath("dm-bouncy/model/P1_lenhart2015.osim")));
  model::Data data(*model);
  mechanics::EquilibriumOptions o;
  mechanics::EquilibriumWorkspace ws(*model, o);
  mechanics::EquilibriumLoads loads;
  loads.defaultActivation = 0.01;
  const int flex = model->requireCoordinate("knee_flex_r", "test").value;
  data.q[flex] = 30 * kDegToRad;
  const Eigen::VectorXd q0 = data.q;
  const auto newton = mechanics::solveKneeEquilibrium(*model, data, loads, o, ws);
  ASSERT_TRUE(newton.converged());
  const Eigen::VectorXd qNewton = data.q;
  data.q = q0;
  const auto settle = mechanics::settleKneeEquilibrium(*model, data, loads, o, ws);
  double maxRot = 0, maxTrans = 0;
  for (const auto& c : ws.residual.secondary) {
    const double e = std::abs(data.q[c.value] - qNewton[c.value]);
    if (model->coordinate(c).motionType == model::MotionType::Rotational) maxRot = std::max(maxRot, e * kRadToDeg);
    else maxTrans = std::max(maxTrans, e * 1e3);
  }
  std::printf("P1 at 30° from the defaults: Newton %d iterations; settle alone %s in %d steps (%d Jacobians), "
              "residual %.3g N / %.3g N·m, |Δq| to Newton's %.4f deg, %.4f mm\n",
              newton.newtonIterations, mechanics::toString(settle.status), settle.settleSteps, settle.jacobianEvaluations,
              settle.maxForceResidual, settle.maxMomentResidual, maxRot, maxTrans);
  MYOKNEE_FIGURE("newton_iterations", newton.newtonIterations);
  MYOKNEE_FIGURE("settle_steps", settle.settleSteps);
  MYOKNEE_FIGURE("settle_force_residual", settle.maxForceResidual);
  MYOKNEE_FIGURE("settle_moment_residual", settle.maxMomentResidual);
  MYOKNEE_FIGURE("rotation_difference_deg", maxRot);
  MYOKNEE_FIGURE("translation_difference_mm", maxTrans);
  EXPECT_TRUE(settle.converged());
  EXPECT_GT(settle.settleSteps, 0);
  EXPECT_LE(settle.settleSteps, 30);  // 20
  EXPECT_LT(maxRot, 0.01);    // achieved 0.0026°
  EXPECT_LT(maxTrans, 0.002);  // achieved 0.0004 mm
}
