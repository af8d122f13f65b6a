// Muscle–tendon calibration: the open-loop simulation and objective against CEINMS's own
// calibration run (shared/data/ceinms/reference-calibration), caching on/off, a reduced SA run,
// and bad input (a DoF with constant ID moment, an EMG channel with no signal, ranges).
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <random>

#include "figures.h"
#include "shared_data.h"
#include "myoknee/calibrate/calibration.h"
#include "myoknee/calibrate/ceinms_problem.h"
#include "myoknee/error.h"
#include "myoknee/io/ceinms.h"
#include "myoknee/io/ceinms_calibration.h"
#include "myoknee/muscle/ceinms_subject.h"

using namespace myoknee;
using namespace myoknee::calibrate;

namespace {

const char* kRef = "ceinms/reference-calibration";

struct RefProblem {
  io::CeinmsCalibrationSettings settings;
  CalibrationProblem problem;
  std::vector<std::string> warnings;
};

RefProblem loadReference() {
  RefProblem r;
  const auto setup = io::readCeinmsCalibrationSetup(test::dataPath(std::string(kRef) + "/ceinmsCalibrationSetup.xml"));
  const auto subject = io::readCeinmsSubject(setup.subjectFile);
  const auto map = io::readCeinmsExcitationMap(setup.excitationGeneratorFile);
  r.settings = io::readCeinmsCalibrationSettings(setup.calibrationFile);
  r.problem = makeCeinmsCalibrationProblem(subject, map, r.settings.steps.front(), r.settings.trialFiles, r.warnings);
  return r;
}

}  // namespace

// Our open-loop moments at the uncalibrated subject against CEINMS's OLoffline Torques.sto, and
// the MinTorqueError objective there (README: 2319.844, recomputed from CEINMS's own outputs).
TEST(Calibration, UncalibratedObjectiveMatchesCeinms) {
  MYOKNEE_REQUIRE_DATA("ceinms/reference-calibration/ceinmsCalibrationSetup.xml");
  RefProblem r = loadReference();
  ASSERT_EQ(r.problem.parameters.size(), 147u);
  ASSERT_EQ(r.problem.start.size(), 34u);
  CalibrationObjective objective(r.problem);
  const CalibrationTerms terms = objective.evaluate(r.problem.start);
  std::printf("uncalibrated objective %.6f (torque %.6f, penalty %.6f)\n", terms.objective, terms.torqueTerm, terms.penaltyTerm);
  MYOKNEE_FIGURE("objective", terms.objective);
  MYOKNEE_FIGURE("torque_term", terms.torqueTerm);
  MYOKNEE_FIGURE("penalty_term", terms.penaltyTerm);
  EXPECT_NEAR(terms.objective, 2319.844, 0.03);   // 2319.822: 1e-5 relative (README: 2319.844)
  EXPECT_NEAR(terms.penaltyTerm, 2310.49, 0.005);  // 2310.4929 (README: 2310.49)
  EXPECT_NEAR(terms.torqueTerm, 9.351, 0.03);      // 9.329 (README: 9.351)
  bool warned = false;
  for (const auto& w : r.warnings) warned = warned || w.find("c1: 34 of 34 starting values lie outside") != std::string::npos;
  EXPECT_TRUE(warned) << "the subject's c1 values lie outside the calibration range";
  for (std::size_t t = 0; t < r.problem.trials.size(); ++t) {
    const auto& trial = r.problem.trials[t];
    const std::string name = trial.name.substr(trial.name.find("__") + 1);  // inputData__Running1_ → _Running1_
    const io::Table ref = io::readCeinmsTable(test::dataPath(std::string(kRef) + "/results/uncal/" + name + "/OLoffline/Torques.sto"));
    ASSERT_EQ(ref.rows(), trial.frames());
    for (std::size_t k = 0; k < r.problem.dofs.size(); ++k) {
      const int c = ref.requireColumn(r.problem.dofs[k]);
      double maxErr = 0, peak = 0;
      for (long f = 0; f < trial.frames(); ++f) {
        maxErr = std::max(maxErr, std::abs(objective.moments()[t](f, static_cast<Eigen::Index>(k)) - ref.data(f, c)));
        peak = std::max(peak, std::abs(ref.data(f, c)));
      }
      std::printf("%s %s: largest |τ − τ_CEINMS| %.3g N·m (peak |τ| %.4g), RMSE vs ID %.4f\n", name.c_str(),
                  r.problem.dofs[k].c_str(), maxErr, peak, terms.rmse[t][static_cast<Eigen::Index>(k)]);
      MYOKNEE_FIGURE(name + "_" + r.problem.dofs[k] + "_rmse", terms.rmse[t][static_cast<Eigen::Index>(k)]);
      MYOKNEE_FIGURE(name + "_" + r.problem.dofs[k] + "_max_diff_ceinms", maxErr);
      EXPECT_LT(maxErr, 14.0);  // largest: 13.6 N·m (Running1 knee); see validation.md
    }
  }
}

