// CEINMS's execution from CEINMS's own files (issue 12 item 4), against CEINMS's own execution
// outputs (shared/data/ceinms/reference-calibration/results: Torques.sto of CEINMS HEAD, Release,
// on the uncalibrated subject and on the subject CEINMS calibrated): open-loop offline and online,
// and the EMG-assisted hybrid (α 1, β 2, γ 3, stiff tendon) on Running1, the calibration trial,
// and on the held-out Running3 and FastWalking1. Prints the torque RMS against inverse dynamics
// (ours and CEINMS's), the largest torque difference from CEINMS, and for EMG-assisted the sum of
// the per-frame objective against CEINMS's torque term alone; on sample frames the SQP's
// objective against simulated annealing on the same frame and history.
#include "myoknee/calibrate/simulated_annealing.h"
#include "myoknee/io/ceinms.h"
#include "myoknee/io/ceinms_calibration.h"
#include "myoknee/solve/ceinms_execution.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

using namespace myoknee;

namespace {

const std::string kRef = "ceinms/reference-calibration/";

struct Execution {
  solve::CeinmsExecutionResult result;
  io::Table ceinms;  ///< CEINMS's Torques.sto of the same setup
};

/// The setup setup_<subject>_<trial>_<mode>.xml: our execution and CEINMS's torques.
Execution execute(const std::string& subject, const std::string& trial, const std::string& mode, const solve::EmgAssistedObserver& observer = {}) {
  const auto setup = io::readCeinmsExecutionSetup(test::dataPath(kRef + "setup_" + subject + "_" + trial + "_" + mode + ".xml"));
  Execution r;
  r.result = solve::runCeinmsExecution(io::readCeinmsSubject(setup.subjectFile), io::readCeinmsExcitationMap(setup.excitationGeneratorFile),
                                       io::readCeinmsExecution(setup.executionFile), io::readCeinmsInputData(setup.inputDataFile), trial, {},
                                       observer);
  r.ceinms = io::readCeinmsTable(test::dataPath(kRef + "results/" + subject + "/" + trial + "/" + mode + "/Torques.sto"));
  return r;
}

struct Comparison {
  std::map<std::string, double> rmsOurs, rmsCeinms, maxDifference;
  double torqueTermOurs = 0, torqueTermCeinms = 0;  ///< Σ over frames and DoFs of (τ_ID − τ)²
};

/// Compares our torques and CEINMS's against the external torques, frame by frame (same times).
Comparison compare(const Execution& r, const std::string& key) {
  const solve::EmgAssistedResult& o = r.result.run;
  Comparison c;
  EXPECT_EQ(r.ceinms.rows(), o.torque.rows());
  for (std::size_t k = 0; k < o.coordinates.size(); ++k) {
    const std::string& dof = o.coordinates[k];
    const Eigen::Index ck = r.ceinms.requireColumn(dof);
    double ours = 0, theirs = 0, diff = 0;
    for (Eigen::Index f = 0; f < o.torque.rows(); ++f) {
      EXPECT_NEAR(r.ceinms.time[static_cast<std::size_t>(f)], o.torque.time[static_cast<std::size_t>(f)], 1e-9);
      const double id = o.inverseDynamics.data(f, static_cast<Eigen::Index>(k));
      const double a = o.torque.data(f, static_cast<Eigen::Index>(k)) - id, b = r.ceinms.data(f, ck) - id;
      ours += a * a;
      theirs += b * b;
      diff = std::max(diff, std::abs(a - b));
    }
    c.torqueTermOurs += ours;
    c.torqueTermCeinms += theirs;
    const double n = static_cast<double>(o.torque.rows());
    c.rmsOurs[dof] = MYOKNEE_FIGURE(key + "_" + dof + "_rms", std::sqrt(ours / n));
    c.rmsCeinms[dof] = MYOKNEE_FIGURE(key + "_" + dof + "_rms_ceinms", std::sqrt(theirs / n));
    c.maxDifference[dof] = MYOKNEE_FIGURE(key + "_" + dof + "_max_diff_ceinms", diff);
    std::printf("  %s %-10s RMS vs ID ours %7.2f  CEINMS %7.2f N·m; largest |ours − CEINMS| %6.2f N·m\n", key.c_str(), dof.c_str(),
                c.rmsOurs[dof], c.rmsCeinms[dof], diff);
  }
  return c;
}

int unconverged(const solve::EmgAssistedResult& r) { return r.unconverged(); }

}  // namespace

