// CEINMS MTU: spline curves, pennation, stiff and elastic tendon, and the CEINMS reference fibre
// lengths and forces of the shared test data.
#include "myoknee/muscle/ceinms_muscle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "myoknee/io/ceinms.h"
#include "figures.h"
#include "shared_data.h"

using namespace myoknee;
using namespace myoknee::muscle;

TEST(CeinmsMuscle, SplineInterpolatesAndReproducesCubics) {
  std::vector<double> x{0, 0.3, 0.7, 1.2, 2.0, 2.1}, y;
  for (double v : x) y.push_back(1 - 2 * v + 0.5 * v * v - 0.25 * v * v * v);
  const CeinmsCurve c(x, y);
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(c.value(x[i]), y[i], 1e-14);
  // FMM end conditions reproduce a cubic exactly.
  for (double v = 0; v <= 2.1; v += 0.05) EXPECT_NEAR(c.value(v), 1 - 2 * v + 0.5 * v * v - 0.25 * v * v * v, 1e-12);
  EXPECT_DOUBLE_EQ(c.value(-1), y.front());
  EXPECT_DOUBLE_EQ(c.value(5), y.back());
}

TEST(CeinmsMuscle, DefaultCurveAnchors) {
  const CeinmsCurves c = CeinmsCurves::defaults();
  std::printf("CEINMS default curves: fa(1.045) = %.6g, fa(1) = %.6g, fv(0) = %.6g, fv(-1) = %.6g, fp(1.5) = %.6g, ft(0.0123) = %.6g\n",
              c.activeForceLength.value(1.045), c.activeForceLength.value(1), c.forceVelocity.value(0),
              c.forceVelocity.value(-1), c.passiveForceLength.value(1.5), c.tendonForceStrain.value(0.0123));
  EXPECT_NEAR(c.forceVelocity.value(0), 1, 1e-12);
  EXPECT_NEAR(c.forceVelocity.value(-1), 0, 1e-12);
  EXPECT_NEAR(c.activeForceLength.value(1.045), 0.993333, 1e-12);
  EXPECT_NEAR(c.tendonForceStrain.value(0), 0, 1e-12);
}

TEST(CeinmsMuscle, StiffTendonAndPennationAtConstantThickness) {
  CeinmsMtuParameters p;
  p.optimalFibreLength = 0.1, p.pennationAngleAtOptimal = 0.2, p.tendonSlackLength = 0.3, p.maxIsometricForce = 1000;
  const double lm = ceinmsStiffFibreLength(p, 0.4);
  EXPECT_NEAR(lm, std::hypot(0.1 * std::sin(0.2), 0.1), 1e-15);
  const double phi = ceinmsPennation(p.optimalFibreLength, p.pennationAngleAtOptimal, lm);
  EXPECT_NEAR(lm * std::sin(phi), 0.1 * std::sin(0.2), 1e-15);
  EXPECT_NEAR(lm * std::cos(phi), 0.1, 1e-15);
  EXPECT_DOUBLE_EQ(ceinmsOptimalFibreLength(p, 1), 0.1);
  EXPECT_DOUBLE_EQ(ceinmsOptimalFibreLength(p, 0), 0.1 * 1.15);
}

TEST(CeinmsMuscle, ElasticTendonEquilibriumResidualBelow1e8N) {
  const CeinmsCurves c = CeinmsCurves::defaults();
  CeinmsMtuParameters p;
  p.optimalFibreLength = 0.09, p.pennationAngleAtOptimal = 0.1, p.tendonSlackLength = 0.25, p.maxIsometricForce = 1500;
  p.strengthCoefficient = 1.3;
  double worst = 0;
  int maxIter = 0, solved = 0;
  for (double a : {0.05, 0.3, 0.8, 1.0})
    for (double lmt = 0.33; lmt <= 0.37; lmt += 0.005) {
      const double stiff = ceinmsStiffFibreLength(p, lmt);
      const CeinmsElasticResult r = ceinmsElasticFibreLength(c, p, a, lmt, stiff, 0.004);
      if (!r.bracketed) continue;
      ++solved;
      worst = std::max(worst, std::abs(r.residual));
      maxIter = std::max(maxIter, r.iterations);
      EXPECT_LE(r.fibreLength, stiff + 1e-12);  // the tendon stretches, so the fibre is shorter
    }
  std::printf("CEINMS elastic tendon: %d solves, max |Ft - Fm| = %.3g N, max iterations %d\n", solved, worst, maxIter);
  EXPECT_GT(solved, 20);
  EXPECT_LT(worst, 1e-8);
}