// Caching: a sequence of one-coordinate changes (as SA makes them, with reverts) gives exactly
// the objective of a full recomputation, with far fewer MTU simulations.
TEST(Calibration, CachingOnAndOffGiveTheIdenticalObjective) {
  MYOKNEE_REQUIRE_DATA("ceinms/reference-calibration/ceinmsCalibrationSetup.xml");
  RefProblem r = loadReference();
  const auto& P = r.problem;
  CalibrationObjective cached(P, true), full(P, false);
  Eigen::VectorXd x = startCoordinates(P);
  for (std::size_t i = 0; i < P.parameters.size(); ++i)
    x[static_cast<Eigen::Index>(i)] = std::clamp(x[static_cast<Eigen::Index>(i)], P.parameters[i].lower, P.parameters[i].upper);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  int identical = 0;
  const int steps = 300;
  for (int s = 0; s < steps; ++s) {
    Eigen::VectorXd y = x;
    const auto k = static_cast<Eigen::Index>(rng() % P.parameters.size());
    const auto& q = P.parameters[static_cast<std::size_t>(k)];
    y[k] = q.lower + u(rng) * (q.upper - q.lower);
    const double a = cached(y), b = full(y);
    identical += a == b;
    if (u(rng) < 0.5) x = y;  // accepted; otherwise the next step reverts it
  }
  EXPECT_EQ(identical, steps);
  std::printf("MTU-trial simulations: cached %ld, full %ld\n", cached.simulations(), full.simulations());
  EXPECT_LT(cached.simulations() * 10, full.simulations());
}

// The trials of an evaluation run in parallel; the objective is the one of a single thread, bit for
// bit (the trials' parts are added in a fixed order).
TEST(Calibration, TrialsInParallelGiveTheObjectiveOfOneThread) {
  MYOKNEE_REQUIRE_DATA("ceinms/reference-calibration/ceinmsCalibrationSetup.xml");
  RefProblem r = loadReference();
  const auto& P = r.problem;
  ASSERT_EQ(P.trials.size(), 2u);
  CalibrationObjective parallel(P, false), serial(P, false);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  Eigen::VectorXd x(static_cast<Eigen::Index>(P.parameters.size()));
  int identical = 0;
  for (int s = 0; s < 20; ++s) {
    for (std::size_t i = 0; i < P.parameters.size(); ++i)
      x[static_cast<Eigen::Index>(i)] = P.parameters[i].lower + u(rng) * (P.parameters[i].upper - P.parameters[i].lower);
    const double a = parallel(x);
    double b = 0;
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      b = serial(x);
    }
    identical += a == b;
  }
  EXPECT_EQ(identical, 20);
}

