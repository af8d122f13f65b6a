// The EMG-assisted neural solution on real trials (issue 4): ps ss1/ss3 on GC5 with EMG from the
// c3d through our pipeline, and dm-bouncy on P1_lenhart2015 with its EMG envelopes. Prints torque
// RMSE against inverse dynamics and excitation R² against the (delayed) EMG per mapped muscle;
// on sample ps frames, the gradient solver's objective against a simulated-annealing search.
#include "myoknee/calibrate/simulated_annealing.h"
#include "myoknee/io/c3d.h"
#include "myoknee/io/c3d_export.h"
#include "myoknee/io/emg_map.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/joint_reaction.h"
#include "myoknee/mechanics/knee_compartments.h"
#include "myoknee/signal/emg.h"
#include "myoknee/solve/emg_assisted.h"
#include "myoknee/study/score.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace myoknee;

namespace {

/// 1 − SS_res/SS_tot and the squared Pearson correlation of x against the reference y.
void rSquared(const Eigen::VectorXd& x, const Eigen::VectorXd& y, double& r2, double& pearson2) {
  const double my = y.mean(), mx = x.mean();
  const double res = (x - y).squaredNorm(), tot = (y.array() - my).square().sum();
  r2 = 1 - res / tot;
  const double cxy = ((x.array() - mx) * (y.array() - my)).sum();
  pearson2 = cxy * cxy / (tot * (x.array() - mx).square().sum());
}

struct Summary {
  int unconverged = 0, maxIterations = 0;
  double meanIterations = 0;
  std::vector<double> torqueRmse;  ///< per tracked coordinate [N·m]
};

/// Prints the run and records its figures as `<key>_<quantity>` (unconverged, rmse_<coordinate>,
/// id_range_<coordinate>, r2_<muscle>, pearson_r2_<muscle>).
Summary report(const std::string& what, const std::string& key, const solve::EmgAssistedResult& r) {
  Summary s;
  for (const auto& f : r.frames) {
    s.unconverged += f.report.status == solve::SolveStatus::Converged ? 0 : 1;
    s.maxIterations = std::max(s.maxIterations, f.report.iterations);
    s.meanIterations += f.report.iterations;
  }
  s.meanIterations /= static_cast<double>(r.frames.size());
  for (const auto& f : r.frames)
    if (f.report.status != solve::SolveStatus::Converged)
      std::printf("  t = %.4f s: %s after %d iterations, f = %.6g, predicted decrease %.3g, max torque error %.3g\n", f.time,
                  solve::toString(f.report.status), f.report.iterations, f.report.objective, f.report.predictedDecrease,
                  f.report.maxTorqueError);
  std::printf("%s: %zu frames, %zu muscles (%d with EMG), %d not converged, iterations mean %.1f max %d\n", what.c_str(),
              r.frames.size(), r.muscles.size(), static_cast<int>(r.emgTarget.labels.size()), s.unconverged, s.meanIterations,
              s.maxIterations);
  std::printf("  torque RMSE vs ID [N·m]:");
  for (size_t k = 0; k < r.coordinates.size(); ++k) {
    const Eigen::VectorXd d = r.torque.data.col(static_cast<Eigen::Index>(k)) - r.inverseDynamics.data.col(static_cast<Eigen::Index>(k));
    const Eigen::VectorXd id = r.inverseDynamics.data.col(static_cast<Eigen::Index>(k));
    s.torqueRmse.push_back(std::sqrt(d.squaredNorm() / static_cast<double>(d.size())));
    std::printf(" %s %.2f (ID range %.1f)", r.coordinates[k].c_str(), s.torqueRmse.back(), id.maxCoeff() - id.minCoeff());
    MYOKNEE_FIGURE(key + "_rmse_" + r.coordinates[k], s.torqueRmse.back());
    MYOKNEE_FIGURE(key + "_id_range_" + r.coordinates[k], id.maxCoeff() - id.minCoeff());
  }
  MYOKNEE_FIGURE(key + "_unconverged", s.unconverged);
  MYOKNEE_FIGURE(key + "_frames", r.frames.size());
  MYOKNEE_FIGURE(key + "_muscles", r.muscles.size());
  MYOKNEE_FIGURE(key + "_muscles_with_emg", r.emgTarget.labels.size());
  std::printf("\n  excitation vs EMG, R² (Pearson r²):");
  for (size_t c = 0; c < r.emgTarget.labels.size(); ++c) {
    const int col = r.excitation.column(r.emgTarget.labels[c]);
    double r2, p2;
    rSquared(r.excitation.data.col(col), r.emgTarget.data.col(static_cast<Eigen::Index>(c)), r2, p2);
    std::printf(" %s %.3f (%.3f)", r.emgTarget.labels[c].c_str(), r2, p2);
    MYOKNEE_FIGURE(key + "_r2_" + r.emgTarget.labels[c], r2);
    MYOKNEE_FIGURE(key + "_pearson_r2_" + r.emgTarget.labels[c], p2);
  }
  std::printf("\n");
  return s;
}

/// PS EMG from the c3d through our pipeline, on the IK time base (t = 0 at the first TRC frame).
io::Table psExcitations(const std::string& trial, int trcStartFrame, const io::EmgMap& map, const model::Model& model) {
  const io::C3dFile c3d = io::readC3d(test::dataPath("ps/c3d/PS_ngait_og_" + trial + ".c3d"));
  io::Table raw = io::c3dAnalogTable(c3d, map.channels());
  const double shift = -(trcStartFrame - c3d.firstFrame) / c3d.frameRate;
  for (double& t : raw.time) t += shift;
  std::vector<std::string> names;
  for (const auto& m : model.muscles()) names.push_back(m.name);
  signal::EmgSettings settings;  // band-pass 30–300 Hz, notch 50 Hz, rectification, 6 Hz envelope, trial maximum
  return signal::calcExcitations(raw, {}, map, names, nullptr, settings).excitations;
}


/// The knee contact force (total |F|, medial, lateral by Winby's split, 20 mm each side) from the
/// left-knee joint reaction of GC5 with the solution's muscle forces (muscles not solved carry
/// none: none of them crosses the left knee), against the in vivo eTibia forces in percent of the
/// trial. Printed, not asserted: the issue asks for the figures.
struct ContactScore {
  double totalPearson = 0, totalPeakRatio = 0;
};

ContactScore reportContactVsETibia(const model::Model& model, const io::Table& ik, const mechanics::ExternalLoadSet& loads,
                                   const solve::EmgAssistedResult& r, const std::string& trial) {
  ContactScore out;
  io::Table forces;
  forces.time = r.force.time;
  for (const auto& m : model.muscles()) forces.labels.push_back(m.name);
  forces.data = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(forces.time.size()), static_cast<Eigen::Index>(forces.labels.size()));
  for (size_t c = 0; c < r.muscles.size(); ++c)
    forces.data.col(forces.requireColumn(r.muscles[c])) = r.force.data.col(static_cast<Eigen::Index>(c));
  mechanics::JointReactionTrialSettings js;
  js.joints = {"walker_knee_l"};
  const auto jr = mechanics::runJointReactionTrial(model, ik, &loads, forces, js);
  const std::string k = "walker_knee_l_on_tibia_l_in_tibia_l_";
  mechanics::KneeCompartmentGeometry g;
  g.side = mechanics::KneeSide::Left;
  const Eigen::Index n = jr.loads.rows();
  Eigen::VectorXd total(n), medial(n), lateral(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    auto at = [&](const char* c) { return jr.loads.data(i, jr.loads.requireColumn(k + c)); };
    const auto f = mechanics::calcKneeCompartmentForces(SimTK::Vec3(at("fx"), at("fy"), at("fz")), SimTK::Vec3(at("mx"), 0, 0), g);
    total[i] = f.total, medial[i] = f.medial, lateral[i] = f.lateral;
  }
  const io::Table et = io::readSto(test::dataPath("ps/etibia/PS_ngait_og_" + trial + "_etibia.sto"));
  const double bw = 75 * 9.81;
  for (const auto& [name, ours] : {std::pair<const char*, const Eigen::VectorXd*>{"F_total", &total}, {"F_medial", &medial},
                                   {"F_lateral", &lateral}}) {
    const Eigen::VectorXd meas = et.data.col(et.requireColumn(name));
    const study::AlignedSeries a = study::alignInPercent(jr.loads.time, *ours, et.time, meas);
    const study::FitScore fit = study::calcFit(a.estimate, a.reference);
    std::printf("  %s EMG-assisted %s vs eTibia: RMSE %.0f N = %.3f BW, R² %.3f (Pearson %.3f); peak ours %.0f N, measured %.0f N\n",
                trial.c_str(), name, fit.rmse, fit.rmse / bw, fit.r2, fit.pearsonR2, a.estimate.maxCoeff(), a.reference.maxCoeff());
    const std::string p = trial + "_" + name;
    MYOKNEE_FIGURE(p + "_rmse", fit.rmse);
    MYOKNEE_FIGURE(p + "_rmse_bw", fit.rmse / bw);
    MYOKNEE_FIGURE(p + "_r2", fit.r2);
    MYOKNEE_FIGURE(p + "_pearson_r2", fit.pearsonR2);
    MYOKNEE_FIGURE(p + "_peak_ours", a.estimate.maxCoeff());
    MYOKNEE_FIGURE(p + "_peak_measured", a.reference.maxCoeff());
    if (std::string(name) == "F_total") out.totalPearson = fit.pearsonR2, out.totalPeakRatio = a.estimate.maxCoeff() / a.reference.maxCoeff();
  }
  return out;
}

}  // namespace