TEST(CeinmsExecution, OpenLoopOnRunning1AgainstCeinms) {
  MYOKNEE_REQUIRE_DATA(kRef + "setup_uncal__Running1__OLoffline.xml");
  // Offline (whole-trial velocity spline) and online (the last 15 frames), uncalibrated and
  // calibrated by CEINMS (its calibratedSubject.xml): the open-loop torques as CEINMS computes them.
  // The uncalibrated offline figures are the calibration's open-loop figures (test_calibrate_calibration.cpp).
  for (const std::string subject : {"uncal", "cal"})
    for (const std::string mode : {"OLoffline", "OL"}) {
      const Execution r = execute(subject, "_Running1_", mode);
      EXPECT_TRUE(r.result.run.frames.empty());
      EXPECT_EQ(r.result.run.torque.rows(), 78);
      const Comparison c = compare(r, subject + "_" + mode);
      // Within 4 N·m of CEINMS's RMS on every DoF (largest gap 3.7, cal hip_fe; the activation's
      // start-up, validation.md), and the knee as achieved.
      for (const auto& [dof, rms] : c.rmsOurs) EXPECT_NEAR(rms, c.rmsCeinms.at(dof), 4.0) << subject << " " << mode << " " << dof;
      const double knee = subject == "uncal" ? (mode == "OL" ? 94.39 : 94.41) : (mode == "OL" ? 59.55 : 59.73);
      EXPECT_NEAR(c.rmsOurs.at("R_knee_fe"), knee, 0.006) << subject << " " << mode;
    }
}

TEST(CeinmsExecution, EmgAssistedOnRunning1BelowCeinmsObjective) {
  MYOKNEE_REQUIRE_DATA(kRef + "setup_uncal__Running1__EA.xml");
  for (const std::string subject : {"uncal", "cal"}) {
    // Sample frames of the calibrated run: the SQP against simulated annealing with CEINMS's
    // per-frame settings (T 20, rt 0.3, NS 15, NT 5, ε 1e-3) on the same frame and history.
    const solve::EmgAssistedObserver sa = [&](int frame, const solve::EmgAssistedFrameInput& in, const solve::EmgAssistedFrameSolver& solver,
                                              const Eigen::VectorXd& e, const solve::EmgAssistedFrameReport& rep) {
      if (subject != "cal" || (frame != 20 && frame != 50)) return;
      const Eigen::Index n = e.size();
      solve::EmgAssistedEvaluation ev(static_cast<int>(n), static_cast<int>(in.tauId.size()));
      const solve::EmgAssistedWeights w{1, 2, 3};
      const calibrate::Objective f = [&](const Eigen::VectorXd& x) {
        // Variables are every MTU; those the execution fixes are ignored by the objective.
        return solve::calcEmgAssistedObjective(solver.curves(), solver.muscles(), in, w, x, ev);
      };
      Eigen::VectorXd x0(n);
      for (Eigen::Index j = 0; j < n; ++j) x0[j] = std::isnan(in.emg[j]) ? 0.1 : in.emg[j];
      const auto r = calibrate::simulatedAnnealing(f, x0, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Ones(n), {});
      const double gap = (rep.objective - r.f) / r.f;
      MYOKNEE_FIGURE("sa_frame_" + std::to_string(frame) + "_relative_gap", gap);
      // Frame 20: the SQP is lower than SA (gap −2.5e-4). Frame 50: SA finds another basin, the
      // medial gluteus' middle part at full excitation against 0.216 (its EMG), 0.22 % lower; the SQP
      // started there stays there: the objective is not convex in e (the exponential activation
      // shape), and the SQP's first-order point is a local minimum.
      EXPECT_LE(gap, frame == 20 ? -2.4e-4 : 2.2e-3) << "frame " << frame;
    };
    const Execution r = execute(subject, "_Running1_", "EA", sa);
    const solve::EmgAssistedResult& o = r.result.run;
    ASSERT_EQ(o.frames.size(), 78u);
    double objective = 0, iterations = 0;
    for (const auto& f : o.frames) objective += f.report.objective, iterations += f.report.iterations;
    const Comparison c = compare(r, subject + "_EA");
    MYOKNEE_FIGURE(subject + "_EA_unconverged", unconverged(o));
    MYOKNEE_FIGURE(subject + "_EA_mean_iterations", iterations / 78);
    MYOKNEE_FIGURE(subject + "_EA_objective_sum", objective);
    MYOKNEE_FIGURE(subject + "_EA_torque_term_sum", c.torqueTermOurs);
    MYOKNEE_FIGURE(subject + "_EA_ceinms_torque_term_sum", c.torqueTermCeinms);
    std::printf("%s EA: %d of 78 frames not converged, %.2f iterations a frame; Σ objective %.1f (torque term %.1f) against "
                "CEINMS's torque term alone %.1f\n",
                subject.c_str(), unconverged(o), iterations / 78, objective, c.torqueTermOurs, c.torqueTermCeinms);
    // CEINMS's objective is at least its torque term: ours, whole, is below it.
    EXPECT_LT(objective, c.torqueTermCeinms * (subject == "uncal" ? 0.9995 : 0.82));
    EXPECT_EQ(unconverged(o), 0);  // calibrated: 2 with the dense QP in place of the dual solver
    // The adjusted excitations stay in [0, 1]; the synthesised psoas and iliacus are used.
    EXPECT_GE(o.excitation.data.minCoeff(), 0.0);
    EXPECT_LE(o.excitation.data.maxCoeff(), 1.0);
    EXPECT_GT(o.excitation.data.col(o.excitation.requireColumn("psoas_r")).maxCoeff(), 0.01);
    const double knee = subject == "uncal" ? 92.02 : 35.21;
    EXPECT_NEAR(c.rmsOurs.at("R_knee_fe"), knee, 0.01);
  }
}