// The objective equals a direct computation from the MTU forces and moment arms.
TEST(Calibration, ObjectiveEqualsDirectComputation) {
  MYOKNEE_REQUIRE_DATA("ceinms/reference-calibration/ceinmsCalibrationSetup.xml");
  RefProblem r = loadReference();
  const auto& P = r.problem;
  CalibrationObjective objective(P);
  const double f = objective.evaluate(P.start).objective;
  double direct = 0;
  muscle::OpenLoopWorkspace ws;
  for (const auto& trial : P.trials) {
    const long nf = trial.frames();
    Eigen::MatrixXd F(nf, static_cast<Eigen::Index>(P.start.size()));
    double penalty = 0;
    for (std::size_t j = 0; j < P.start.size(); ++j) {
      muscle::OpenLoopMtuOutput out;
      out.unitForce = F.col(static_cast<Eigen::Index>(j)).data();
      penalty += muscle::simulateOpenLoopMtu(P.curves, P.start[j].p, trial, static_cast<long>(j), ws, out);
      F.col(static_cast<Eigen::Index>(j)) *= P.start[j].p.mtu.strengthCoefficient;
    }
    for (std::size_t k = 0; k < P.dofs.size(); ++k) {
      const Eigen::VectorXd tau = trial.momentArm[k].cwiseProduct(F).rowwise().sum();
      const Eigen::VectorXd id = trial.idMoment.col(static_cast<Eigen::Index>(k));
      const double var = (id.array() - id.mean()).square().sum() / static_cast<double>(nf - 1);
      direct += ((id - tau).squaredNorm() / var + penalty) / static_cast<double>(nf);
    }
  }
  std::printf("objective %.12g, direct %.12g\n", f, direct);
  EXPECT_NEAR(f, direct, 1e-10 * direct);
}

// A reduced SA run (2 temperature stages of NS = 2, NT = 1, fixed seed) lowers the objective and
// is reproducible.
TEST(Calibration, ReducedAnnealingRunIsReproducibleAndLowersTheObjective) {
  MYOKNEE_REQUIRE_DATA("ceinms/reference-calibration/ceinmsCalibrationSetup.xml");
  RefProblem r = loadReference();
  SimulatedAnnealingSettings s = ceinmsAnnealingSettings(r.settings, 1);
  s.NS = 2;
  s.NT = 1;
  s.maxNoEval = 2 * 2 * 147;
  const CalibrationResult a = calibrate::calibrate(r.problem, s);
  const CalibrationResult b = calibrate::calibrate(r.problem, s);
  std::printf("reduced run: %ld evaluations, objective %.4f -> %.4f, %zu coordinates at a bound\n", a.sa.evaluations,
              a.before.objective, a.after.objective, a.atBounds.size());
  MYOKNEE_FIGURE("reduced_objective", a.after.objective);
  EXPECT_EQ(a.sa.x, b.sa.x);
  EXPECT_EQ(a.after.objective, b.after.objective);
  EXPECT_EQ(a.after.objective, a.sa.f);
  EXPECT_LT(a.after.objective, 860);  // 851.22 after 589 evaluations (from 2319.82)
  for (std::size_t i = 0; i < r.problem.parameters.size(); ++i) {
    EXPECT_GE(a.sa.x[static_cast<Eigen::Index>(i)], r.problem.parameters[i].lower);
    EXPECT_LE(a.sa.x[static_cast<Eigen::Index>(i)], r.problem.parameters[i].upper);
  }
}