TEST(CeinmsMuscle, ReproducesCeinmsReferenceFibreLengthsAndForces) {
  MYOKNEE_REQUIRE_DATA("ceinms/reference-output/fiberLengths.csv");
  const std::string dir = "ceinms/TestData/unix/";
  const auto subject = io::readCeinmsSubject(test::dataPath(dir + "uncalibratedSubject.xml"), true);
  const auto lmt = io::readCeinmsTable(test::dataPath(dir + "_Running1_/lmt.txt"));
  const auto refL = io::readCeinmsTable(test::dataPath("ceinms/reference-output/fiberLengths.csv"));
  const auto refV = io::readCeinmsTable(test::dataPath("ceinms/reference-output/fiberVelocities.csv"));
  const auto refF = io::readCeinmsTable(test::dataPath("ceinms/reference-output/muscleTendonForces.csv"));
  const auto refA = io::readCeinmsTable(test::dataPath("ceinms/reference-output/activations.csv"));
  ASSERT_EQ(lmt.time.size(), refL.rows());
  const CeinmsCurves curves = CeinmsCurves::defaults();  // the subject's mtuDefault curves are these
  double maxL = 0, maxFrel = 0, sumFrel = 0;
  long nF = 0;
  for (const auto& m : subject.mtus) {
    CeinmsMtuParameters p;
    p.optimalFibreLength = m.optimalFibreLength, p.pennationAngleAtOptimal = m.pennationAngle;
    p.tendonSlackLength = m.tendonSlackLength, p.maxIsometricForce = m.maxIsometricForce;
    p.strengthCoefficient = m.strengthCoefficient, p.damping = subject.damping, p.percentageChange = subject.percentageChange;
    const long cl = lmt.column(m.name), cr = refL.column(m.name);
    ASSERT_GE(cl, 0);
    ASSERT_GE(cr, 0);
    for (std::size_t r = 0; r < lmt.time.size(); ++r) {
      // Reference activation at the same time (CEINMS 479be7c's stiff tendon uses l0(a)).
      std::size_t ra = 0;
      while (ra < refA.rows() && std::abs(refA.time[ra] - lmt.time[r]) > 1e-6) ++ra;
      ASSERT_LT(ra, refA.rows());
      const double a = refA.data(ra, refA.column(m.name));
      const double lm = ceinmsStiffFibreLength(p, lmt.data(r, cl), a, CeinmsForceVariant::legacy2013);
      maxL = std::max(maxL, std::abs(lm - refL.data(r, cr)));
      // Force from the reference activation and fibre velocity (legacy formula).
      const double f = ceinmsFibreForce(curves, p, a, lm, refV.data(r, refV.column(m.name)), CeinmsForceVariant::legacy2013).force;
      const double fr = refF.data(r, refF.column(m.name));
      if (std::abs(fr) > 1) {
        const double rel = std::abs(f - fr) / std::abs(fr);
        maxFrel = std::max(maxFrel, rel);
        sumFrel += rel;
        ++nF;
      }
    }
  }
  std::printf("CEINMS stiff-tendon fibre lengths (_Running1_, %zu frames x %zu MTUs): max |lm - lm_ref| = %.3g m\n",
              lmt.time.size(), subject.mtus.size(), maxL);
  std::printf("CEINMS MTU forces from reference a and vm (legacy 2013 formula, |F| > 1 N, %ld samples): "
              "max relative error %.3g, mean %.3g\n", nF, maxFrel, nF ? sumFrel / nF : 0.0);
  MYOKNEE_FIGURE("fibre_length_max_difference", maxL);
  MYOKNEE_FIGURE("force_max_relative_error", maxFrel);
  EXPECT_LT(maxL, 1e-6);      // 5e-7 m: the reference's 6 decimals
  EXPECT_LT(maxFrel, 3e-5);  // 9.2e-6: inputs a, vm and the reference forces carry 6 significant digits
}