TEST(CeinmsExecution, EmgAssistedOnTheOtherTrialsAgainstCeinms) {
  MYOKNEE_REQUIRE_DATA(kRef + "setup_cal__Running3__EA.xml");
  // Running3 was held out of the calibration; FastWalking1 was in it. Calibrated subject.
  for (const std::string trial : {"_Running3_", "_FastWalking1_"}) {
    const Execution r = execute("cal", trial, "EA");
    const Comparison c = compare(r, "cal" + trial + "EA");
    double objective = 0;
    for (const auto& f : r.result.run.frames) objective += f.report.objective;
    MYOKNEE_FIGURE("cal" + trial + "EA_unconverged", unconverged(r.result.run));
    MYOKNEE_FIGURE("cal" + trial + "EA_objective_sum", objective);
    MYOKNEE_FIGURE("cal" + trial + "EA_ceinms_torque_term_sum", c.torqueTermCeinms);
    std::printf("cal %s EA: %d of %zu frames not converged; Σ objective %.1f against CEINMS's torque term alone %.1f\n", trial.c_str(),
                unconverged(r.result.run), r.result.run.frames.size(), objective, c.torqueTermCeinms);
    EXPECT_LT(objective, c.torqueTermCeinms * (trial == "_Running3_" ? 0.97 : 0.83));
    EXPECT_EQ(unconverged(r.result.run), 0);  // 1 and 9 with the dense QP in place of the dual solver
    EXPECT_NEAR(c.rmsOurs.at("R_knee_fe"), trial == "_Running3_" ? 110.01 : 8.24, 0.01);
  }
}

TEST(CeinmsExecution, BadExecutionFilesAreReported) {
  const auto dir = test::tempDir("ceinms-execution-bad");
  auto file = [&](const std::string& name, const std::string& body) {
    test::writeText(dir / name, "<?xml version=\"1.0\"?>\n<execution><NMSmodel>" + body);
    return (dir / name).string();
  };
  const std::string hybrid = "<type><hybrid><alpha>1</alpha><beta>2</beta><gamma>3</gamma><synthMTUs>a</synthMTUs>";
  test::expectInputError([&] { io::readCeinmsExecution(file("a.xml", "<type><closedLoop/></type></NMSmodel><online/></execution>")); },
                         {"a.xml", "<NMSmodel><type>", "<openLoop/> or <hybrid>"});
  test::expectInputError(
      [&] { io::readCeinmsExecution(file("b.xml", hybrid + "<adjustMTUs>a</adjustMTUs></hybrid></type></NMSmodel><online/></execution>")); },
      {"b.xml", "MTU a is in both"});
  test::expectInputError(
      [&] { io::readCeinmsExecution(file("c.xml", hybrid + "</hybrid></type><tendon><integrationElastic/></tendon></NMSmodel><online/></execution>")); },
      {"c.xml", "<integrationElastic> is not supported"});
  test::expectInputError([&] { io::readCeinmsExecution(file("d.xml", hybrid + "</hybrid></type></NMSmodel><offline/></execution>")); },
                         {"d.xml", "runs <online/> only"});
  test::expectInputError(
      [&] { io::readCeinmsExecution(file("e.xml", "<type><hybrid><alpha>1</alpha><beta>x</beta><gamma>3</gamma></hybrid></type></NMSmodel><online/></execution>")); },
      {"e.xml", "<beta>", "expected a finite number"});
  test::expectInputError([&] { io::readCeinmsExecution(file("f.xml", "<type><openLoop/></type></NMSmodel></execution>")); },
                         {"f.xml", "<online/> or <offline/>"});

  MYOKNEE_REQUIRE_DATA(kRef + "setup_uncal__Running1__EA.xml");
  const auto setup = io::readCeinmsExecutionSetup(test::dataPath(kRef + "setup_uncal__Running1__EA.xml"));
  const io::CeinmsSubject subject = io::readCeinmsSubject(setup.subjectFile);
  const io::CeinmsExcitationMap map = io::readCeinmsExcitationMap(setup.excitationGeneratorFile);
  const io::CeinmsInputData input = io::readCeinmsInputData(setup.inputDataFile);
  io::CeinmsExecution e = io::readCeinmsExecution(setup.executionFile);
  e.adjustMtus.push_back("no_such_mtu");
  test::expectInputError([&] { solve::runCeinmsExecution(subject, map, e, input, "Running1"); }, {"<adjustMTUs>", "no_such_mtu", "<mtuSet>"});
  e = io::readCeinmsExecution(setup.executionFile);
  e.synthMtus = {"psoas_r"};
  e.adjustMtus.push_back("illiacus_r");  // no EMG in the generator
  test::expectInputError([&] { solve::runCeinmsExecution(subject, map, e, input, "Running1"); }, {"illiacus_r", "has no EMG", "<synthMTUs>"});
}