namespace {
// One MTU, one DoF, 40 frames at 100 Hz, EMG at the frames.
CalibrationProblem tinyProblem() {
  CalibrationProblem p;
  p.curves = muscle::CeinmsCurves::defaults();
  CalibratedMtu m;
  m.name = "m";
  m.p.mtu.maxIsometricForce = 1000;
  m.p.mtu.optimalFibreLength = 0.1;
  m.p.mtu.tendonSlackLength = 0.2;
  m.p.c1 = m.p.c2 = -0.5;
  m.p.shapeFactor = -1;
  p.start.push_back(m);
  p.dofs = {"q"};
  muscle::OpenLoopTrial t;
  t.name = "tiny";
  const int nf = 40;
  t.lmt.resize(nf, 1);
  t.excitation.resize(nf, 1);
  t.idMoment.resize(nf, 1);
  Eigen::MatrixXd r(nf, 1);
  for (int f = 0; f < nf; ++f) {
    t.frameTime.push_back(0.01 * f);
    t.frameSample.push_back(f);
    t.lmt(f, 0) = 0.3 + 0.01 * std::sin(0.2 * f);
    t.excitation(f, 0) = 0.3 + 0.2 * std::sin(0.3 * f);
    t.idMoment(f, 0) = 20 + 10 * std::sin(0.3 * f);
    r(f, 0) = 0.04;
  }
  t.momentArm.push_back(r);
  t.hasExcitation = {1};
  p.trials.push_back(t);
  CalibrationParameter q;
  q.kind = MtuParameterKind::strengthCoefficient;
  q.muscles = {0};
  q.lower = 0.5;
  q.upper = 2.5;
  q.label = "strengthCoefficient m";
  p.parameters.push_back(q);
  return p;
}
}  // namespace

TEST(Calibration, ConstantIdMomentIsAClearError) {
  CalibrationProblem p = tinyProblem();
  p.trials[0].idMoment.setConstant(5);
  test::expectInputError([&] { CalibrationObjective o(p); }, {"tiny", "DoF q", "variance 0"});
}

TEST(Calibration, EmgWithoutSignalGivesAFiniteObjective) {
  CalibrationProblem p = tinyProblem();
  p.trials[0].excitation.setZero();
  CalibrationObjective o(p);
  const CalibrationTerms t = o.evaluate(p.start);
  EXPECT_TRUE(std::isfinite(t.objective));
  EXPECT_GT(t.objective, 0);
}

// A calibration whose objective is not finite stops (issue 29: "objective inf → inf", and a
// subject was still written).
TEST(Calibration, ANonFiniteObjectiveIsRefused) {
  CalibrationProblem p = tinyProblem();
  p.start[0].p.mtu.strengthCoefficient = 1e300;  // moments of 1e304 N·m: their squared error overflows
  SimulatedAnnealingSettings s;
  s.maxNoEval = 50;
  test::expectInputError([&] { calibrate::calibrate(p, s); },
                         {"calibration: the objective at the subject's starting parameters is not finite (inf", "torque term inf"});
}

// A start outside the range is searched from the bound; a coordinate ending at a bound is named.
TEST(Calibration, ParametersAtBoundsAreReported) {
  CalibrationProblem p = tinyProblem();
  p.start[0].p.mtu.strengthCoefficient = 10;  // the ID moment needs ≈ 20 N·m; 10·1000·0.04 is far above
  p.parameters[0].upper = 0.6;                  // strength ≤ 0.6 cannot reach it: the optimum is the upper bound
  SimulatedAnnealingSettings s;
  s.maxNoEval = 200;
  const CalibrationResult r = calibrate::calibrate(p, s);
  EXPECT_LE(r.sa.x[0], 0.6);
  ASSERT_EQ(r.atBounds.size(), 1u);
  EXPECT_EQ(r.atBounds[0], "strengthCoefficient m");
  EXPECT_TRUE(std::isfinite(r.after.objective));
}