TEST(EmgAssisted, PsGc5LeftLegWithC3dEmg) {
  MYOKNEE_REQUIRE_DATA("ps/c3d/PS_ngait_og_ss1.c3d");
  const auto model = model::compile(io::readOsim(test::dataPath("ps/models/GC5.osim")));
  const io::EmgMap map = io::readEmgMap(std::string(MYOKNEE_SOURCE_DIR) + "/tests/fixtures/ps_emg_map.csv");
  const std::pair<std::string, int> trials[] = {{"ss1", 618}, {"ss3", 513}};
  for (const auto& [trial, trcStart] : trials) {
    const io::Table ik = io::readSto(test::dataPath("ps/ik/PS_ngait_og_" + trial + "_kinematics.mot"));
    const io::ExternalLoads ext = io::readExternalLoads(test::dataPath("ps/grf/PS_ngait_og_" + trial + "_External_Forces.xml"),
                                                        test::dataPath("ps/grf/PS_ngait_og_" + trial + "_kinetics.mot"));
    const mechanics::ExternalLoadSet loads(*model, ext);
    const io::Table ex = psExcitations(trial, trcStart, map, *model);
    solve::EmgAssistedSettings s;
    s.coordinates = {"hip_flexion_l", "knee_angle_l", "ankle_angle_l"};
    s.trial.startTime = ik.time.front();
    s.trial.endTime = ik.time.back();

    // Sample frames: the gradient solution against simulated annealing (CEINMS's per-frame
    // settings: T 20, rt 0.3, NS 15, NT 5, ε 1e-3) on the same frame and history, SA started
    // from the EMG (muscles with EMG) and 0.1 (the others).
    int checked = 0;
    const bool isSs1 = trial == "ss1";  // a lambda cannot capture the structured binding before C++20 (clang)
    const solve::EmgAssistedObserver sa = [&](int frame, const solve::EmgAssistedFrameInput& in,
                                              const solve::EmgAssistedFrameSolver& solver, const Eigen::VectorXd& e,
                                              const solve::EmgAssistedFrameReport& rep) {
      if (!isSs1 || (frame != 15 && frame != 60 && frame != 110)) return;
      const Eigen::Index n = e.size();
      solve::EmgAssistedEvaluation ev(static_cast<int>(n), static_cast<int>(in.tauId.size()));
      const calibrate::Objective f = [&](const Eigen::VectorXd& x) {
        return solve::calcEmgAssistedObjective(solver.curves(), solver.muscles(), in, s.weights, x, ev);
      };
      Eigen::VectorXd x0(n);
      for (Eigen::Index j = 0; j < n; ++j) x0[j] = std::isnan(in.emg[j]) ? 0.1 : in.emg[j];
      const calibrate::SimulatedAnnealingSettings settings;
      const auto r = calibrate::simulatedAnnealing(f, x0, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Ones(n), settings);
      std::printf("  ss1 frame %d (t = %.4f s, %ld variables): gradient f = %.4f in %d iterations; SA f = %.4f after %ld "
                  "evaluations (%s); max |e_grad − e_SA| = %.3f\n",
                  frame, 0.0 + frame / 120.0, static_cast<long>(n), rep.objective, rep.iterations, r.f, r.evaluations,
                  r.converged ? "converged" : "budget spent", (r.x - e).cwiseAbs().maxCoeff());
      std::printf("    gradient status %s, relative gap (f_grad − f_SA)/f_SA = %.2e\n", solve::toString(rep.status),
                  (rep.objective - r.f) / r.f);
      const std::string fk = "sa_frame_" + std::to_string(frame);
      MYOKNEE_FIGURE(fk + "_relative_gap", (rep.objective - r.f) / r.f);
      MYOKNEE_FIGURE(fk + "_sa_evaluations", r.evaluations);
      MYOKNEE_FIGURE(fk + "_gradient_iterations", rep.iterations);
      MYOKNEE_FIGURE(fk + "_gradient_converged", rep.status == solve::SolveStatus::Converged ? 1 : 0);
      EXPECT_LE(rep.objective, r.f * (1 + 5e-6)) << "frame " << frame;  // gaps −1.2e-7 … +1.2e-6
      ++checked;
    };
    const solve::EmgAssistedResult r = solve::runEmgAssistedTrial(*model, ik, &loads, ex, s, sa);
    const Summary sum = report("ps " + trial + " assisted (α 1, β 5, γ 10)", trial + "_assisted", r);
    // The moments are met to a few N·m (the ID ranges are 65–160 N·m): RMSE hip 0.49 / 0.38, knee
    // 4.4 / 4.0, ankle 1.4 / 2.1 N·m (ss1 / ss3). Every frame converges since the local model is
    // solved through its dual (solve/low_rank_box_qp.h); with the dense QP, whose answer was
    // inexact at the noise floor, 3 of 132 (ss1) and 4 of 130 (ss3) line searches failed.
    ASSERT_EQ(sum.torqueRmse.size(), 3u);
    EXPECT_LT(sum.torqueRmse[0], 1.0);
    EXPECT_LT(sum.torqueRmse[1], 6.0);
    EXPECT_LT(sum.torqueRmse[2], 3.0);
    EXPECT_EQ(sum.unconverged, 0);
    EXPECT_EQ(r.frames.size(), ik.time.size());
    if (std::filesystem::exists(test::dataPath("ps/etibia/PS_ngait_og_" + trial + "_etibia.sto"))) {
      // Uncalibrated: about 2.8× the measured peak, but the shape is followed (Pearson 0.68).
      const ContactScore c = reportContactVsETibia(*model, ik, loads, r, trial);
      MYOKNEE_FIGURE(trial + "_F_total_peak_ratio", c.totalPeakRatio);
      EXPECT_GT(c.totalPearson, 0.6);
      EXPECT_GT(c.totalPeakRatio, 2.0);
    }
    if (trial == "ss1") {
      EXPECT_EQ(checked, 3);
    }

    solve::EmgAssistedSettings h = s;
    h.mode = solve::EmgAssistedMode::Hybrid;
    const solve::EmgAssistedResult rh = solve::runEmgAssistedTrial(*model, ik, &loads, ex, h);
    const Summary sh = report("ps " + trial + " hybrid (α 1, β 5)", trial + "_hybrid", rh);
    EXPECT_EQ(rh.frames.size(), ik.time.size());
    // Fixed EMG muscles reproduce their EMG exactly.
    for (const auto& name : rh.emgTarget.labels)
      EXPECT_LT((rh.excitation.data.col(rh.excitation.column(name)) - rh.emgTarget.data.col(rh.emgTarget.column(name))).cwiseAbs().maxCoeff(),
                1e-12);
    (void)sh;
  }
}