TEST(CeinmsMuscle, ReproducesCeinmsReferenceJointTorques) {
  MYOKNEE_REQUIRE_DATA("ceinms/reference-output/torques.csv");
  const std::string dir = "ceinms/TestData/unix/";
  const auto subject = io::readCeinmsSubject(test::dataPath(dir + "uncalibratedSubject.xml"), true);
  const auto lmt = io::readCeinmsTable(test::dataPath(dir + "_Running1_/lmt.txt"));
  const auto refV = io::readCeinmsTable(test::dataPath("ceinms/reference-output/fiberVelocities.csv"));
  const auto refF = io::readCeinmsTable(test::dataPath("ceinms/reference-output/muscleTendonForces.csv"));
  const auto refA = io::readCeinmsTable(test::dataPath("ceinms/reference-output/activations.csv"));
  const auto refT = io::readCeinmsTable(test::dataPath("ceinms/reference-output/torques.csv"));
  const CeinmsCurves curves = CeinmsCurves::defaults();
  // Our MTU forces (reference activation and fibre velocity, our stiff-tendon fibre length), per frame × MTU.
  Eigen::MatrixXd force(lmt.time.size(), subject.mtus.size());
  for (std::size_t j = 0; j < subject.mtus.size(); ++j) {
    const auto& m = subject.mtus[j];
    CeinmsMtuParameters p;
    p.optimalFibreLength = m.optimalFibreLength, p.pennationAngleAtOptimal = m.pennationAngle;
    p.tendonSlackLength = m.tendonSlackLength, p.maxIsometricForce = m.maxIsometricForce;
    p.strengthCoefficient = m.strengthCoefficient, p.damping = subject.damping, p.percentageChange = subject.percentageChange;
    for (std::size_t r = 0; r < lmt.time.size(); ++r) {
      std::size_t ra = 0;
      while (ra < refA.rows() && std::abs(refA.time[ra] - lmt.time[r]) > 1e-6) ++ra;
      ASSERT_LT(ra, refA.rows());
      const double a = refA.data(ra, refA.column(m.name));
      const double lm = ceinmsStiffFibreLength(p, lmt.data(r, lmt.column(m.name)), a, CeinmsForceVariant::legacy2013);
      force(r, j) = ceinmsFibreForce(curves, p, a, lm, refV.data(r, refV.column(m.name)), CeinmsForceVariant::legacy2013).force;
    }
  }
  // τ_dof = Σ_m r_m,dof F_m with CEINMS's moment-arm files (MTUs not in a file do not span that DoF).
  for (const std::string dof : {"R_hip_aa", "R_hip_fe", "R_knee_fe", "R_ankle_fe"}) {
    const auto ma = io::readCeinmsTable(test::dataPath(dir + "_Running1_/" + dof + "Ma.txt"));
    ASSERT_EQ(ma.time.size(), lmt.time.size());
    const long ct = refT.column(dof);
    ASSERT_GE(ct, 0);
    double sumSq = 0, peak = 0, worstRel = 0, sumSqRefF = 0;
    for (std::size_t r = 0; r < ma.time.size(); ++r) {
      double tau = 0, tauRefF = 0;
      for (std::size_t k = 0; k < ma.labels.size(); ++k) {
        std::size_t j = 0;
        while (j < subject.mtus.size() && subject.mtus[j].name != ma.labels[k]) ++j;
        ASSERT_LT(j, subject.mtus.size()) << ma.labels[k];
        tau += ma.data(r, k) * force(r, j);
        tauRefF += ma.data(r, k) * refF.data(r, refF.column(ma.labels[k]));
      }
      const double ref = refT.data(r, ct);
      sumSq += (tau - ref) * (tau - ref);
      sumSqRefF += (tauRefF - ref) * (tauRefF - ref);
      peak = std::max(peak, std::abs(ref));
      if (std::abs(ref) > 0.05 * peak) worstRel = std::max(worstRel, std::abs(tau - ref) / std::abs(ref));
    }
    const double rms = std::sqrt(sumSq / ma.time.size()), rmsRefF = std::sqrt(sumSqRefF / ma.time.size());
    std::printf("CEINMS _Running1_ %-10s (%zu MTUs): torque RMS error %.3g N·m (%.3g %% of peak %.1f N·m; worst %.3g %% "
                "where |τ| > 5 %% of peak); from the reference forces %.3g N·m\n",
                dof.c_str(), ma.labels.size(), rms, 100 * rms / peak, peak, 100 * worstRel, rmsRefF);
    MYOKNEE_FIGURE(dof + "_mtus", ma.labels.size());
    MYOKNEE_FIGURE(dof + "_rms", rms);
    MYOKNEE_FIGURE(dof + "_peak", peak);
    MYOKNEE_FIGURE(dof + "_worst_relative", worstRel);
    // The inputs (activations, velocities, moment arms) and reference torques carry 6 significant
    // digits: RMS 2.4e-5 – 3.6e-5 N·m (≤ 9e-7 of the peak), worst relative 3.9e-5.
    EXPECT_LT(rms, 2e-6 * peak);
    EXPECT_LT(worstRel, 1e-4);
  }
}