// The proximal term (CalibrationProblem::proximalCentre): the objective is the plain one plus
// w·Σ((x − c)/range)²; a coordinate the objective does not see (the strength of a muscle with no
// moment arm) ends at the centre, while the one it sees still reaches its optimum.
TEST(Calibration, ProximalTermHoldsWhatTheObjectiveDoesNotSee) {
  CalibrationProblem p = tinyProblem();
  CalibratedMtu n = p.start[0];
  n.name = "n";
  p.start.push_back(n);
  muscle::OpenLoopTrial& t = p.trials[0];
  t.lmt.conservativeResize(Eigen::NoChange, 2);
  t.lmt.col(1) = t.lmt.col(0);
  t.excitation.conservativeResize(Eigen::NoChange, 2);
  t.excitation.col(1) = t.excitation.col(0);
  t.momentArm[0].conservativeResize(Eigen::NoChange, 2);
  t.momentArm[0].col(1).setZero();
  t.hasExcitation = {1, 1};
  CalibrationParameter q = p.parameters[0];
  q.muscles = {1};
  q.label = "strengthCoefficient n";
  p.parameters.push_back(q);
  SimulatedAnnealingSettings s;
  s.maxNoEval = 4000;
  const CalibrationResult plain = calibrate::calibrate(p, s);
  EXPECT_EQ(plain.after.proximalTerm, 0);

  p.proximalCentre = Eigen::Vector2d(1.0, 1.7);
  p.proximalWeight = 0.1 * plain.after.objective;
  const CalibrationResult held = calibrate::calibrate(p, s, {}, &plain.sa.x);
  std::printf("without the term: strength m %.6f, n %.6f (objective %.6f); with it: m %.6f, n %.6f (proximal %.3g)\n", plain.sa.x[0],
              plain.sa.x[1], plain.after.objective, held.sa.x[0], held.sa.x[1], held.after.proximalTerm);
  EXPECT_NEAR(held.sa.x[1], 1.7, 1e-3);           // unseen: held at the centre
  EXPECT_NEAR(held.sa.x[0], plain.sa.x[0], 2e-3);  // seen: its optimum, the term's pull on it negligible
  const double d0 = (held.sa.x[0] - 1.0) / 2.0, d1 = (held.sa.x[1] - 1.7) / 2.0;
  EXPECT_NEAR(held.after.proximalTerm, p.proximalWeight * (d0 * d0 + d1 * d1), 1e-12);
  CalibrationObjective o(p);
  std::vector<CalibratedMtu> mtus;
  applyCoordinates(p, held.sa.x, mtus);
  EXPECT_NEAR(o(held.sa.x), o.evaluate(mtus).objective + held.after.proximalTerm, 1e-12);
  EXPECT_NEAR(held.after.objective, o(held.sa.x), 1e-12);
}