TEST(EmgAssisted, DmBouncyOnLenhart2015) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_emg.sto");
  const auto model = model::compile(io::readOsim(test::dataPath("dm-bouncy/model/P1_lenhart2015.osim")));
  const io::Table ik = io::readSto(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot"));
  const io::ExternalLoads ext = io::readExternalLoads(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_grf_Setup.xml"));
  const mechanics::ExternalLoadSet loads(*model, ext);
  const io::EmgMap map = io::readEmgMap(test::dataPath("dm-bouncy/trial/emg_to_muscle_map.csv"));
  const io::Table emg = io::readSto(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_emg.sto"));
  io::Table ex;  // envelopes as given, one column per mapped muscle
  ex.source = emg.source;
  ex.time = emg.time;
  ex.data.resize(emg.rows(), static_cast<Eigen::Index>(map.entries.size()));
  for (size_t i = 0; i < map.entries.size(); ++i) {
    ex.labels.push_back(map.entries[i].muscle);
    ex.data.col(static_cast<Eigen::Index>(i)) = emg.data.col(emg.requireColumn(map.entries[i].channel));
  }
  solve::EmgAssistedSettings s;
  // Primary coordinates as the upstream COMAK setup; the 11 secondary knee coordinates follow the file.
  s.coordinates = {"hip_flex_r", "hip_add_r", "hip_rot_r", "knee_flex_r", "ankle_flex_r"};
  s.trial.startTime = 0.0;
  s.trial.endTime = 0.8;
  // Without folding, the vasti (inserted on the patella) have no moment arm about knee_flex_r:
  // the patella moves by its own prescribed coordinates.
  const solve::EmgAssistedResult plain = solve::runEmgAssistedTrial(*model, ik, &loads, ex, s);
  const Summary sp = report("dm-bouncy assisted, secondary coordinates only prescribed", "prescribed", plain);
  // Without the vasti's knee moment the knee is not met (23.2 N·m RMSE; 15 frames not converged).
  EXPECT_GT(sp.torqueRmse[3], 15.0);
  for (const auto& w : plain.warnings) std::printf("  %s\n", w.c_str());
  EXPECT_LT(plain.excitation.column("vasmed_r"), 0);

  s.secondaryCoordinates = {"knee_add_r", "knee_rot_r", "knee_tx_r", "knee_ty_r", "knee_tz_r", "pf_flex_r",
                            "pf_rot_r",   "pf_tilt_r",  "pf_tx_r",   "pf_ty_r",   "pf_tz_r"};
  s.secondaryDriver = "knee_flex_r";
  const solve::EmgAssistedResult r = solve::runEmgAssistedTrial(*model, ik, &loads, ex, s);
  const Summary sum = report("dm-bouncy assisted (α 1, β 5, γ 10), secondary coordinates folded onto knee_flex_r", "folded", r);
  std::printf("  cubic fit RMS of the secondary coordinates on knee_flex_r (rad or m):");
  double fitRad = 0, fitM = 0;
  for (size_t i = 0; i < r.secondaryFitRms.size(); ++i) {
    std::printf(" %s %.2e", s.secondaryCoordinates[i].c_str(), r.secondaryFitRms[i]);
    const std::string& n = s.secondaryCoordinates[i];
    const bool translational = n.find("_tx_") != std::string::npos || n.find("_ty_") != std::string::npos || n.find("_tz_") != std::string::npos;
    double& w = translational ? fitM : fitRad;
    w = std::max(w, r.secondaryFitRms[i]);
  }
  std::printf("\n  worst cubic fit RMS %.3g rad, %.3g m\n", fitRad, fitM);
  MYOKNEE_FIGURE("secondary_fit_rms_rad", fitRad);
  MYOKNEE_FIGURE("secondary_fit_rms_m", fitM);
  EXPECT_LT(fitRad, 4e-3);
  EXPECT_LT(fitM, 2e-4);
  for (const auto& w : r.warnings) std::printf("  %s\n", w.c_str());
  EXPECT_GE(r.excitation.column("vasmed_r"), 0);
  EXPECT_EQ(sum.unconverged, 0);  // 2 of 97 with the dense QP
  // Folding brings the knee moment within a few N·m (1.00 N·m RMSE, ID range 69 N·m); the hip
  // within 0.4 N·m; the ankle 5.0 N·m.
  EXPECT_LT(sum.torqueRmse[3], 2.0);
  for (int k = 0; k < 3; ++k) EXPECT_LT(sum.torqueRmse[static_cast<size_t>(k)], 0.8);
  EXPECT_LT(sum.torqueRmse[4], 8.0);
}