// The independent check of the objective: ours evaluated at the subject CEINMScalibrate itself wrote
// (calibratedSubject.xml), against the fopt CEINMS printed there (336.857; README: recomputed from
// its OLoffline outputs 336.8571, torque part 3.774, fibre-length penalty part 333.08). The MTU
// values come from CEINMS's file, not from our annealing, so the figure tests our objective (the
// open-loop simulation, the penalty, the torque term) at a point chosen by someone else.
TEST(Calibration, ObjectiveAtCeinmsCalibratedSubjectMatchesCeinms) {
  MYOKNEE_REQUIRE_DATA("ceinms/reference-calibration/calibratedSubject.xml");
  RefProblem r = loadReference();
  const io::CeinmsSubject cal = io::readCeinmsSubject(test::dataPath(std::string(kRef) + "/calibratedSubject.xml"));
  std::vector<CalibratedMtu> mtus = r.problem.start;
  int found = 0;
  for (auto& m : mtus)
    for (const auto& spec : cal.mtus)
      if (spec.name == m.name) {
        m.p = muscle::ceinmsMtuParameters(cal, spec);
        ++found;
      }
  ASSERT_EQ(found, 34);
  // Every calibrated coordinate inside its range (CEINMS's README: all 34 c1, c2, shapeFactor, lts).
  Eigen::VectorXd x = startCoordinates(r.problem);
  for (std::size_t i = 0; i < r.problem.parameters.size(); ++i) {
    const auto& q = r.problem.parameters[i];
    const double v = getMtuParameter(mtus[static_cast<std::size_t>(q.muscles.front())], q.kind);
    const double start = getMtuParameter(r.problem.start[static_cast<std::size_t>(q.muscles.front())], q.kind);
    x[static_cast<Eigen::Index>(i)] = q.relative ? v / start : v;
    EXPECT_GE(x[static_cast<Eigen::Index>(i)], q.lower - 1e-9 * std::abs(q.lower)) << q.label;
    EXPECT_LE(x[static_cast<Eigen::Index>(i)], q.upper + 1e-9 * std::abs(q.upper)) << q.label;
  }
  CalibrationObjective objective(r.problem);
  const CalibrationTerms terms = objective.evaluate(mtus);
  std::printf("at CEINMS's calibrated subject: objective %.6f (torque %.6f, penalty %.6f); CEINMS 336.857 (3.774 + 333.08)\n",
              terms.objective, terms.torqueTerm, terms.penaltyTerm);
  // The same point reached through the SA coordinates (applyCoordinates: what calibrate() evaluates).
  std::vector<CalibratedMtu> viaX;
  applyCoordinates(r.problem, x, viaX);
  const double fx = objective(x);
  std::printf("through the SA coordinates: %.6f\n", fx);
  MYOKNEE_FIGURE("objective", terms.objective);
  MYOKNEE_FIGURE("torque_term", terms.torqueTerm);
  MYOKNEE_FIGURE("penalty_term", terms.penaltyTerm);
  EXPECT_NEAR(fx, terms.objective, 1e-6 * terms.objective);
  // The torque term split by trial and DoF, ours and CEINMS's (recomputed here from its OLoffline
  // Torques.sto of this subject and the same ID moments: the README's 3.774), and the part of each
  // difference in the first 5 frames (the activation filter's start, where the uncalibrated
  // subject's moments already differ by 10 N·m).
  double ceinmsTorqueTerm = 0, startPart = 0;
  for (std::size_t t = 0; t < r.problem.trials.size(); ++t) {
    const auto& trial = r.problem.trials[t];
    const std::string name = trial.name.substr(trial.name.find("__") + 1);
    const io::Table ref = io::readCeinmsTable(test::dataPath(std::string(kRef) + "/results/cal/" + name + "/OLoffline/Torques.sto"));
    ASSERT_EQ(ref.rows(), trial.frames());
    const double nf = static_cast<double>(trial.frames());
    for (std::size_t k = 0; k < r.problem.dofs.size(); ++k) {
      const auto K = static_cast<Eigen::Index>(k);
      const int c = ref.requireColumn(r.problem.dofs[k]);
      const Eigen::VectorXd id = trial.idMoment.col(K);
      const double var = (id.array() - id.mean()).square().sum() / (nf - 1);
      double maxErr = 0, ours = 0, theirs = 0, oursStart = 0, theirsStart = 0;
      for (long f = 0; f < trial.frames(); ++f) {
        const double tau = objective.moments()[t](f, K), tauC = ref.data(f, c);
        maxErr = std::max(maxErr, std::abs(tau - tauC));
        const double eo = (id[f] - tau) * (id[f] - tau) / var / nf, ec = (id[f] - tauC) * (id[f] - tauC) / var / nf;
        ours += eo;
        theirs += ec;
        if (f < 5) oursStart += eo, theirsStart += ec;
      }
      ceinmsTorqueTerm += theirs;
      startPart += oursStart - theirsStart;
      std::printf("%s %s: RMSE vs ID %.4f N·m, largest |τ − τ_CEINMS| %.3g N·m; torque term ours %.4f, CEINMS's %.4f (first 5 frames: "
                  "%.4f, %.4f)\n", name.c_str(), r.problem.dofs[k].c_str(), terms.rmse[t][K], maxErr, ours, theirs, oursStart, theirsStart);
    }
  }
  std::printf("torque term: ours %.6f, CEINMS's recomputed %.6f (difference %.4f, of which %.4f in the first 5 frames of each trial); "
              "our penalty + CEINMS's torque term %.6f\n", terms.torqueTerm, ceinmsTorqueTerm, terms.torqueTerm - ceinmsTorqueTerm, startPart,
              terms.penaltyTerm + ceinmsTorqueTerm);
  MYOKNEE_FIGURE("ceinms_torque_term", ceinmsTorqueTerm);
  MYOKNEE_FIGURE("torque_term_difference_first_5_frames", startPart);
  // Asserted near what is achieved: 336.8076 against CEINMS's 336.857 (1.5e-4 relative; at the
  // uncalibrated subject 2319.822 against 2319.844). The whole difference is in the torque term:
  // our penalty plus CEINMS's own torque term is CEINMS's objective.
  EXPECT_NEAR(terms.objective, 336.857, 0.06);
  EXPECT_NEAR(terms.penaltyTerm, 333.08, 0.005);                      // 333.0830 (README: 333.08)
  EXPECT_NEAR(ceinmsTorqueTerm, 3.774, 0.0005);                       // 3.77409 (README: 3.774)
  EXPECT_NEAR(terms.penaltyTerm + ceinmsTorqueTerm, 336.857, 0.001);  // 336.85710
  EXPECT_NEAR(terms.torqueTerm, ceinmsTorqueTerm, 0.06);              // 3.7246 against 3.7741

  // Two readings of CEINMS's stepping that do not explain the rest (our moments' RMS difference from
  // CEINMS's, over both trials and the 4 DoFs): the filter stepped on every EMG sample (farther),
  // and each frame paired with the EMG 8 samples (one lmt frame) earlier or later (both farther).
  const auto rmsDifference = [&](const CalibrationProblem& p, double* objectiveOut) {
    CalibrationObjective o(p);
    *objectiveOut = o.evaluate(mtus).objective;
    double sum = 0;
    long n = 0;
    for (std::size_t t = 0; t < p.trials.size(); ++t) {
      const std::string name = p.trials[t].name.substr(p.trials[t].name.find("__") + 1);
      const io::Table ref = io::readCeinmsTable(test::dataPath(std::string(kRef) + "/results/cal/" + name + "/OLoffline/Torques.sto"));
      for (std::size_t k = 0; k < p.dofs.size(); ++k)
        for (long f = 0; f < p.trials[t].frames(); ++f, ++n)
          sum += std::pow(o.moments()[t](f, static_cast<Eigen::Index>(k)) - ref.data(f, ref.requireColumn(p.dofs[k])), 2);
    }
    return std::sqrt(sum / static_cast<double>(n));
  };
  double f0 = 0, fSample = 0, fEarlier = 0, fLater = 0;
  const double d0 = rmsDifference(r.problem, &f0);
  CalibrationProblem everySample = r.problem, earlier = r.problem, later = r.problem;
  for (auto& t : everySample.trials) t.framePacedActivation = false;
  for (auto& t : earlier.trials)
    for (auto& k : t.frameSample) k = std::max<long>(0, k - 8);
  for (auto& t : later.trials)
    for (auto& k : t.frameSample) k = std::min<long>(t.samples() - 1, k + 8);
  const double dSample = rmsDifference(everySample, &fSample), dEarlier = rmsDifference(earlier, &fEarlier),
               dLater = rmsDifference(later, &fLater);
  std::printf("RMS |τ − τ_CEINMS| over both trials and DoFs: as calibrated %.3f N·m (objective %.4f); filter on every EMG sample %.3f "
              "(%.4f); EMG 8 samples earlier %.3f (%.4f), later %.3f (%.4f)\n", d0, f0, dSample, fSample, dEarlier, fEarlier, dLater, fLater);
  MYOKNEE_FIGURE("moment_rms_difference", d0);
  MYOKNEE_FIGURE("objective_every_sample", fSample);
  EXPECT_LT(d0, dSample);
  EXPECT_LT(d0, dEarlier);
  EXPECT_LT(d0, dLater);
}
