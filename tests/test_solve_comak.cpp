// COMAK on P1_lenhart2015 / DM_bouncy1 against the seed authors' own implementation
// (dm-bouncy/reference-comak: OpenSim 4.5.1 + JAM, the same settings), and the solver's own checks.
#include "myoknee/io/emg_map.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/osim.h"
#include "myoknee/mechanics/equilibrium_residual.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/muscle/activation.h"
#include "myoknee/muscle/path.h"
#include "myoknee/solve/comak.h"
#include "myoknee/study/neural_scores.h"
#include "myoknee/tissue/contact_stage.h"
#include "myoknee/units.h"

#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

using namespace myoknee;

namespace {

struct DmBouncy {
  std::unique_ptr<const model::Model> model;
  io::Table ik;
  std::unique_ptr<mechanics::ExternalLoadSet> loads;
  mechanics::Trial trial;
};

/// The trial of the reference's settings: 0–0.8 s every 0.01 s, 6 Hz.
DmBouncy loadDmBouncy(const io::Table* emg = nullptr) {
  DmBouncy d;
  model::ModelSpec spec = io::readOsim(test::dataPath("dm-bouncy/model/P1_lenhart2015.osim"));
  io::readActuatorForceSet(test::dataPath("dm-bouncy/model/lenhart2015_reserve_actuators.xml"), spec);
  d.model = model::compile(spec);
  d.ik = io::readSto(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot"));
  d.loads = std::make_unique<mechanics::ExternalLoadSet>(*d.model,
                                                          io::readExternalLoads(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_grf_Setup.xml")));
  mechanics::TrialSettings ts;
  for (int i = 0; i <= 80; ++i) ts.times.push_back(0.01 * i);
  ts.inverseDynamics = ts.musclePaths = false;
  ts.electromechanicalDelay = 0;
  d.trial = mechanics::prepareTrial(*d.model, d.ik, d.loads.get(), emg, ts);
  return d;
}

/// The reference's settings (reference-comak/inputs/comak_settings.xml): use_muscle_physiology
/// (rigid-tendon active force, no passive force), contact energy weight 1, reserves weight 1000,
/// 25 iterations, ü tolerance 1.
solve::ComakSettings referenceSettings() {
  solve::ComakSettings s;
  s.muscleForce = solve::ComakMuscleForce::RigidTendon;
  s.contactEnergyWeight = 1;
  s.reserveWeight = 1000;
  s.maxIterations = 25;
  s.udotTolerance = 1;
  return s;
}

double rms(const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return std::sqrt((a - b).squaredNorm() / static_cast<double>(a.size())); }
double r2(const Eigen::VectorXd& est, const Eigen::VectorXd& ref) {
  return 1 - (est - ref).squaredNorm() / (ref.array() - ref.mean()).square().sum();
}

/// |total contact force| of pair k at the solution, at the reference's 101 JointMechanics times
/// (coordinates interpolated linearly between frames).
Eigen::VectorXd contactForceAt(const DmBouncy& d, const solve::ComakResult& r, int k, const std::vector<double>& times) {
  model::Data data(*d.model);
  Eigen::VectorXd out(static_cast<Eigen::Index>(times.size()));
  const double dt = r.time[1] - r.time[0];
  for (size_t i = 0; i < times.size(); ++i) {
    const int f0 = std::min(static_cast<int>(std::floor(times[i] / dt + 1e-9)), static_cast<int>(r.time.size()) - 2);
    const double w = (times[i] - r.time[static_cast<size_t>(f0)]) / dt;
    data.q = ((1 - w) * r.q.row(f0) + w * r.q.row(f0 + 1)).transpose();
    mechanics::calcPositionKinematics(*d.model, data);
    tissue::calcContactPair(*d.model, data, k);
    out[static_cast<Eigen::Index>(i)] = data.contacts[static_cast<size_t>(k)].total.force.norm();
  }
  return out;
}

struct PairComparison {
  std::string name;
  double peakOurs = 0, peakTheirs = 0, rmse = 0, r2 = 0;
  double peakError() const { return peakOurs / peakTheirs - 1; }
};

std::vector<PairComparison> compareContact(const DmBouncy& d, const solve::ComakResult& r) {
  const io::Table jm = io::readSto(test::dataPath("dm-bouncy/reference-comak/joint-mechanics/walking_ForceReporter_forces.sto"));
  std::vector<PairComparison> out;
  for (size_t k = 0; k < d.model->contacts().size(); ++k) {
    const auto& c = d.model->contacts()[k];
    const std::string base = c.parameters.name + "." + d.model->contactMeshes()[static_cast<size_t>(c.castingMesh)].mesh.name +
                             ".total.contact_force_";
    Eigen::VectorXd theirs(jm.rows());
    for (Eigen::Index i = 0; i < jm.rows(); ++i)
      theirs[i] = Eigen::Vector3d(jm.data(i, jm.requireColumn(base + "x")), jm.data(i, jm.requireColumn(base + "y")),
                                  jm.data(i, jm.requireColumn(base + "z")))
                      .norm();
    const Eigen::VectorXd ours = contactForceAt(d, r, static_cast<int>(k), jm.time);
    out.push_back({c.parameters.name, ours.maxCoeff(), theirs.maxCoeff(), rms(ours, theirs), r2(ours, theirs)});
  }
  return out;
}

/// Plain COMAK on dm-bouncy, computed once for the tests that use it.
const std::pair<DmBouncy*, solve::ComakResult>& plainComak() {
  static DmBouncy d = loadDmBouncy();
  static const std::pair<DmBouncy*, solve::ComakResult> result{&d, solve::solveComak(*d.model, d.trial, referenceSettings())};
  return result;
}

/// The first and second peak of a stance-like series: the largest value in the first and in the
/// second half of the trial (the reference's bouncy gait has both).
std::pair<double, double> peaks(const Eigen::VectorXd& v) {
  const Eigen::Index h = v.size() / 2;
  return {v.head(h).maxCoeff(), v.tail(v.size() - h).maxCoeff()};
}

}  // namespace

TEST(Comak, DmBouncyAgainstTheSeedAuthorsImplementation) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  MYOKNEE_REQUIRE_DATA("dm-bouncy/reference-comak/comak/walking_values.sto");
  const DmBouncy& d = *plainComak().first;
  const solve::ComakResult& r = plainComak().second;
  int iterations = 0;
  double worstPrimary = 0, worstSecondary = 0;
  for (const auto& f : r.frames) {
    iterations += f.iterations;
    worstPrimary = std::max(worstPrimary, f.maxPrimaryUdotError);
    worstSecondary = std::max(worstSecondary, f.maxSecondaryUdotError);
  }
  const double meanIterations = static_cast<double>(iterations) / static_cast<double>(r.frames.size());
  std::printf("settle %s (%d Newton iterations); %zu frames, %d unconverged, %.2f iterations a frame; worst ü error primary %.3g, "
              "secondary %.3g\n", mechanics::toString(r.settle.status), r.settle.newtonIterations, r.frames.size(), r.unconverged(),
              meanIterations, worstPrimary, worstSecondary);
  MYOKNEE_FIGURE("unconverged", r.unconverged());
  MYOKNEE_FIGURE("mean_iterations", meanIterations);
  MYOKNEE_FIGURE("worst_primary_udot_error", worstPrimary);
  MYOKNEE_FIGURE("worst_secondary_udot_error", worstSecondary);
  EXPECT_EQ(r.unconverged(), 0);
  EXPECT_LT(worstPrimary, 1.0);
  EXPECT_LT(worstSecondary, 1.0);
  EXPECT_LT(meanIterations, 4.5);

  // Secondary kinematics against the reference's (RMS over the 81 frames, and the mean difference).
  const io::Table ref = io::readSto(test::dataPath("dm-bouncy/reference-comak/comak/walking_values.sto"));
  ASSERT_EQ(ref.rows(), static_cast<Eigen::Index>(r.time.size()));
  // Asserted near what is achieved (deg or mm).
  const std::map<std::string, double> bound{{"knee_add_r", 0.6}, {"knee_rot_r", 0.8}, {"knee_tx_r", 2.2}, {"knee_ty_r", 0.4},
                                            {"knee_tz_r", 0.8},  {"pf_flex_r", 3.0},  {"pf_rot_r", 0.9}, {"pf_tilt_r", 1.0},
                                            {"pf_tx_r", 0.45},   {"pf_ty_r", 1.6},    {"pf_tz_r", 0.4}};
  for (model::CoordinateId c : r.secondary) {
    const model::Coordinate& coord = d.model->coordinate(c);
    const bool rot = coord.motionType == model::MotionType::Rotational;
    const double k = rot ? kRadToDeg : 1e3;
    const Eigen::VectorXd theirs = ref.data.col(ref.requireColumn(coord.name)) * (rot && ref.inDegrees ? kDegToRad : 1.0);
    const double e = rms(r.q.col(c.value), theirs) * k, mean = (r.q.col(c.value) - theirs).mean() * k;
    std::printf("  %-10s RMS %.2f %s (mean difference %+.2f)\n", coord.name.c_str(), e, rot ? "deg" : "mm", mean);
    MYOKNEE_FIGURE(coord.name + "_rms", e);
    EXPECT_LT(e, bound.at(coord.name)) << coord.name;
  }

  // Contact forces (|total|) against the reference's JointMechanicsTool on its own solution.
  for (const PairComparison& p : compareContact(d, r)) {
    std::printf("  %-15s peak ours %.0f N, theirs %.0f N (%+.1f %%); RMSE %.0f N, R² %.3f\n", p.name.c_str(), p.peakOurs, p.peakTheirs,
                100 * p.peakError(), p.rmse, p.r2);
    MYOKNEE_FIGURE(p.name + "_peak_N", p.peakOurs);
    MYOKNEE_FIGURE(p.name + "_reference_peak_N", p.peakTheirs);
    MYOKNEE_FIGURE(p.name + "_peak_error_percent", 100 * p.peakError());
    MYOKNEE_FIGURE(p.name + "_rmse_N", p.rmse);
    MYOKNEE_FIGURE(p.name + "_r2", p.r2);
    const double peakBound = p.name == "tf_contact_Lat" ? 0.15 : 0.08;
    EXPECT_LT(std::abs(p.peakError()), peakBound) << p.name;
    EXPECT_GT(p.r2, p.name == "pf_contact" ? 0.95 : 0.5) << p.name;
  }

  // Activations of the main muscles against the reference's, and the objective of each solution
  // (Σ V̂a² + 1000 Σc² + U, in the same terms) frame by frame.
  const io::Table refAct = io::readSto(test::dataPath("dm-bouncy/reference-comak/comak/walking_activations.sto"));
  for (const std::string name : {"vasmed_r", "vaslat_r", "vasint_r", "recfem_r", "bflh_r", "bfsh_r", "semimem_r", "semiten_r",
                                 "gasmed_r", "gaslat_r", "soleus_r", "tibant_r"}) {
    Eigen::Index j = -1;
    for (size_t m = 0; m < r.muscles.size(); ++m)
      if (d.model->muscle(r.muscles[m]).name == name) j = static_cast<Eigen::Index>(m);
    ASSERT_GE(j, 0) << name;
    const Eigen::VectorXd ours = r.activation.col(j), theirs = refAct.data.col(refAct.requireColumn("/forceset/" + name));
    std::printf("  %-10s activation R² %.3f (peak ours %.2f, theirs %.2f)\n", name.c_str(), r2(ours, theirs), ours.maxCoeff(),
                theirs.maxCoeff());
    MYOKNEE_FIGURE(name + "_activation_r2", r2(ours, theirs));
  }
  model::Data data(*d.model);
  double maxV = 0;
  for (model::MuscleId j : r.muscles)
    maxV = std::max(maxV, d.model->muscle(j).parameters.maxIsometricForce * d.model->muscle(j).parameters.optimalFibreLength);
  int lower = 0;
  for (size_t f = 0; f < r.time.size(); ++f) {
    const Eigen::Index fi = static_cast<Eigen::Index>(f);
    double objective[2] = {0, 0};  // ours, theirs
    for (size_t j = 0; j < r.muscles.size() + r.reserves.size(); ++j) {
      const bool isMuscle = j < r.muscles.size();
      const model::Muscle* mu = isMuscle ? &d.model->muscle(r.muscles[j]) : nullptr;
      const std::string name = isMuscle ? mu->name : d.model->actuator(r.reserves[j - r.muscles.size()]).name;
      const double w = isMuscle ? mu->parameters.maxIsometricForce * mu->parameters.optimalFibreLength / maxV : 1000.0;
      const double a = r.activation(fi, static_cast<Eigen::Index>(j)), b = refAct.data(fi, refAct.requireColumn("/forceset/" + name));
      objective[0] += w * a * a;
      objective[1] += w * b * b;
    }
    for (int who = 0; who < 2; ++who) {
      data.q = r.q.row(fi).transpose();
      if (who == 1)
        for (model::CoordinateId c : r.secondary) {
          const model::Coordinate& coord = d.model->coordinate(c);
          data.q[c.value] = ref.data(fi, ref.requireColumn(coord.name)) * (coord.motionType == model::MotionType::Rotational ? kDegToRad : 1.0);
        }
      mechanics::calcPositionKinematics(*d.model, data);
      tissue::calcContacts(*d.model, data);
      for (const auto& c : data.contacts) objective[who] += c.total.energy;
    }
    lower += objective[0] <= objective[1] ? 1 : 0;
  }
  std::printf("objective lower than the reference's own solution at %d of %zu frames\n", lower, r.time.size());
  MYOKNEE_FIGURE("frames_with_lower_objective", lower);
  EXPECT_GE(lower, 79);
}

TEST(Comak, EmgAssistedOnDmBouncyFollowsTheEmgAndMovesThePeaks) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_emg.sto");
  // The EMG envelopes through the upstream driver's map (15 channels → 23 muscles).
  const DmBouncy& plainD = *plainComak().first;
  const solve::ComakResult& plain = plainComak().second;
  const io::EmgMap map = io::readEmgMap(test::dataPath("dm-bouncy/trial/emg_to_muscle_map.csv"));
  const io::Table emg = study::emgPerMuscle(io::readSto(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_emg.sto")), map);
  DmBouncy d = loadDmBouncy(&emg);
  solve::ComakSettings s = referenceSettings();
  s.emgWeight = 1;
  const solve::ComakResult r = solve::solveComak(*d.model, d.trial, s);
  std::printf("EMG-assisted COMAK: %d of %zu frames unconverged\n", r.unconverged(), r.frames.size());
  for (const auto& f : r.frames)
    if (!f.converged())
      std::printf("  t %.2f %s after %d iterations: ü error primary %.3g secondary %.3g, last step %.3g\n", f.time, solve::toString(f.status),
                  f.iterations, f.maxPrimaryUdotError, f.maxSecondaryUdotError, f.lastStep);
  MYOKNEE_FIGURE("unconverged", r.unconverged());
  EXPECT_EQ(r.unconverged(), 0);

  // Activations against the EMG, per mapped muscle: RMSE and Pearson r, plain and EMG-assisted.
  double meanRmsePlain = 0, meanRmseEmg = 0, meanRPlain = 0, meanREmg = 0;
  int n = 0;
  for (size_t m = 0; m < r.muscles.size(); ++m) {
    const int mj = r.muscles[m].value;  // the trial's EMG columns are the model's muscles
    if (!d.trial.hasEmg[static_cast<size_t>(mj)]) continue;
    const Eigen::VectorXd e = d.trial.emg.col(mj), a = r.activation.col(static_cast<Eigen::Index>(m)),
                          a0 = plain.activation.col(static_cast<Eigen::Index>(m));
    const auto pearson = [&](const Eigen::VectorXd& x) {
      const Eigen::ArrayXd dx = x.array() - x.mean(), de = e.array() - e.mean();
      return (dx * de).sum() / std::sqrt(dx.square().sum() * de.square().sum());
    };
    std::printf("  %-12s RMSE %.3f (plain %.3f), r %.2f (plain %.2f)\n", d.model->muscles()[static_cast<size_t>(mj)].name.c_str(),
                rms(a, e), rms(a0, e), pearson(a), pearson(a0));
    meanRmseEmg += rms(a, e);
    meanRmsePlain += rms(a0, e);
    meanREmg += pearson(a);
    meanRPlain += pearson(a0);
    ++n;
  }
  meanRmseEmg /= n, meanRmsePlain /= n, meanREmg /= n, meanRPlain /= n;
  std::printf("  mean over %d muscles with EMG: RMSE %.3f (plain %.3f), Pearson r %.2f (plain %.2f)\n", n, meanRmseEmg, meanRmsePlain,
              meanREmg, meanRPlain);
  MYOKNEE_FIGURE("emg_muscles", n);
  MYOKNEE_FIGURE("mean_rmse", meanRmseEmg);
  MYOKNEE_FIGURE("mean_rmse_plain", meanRmsePlain);
  MYOKNEE_FIGURE("mean_pearson_r", meanREmg);
  MYOKNEE_FIGURE("mean_pearson_r_plain", meanRPlain);
  EXPECT_EQ(n, 23);
  EXPECT_LT(meanRmseEmg, 0.9 * meanRmsePlain);
  EXPECT_GT(meanREmg, meanRPlain);

  // Tibiofemoral peaks (first and second half of the trial) against plain COMAK; total = medial + lateral.
  std::vector<double> times;
  for (int i = 0; i <= 100; ++i) times.push_back(0.008 * i);
  const Eigen::VectorXd lat = contactForceAt(d, r, 0, times), med = contactForceAt(d, r, 1, times);
  const Eigen::VectorXd lat0 = contactForceAt(plainD, plain, 0, times), med0 = contactForceAt(plainD, plain, 1, times);
  const std::map<std::string, std::pair<Eigen::VectorXd, Eigen::VectorXd>> series{
      {"lateral", {lat, lat0}}, {"medial", {med, med0}}, {"total", {lat + med, lat0 + med0}}};
  // The changes achieved (%), asserted to ±2 points.
  const std::map<std::string, std::pair<double, double>> achieved{{"lateral", {4.1, -49.9}}, {"medial", {-1.4, 18.4}}, {"total", {-0.2, 4.2}}};
  for (const auto& [name, v] : series) {
    const auto [p1, p2] = peaks(v.first);
    const auto [q1, q2] = peaks(v.second);
    std::printf("  %-8s first peak %.0f N (plain %.0f, %+.1f %%), second %.0f N (plain %.0f, %+.1f %%)\n", name.c_str(), p1, q1,
                100 * (p1 / q1 - 1), p2, q2, 100 * (p2 / q2 - 1));
    MYOKNEE_FIGURE(name + "_first_peak_N", p1);
    MYOKNEE_FIGURE(name + "_first_peak_change_percent", 100 * (p1 / q1 - 1));
    MYOKNEE_FIGURE(name + "_second_peak_change_percent", 100 * (p2 / q2 - 1));
    EXPECT_NEAR(100 * (p1 / q1 - 1), achieved.at(name).first, 2.0) << name;
    EXPECT_NEAR(100 * (p2 / q2 - 1), achieved.at(name).second, 2.0) << name;
  }
}

// Activation dynamics inside COMAK (the seed's excitation → activation): the unknowns are the
// excitations u, the force comes from a = shape(α·u − β1·n(t−1) − β2·n(t−2)) (CEINMS's defaults
// C1 = C2 = −0.5, A = −1), linearised per SQP iteration. Every frame converges at COMAK's tolerance;
// the written activations are the filter run over the written excitations (the kernel of
// muscle/activation.h, independently stepped here); they lag the excitations by the filter's
// delay (DC group delay Σ p/(1 − p) = 2 samples for two poles at z = 0.5: 20 ms at 100 Hz).
// With the option off every figure above is unchanged (the off path is the plain COMAK's).
TEST(Comak, ActivationDynamicsOnDmBouncyConvergesAndActivationsLagExcitations) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  MYOKNEE_REQUIRE_DATA("dm-bouncy/reference-comak/joint-mechanics/walking_ForceReporter_forces.sto");
  const DmBouncy& d = *plainComak().first;
  const solve::ComakResult& plain = plainComak().second;
  solve::ComakSettings s = referenceSettings();
  s.activationDynamics.enabled = true;
  const solve::ComakResult r = solve::solveComak(*d.model, d.trial, s);
  int iterations = 0;
  double worstPrimary = 0, worstSecondary = 0;
  for (const auto& f : r.frames) {
    iterations += f.iterations;
    worstPrimary = std::max(worstPrimary, f.maxPrimaryUdotError);
    worstSecondary = std::max(worstSecondary, f.maxSecondaryUdotError);
    if (!f.converged())
      std::printf("  t %.2f %s after %d iterations: ü error primary %.3g secondary %.3g, last step %.3g\n", f.time, solve::toString(f.status),
                  f.iterations, f.maxPrimaryUdotError, f.maxSecondaryUdotError, f.lastStep);
  }
  const double meanIterations = static_cast<double>(iterations) / static_cast<double>(r.frames.size());
  std::printf("activation dynamics: %zu frames, %d unconverged, %.2f iterations a frame; worst ü error primary %.3g, secondary %.3g\n",
              r.frames.size(), r.unconverged(), meanIterations, worstPrimary, worstSecondary);
  MYOKNEE_FIGURE("unconverged", r.unconverged());
  MYOKNEE_FIGURE("mean_iterations", meanIterations);
  MYOKNEE_FIGURE("worst_primary_udot_error", worstPrimary);
  MYOKNEE_FIGURE("worst_secondary_udot_error", worstSecondary);
  EXPECT_EQ(r.unconverged(), 0);
  EXPECT_LT(std::max(worstPrimary, worstSecondary), 1.0);
  EXPECT_LT(meanIterations, 3.2);  // 2.89 achieved (plain: 3.94)
  ASSERT_EQ(r.excitation.rows(), r.activation.rows());
  ASSERT_EQ(r.excitation.cols(), static_cast<Eigen::Index>(r.muscles.size()));

  // The activations are the filter and shape run over the excitations (the first frame at rest).
  muscle::ActivationFilter filter = muscle::makeActivationFilter(-0.5, -0.5);
  filter.clampExcitation = false;
  double worstFilter = 0;
  for (Eigen::Index j = 0; j < r.excitation.cols(); ++j) {
    muscle::NeuralState st;
    for (Eigen::Index f = 0; f < r.excitation.rows(); ++f) {
      const double u = r.excitation(f, j);
      double n = u;
      if (f == 0) st = {u, u, u, u, 3};
      else n = muscle::stepNeural(filter, st, u);
      worstFilter = std::max(worstFilter, std::abs(muscle::exponentialActivation(n, -1) - r.activation(f, j)));
    }
  }
  std::printf("activations against the filter stepped over the excitations: worst %.3g\n", worstFilter);
  MYOKNEE_FIGURE("filter_worst_difference", worstFilter);
  EXPECT_LT(worstFilter, 1e-12);

  // The lag: the centroid delay, Σ t·w(t)/Σ w(t) of the neural activation n (w = n − min n) minus
  // that of the excitation. For a muscle at rest at both ends of the trial it equals the filter's
  // DC group delay, Σ p/(1 − p)·Δt = 20 ms for the two poles at z = 0.5 (a linear filter of unit DC
  // gain delays a signal's centroid by exactly that); the activation a = shape(n) is delayed about
  // as much. Muscles active at an end (bflh, semiten at the first frames) bias it and are listed.
  std::vector<double> restDelays;
  double worstDifference = 0;
  for (const std::string name : {"vasmed_r", "vaslat_r", "vasint_r", "recfem_r", "bflh_r", "bfsh_r", "semimem_r", "semiten_r",
                                 "gasmed_r", "gaslat_r", "soleus_r", "tibant_r"}) {
    Eigen::Index j = -1;
    for (size_t m = 0; m < r.muscles.size(); ++m)
      if (d.model->muscle(r.muscles[m]).name == name) j = static_cast<Eigen::Index>(m);
    ASSERT_GE(j, 0) << name;
    const Eigen::VectorXd u = r.excitation.col(j), a = r.activation.col(j);
    const Eigen::Index nf = u.size();
    Eigen::VectorXd n(nf);
    muscle::NeuralState st;
    for (Eigen::Index f = 0; f < nf; ++f) {
      if (f == 0) n[f] = u[f], st = {u[f], u[f], u[f], u[f], 3};
      else n[f] = muscle::stepNeural(filter, st, u[f]);
    }
    worstDifference = std::max(worstDifference, (a - u).cwiseAbs().maxCoeff());
    const auto centroid = [&](const Eigen::VectorXd& x) {
      double sw = 0, stw = 0;
      for (Eigen::Index f = 0; f < nf; ++f) sw += x[f] - x.minCoeff(), stw += d.trial.time[static_cast<size_t>(f)] * (x[f] - x.minCoeff());
      return stw / sw;
    };
    const double delayN = 1e3 * (centroid(n) - centroid(u)), delayA = 1e3 * (centroid(a) - centroid(u));
    const bool atRest = u.head(3).maxCoeff() < s.defaultLowerBound + 0.005 && u.tail(3).maxCoeff() < s.defaultLowerBound + 0.005;
    std::printf("  %-10s excitation peak %.2f, activation peak %.2f; centroid delay of n %.1f ms, of a %.1f ms%s\n", name.c_str(), u.maxCoeff(),
                a.maxCoeff(), delayN, delayA, atRest ? " (at rest at both ends)" : "");
    if (atRest) restDelays.push_back(delayN);
  }
  double meanDelay = 0, worstDelay = 0;
  for (double x : restDelays) meanDelay += x / static_cast<double>(restDelays.size()), worstDelay = std::max(worstDelay, std::abs(x - 20));
  std::printf("  %zu main muscles at rest at both ends: mean centroid delay %.2f ms (worst |delay − 20 ms| %.2f); largest |a − u| %.2f\n",
              restDelays.size(), meanDelay, worstDelay, worstDifference);
  MYOKNEE_FIGURE("muscles_at_rest_at_both_ends", static_cast<double>(restDelays.size()));
  MYOKNEE_FIGURE("mean_centroid_delay_ms", meanDelay);
  MYOKNEE_FIGURE("worst_centroid_delay_error_ms", worstDelay);
  MYOKNEE_FIGURE("largest_activation_minus_excitation", worstDifference);
  EXPECT_EQ(restDelays.size(), 4u);  // the three vasti and rectus femoris
  EXPECT_NEAR(meanDelay, 19.73, 0.2);
  EXPECT_LT(worstDelay, 1.2);        // 1.08 achieved (rectus femoris, not quite at rest at the end)

  // Contact-force peaks with activation dynamics, against plain COMAK and the reference.
  const std::vector<PairComparison> on = compareContact(d, r), off = compareContact(d, plain);
  for (size_t k = 0; k < on.size(); ++k) {
    const double change = 100 * (on[k].peakOurs / off[k].peakOurs - 1);
    std::printf("  %-15s peak %.0f N (plain %.0f N, %+.1f %%; reference %.0f N, %+.1f %%); R² against the reference %.3f\n", on[k].name.c_str(),
                on[k].peakOurs, off[k].peakOurs, change, on[k].peakTheirs, 100 * on[k].peakError(), on[k].r2);
    MYOKNEE_FIGURE(on[k].name + "_peak_N", on[k].peakOurs);
    MYOKNEE_FIGURE(on[k].name + "_peak_change_percent", change);
    MYOKNEE_FIGURE(on[k].name + "_peak_error_percent", 100 * on[k].peakError());
    MYOKNEE_FIGURE(on[k].name + "_r2", on[k].r2);
    // Achieved: lateral +5.1 %, medial +0.0 %, patellofemoral +3.4 % against plain COMAK; R² 0.81, 0.79, 0.987.
    const double achieved = on[k].name == "tf_contact_Lat" ? 5.1 : on[k].name == "tf_contact_Med" ? 0.0 : 3.4;
    EXPECT_NEAR(change, achieved, 1.0) << on[k].name;
    EXPECT_GT(on[k].r2, on[k].name == "pf_contact" ? 0.98 : 0.75) << on[k].name;
  }
}

// EMG-assisted COMAK with activation dynamics (the seed's formulation: the EMG envelopes track the
// excitations, the force follows the activation): every frame converges; the excitations follow
// the EMG at least as closely as the EMG-assisted activations without dynamics do, and the
// activations are the excitations' filtered lag.
TEST(Comak, EmgAssistedWithActivationDynamicsTracksTheEmgWithTheExcitations) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_emg.sto");
  const DmBouncy& plainD = *plainComak().first;
  const solve::ComakResult& plain = plainComak().second;
  const io::EmgMap map = io::readEmgMap(test::dataPath("dm-bouncy/trial/emg_to_muscle_map.csv"));
  const io::Table emg = study::emgPerMuscle(io::readSto(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_emg.sto")), map);
  DmBouncy d = loadDmBouncy(&emg);
  solve::ComakSettings s = referenceSettings();
  s.emgWeight = 1;
  const solve::ComakResult without = solve::solveComak(*d.model, d.trial, s);
  s.activationDynamics.enabled = true;
  const solve::ComakResult r = solve::solveComak(*d.model, d.trial, s);
  int iterations = 0;
  double worst = 0;
  for (const auto& f : r.frames) {
    iterations += f.iterations;
    worst = std::max({worst, f.maxPrimaryUdotError, f.maxSecondaryUdotError});
    if (!f.converged())
      std::printf("  t %.2f %s after %d iterations: ü error primary %.3g secondary %.3g\n", f.time, solve::toString(f.status), f.iterations,
                  f.maxPrimaryUdotError, f.maxSecondaryUdotError);
  }
  const double meanIterations = static_cast<double>(iterations) / static_cast<double>(r.frames.size());
  std::printf("EMG-assisted COMAK with activation dynamics: %d of %zu frames unconverged, %.2f iterations a frame, worst ü error %.3g\n",
              r.unconverged(), r.frames.size(), meanIterations, worst);
  MYOKNEE_FIGURE("unconverged", r.unconverged());
  MYOKNEE_FIGURE("mean_iterations", meanIterations);
  MYOKNEE_FIGURE("worst_udot_error", worst);
  EXPECT_EQ(r.unconverged(), 0);
  EXPECT_EQ(without.unconverged(), 0);
  EXPECT_LT(worst, 1.0);

  // Against the EMG, per mapped muscle: the excitations and activations with dynamics, the
  // activations without.
  const auto pearson = [](const Eigen::VectorXd& x, const Eigen::VectorXd& e) {
    const Eigen::ArrayXd dx = x.array() - x.mean(), de = e.array() - e.mean();
    return (dx * de).sum() / std::sqrt(dx.square().sum() * de.square().sum());
  };
  double rmseU = 0, rmseA = 0, rmseWithout = 0, rU = 0, rA = 0, rWithout = 0;
  int n = 0;
  for (size_t m = 0; m < r.muscles.size(); ++m) {
    const int mj = r.muscles[m].value;  // the trial's EMG columns are the model's muscles
    if (!d.trial.hasEmg[static_cast<size_t>(mj)]) continue;
    const Eigen::Index j = static_cast<Eigen::Index>(m);
    const Eigen::VectorXd e = d.trial.emg.col(mj), u = r.excitation.col(j), a = r.activation.col(j), w = without.activation.col(j);
    rmseU += rms(u, e), rmseA += rms(a, e), rmseWithout += rms(w, e);
    rU += pearson(u, e), rA += pearson(a, e), rWithout += pearson(w, e);
    ++n;
  }
  rmseU /= n, rmseA /= n, rmseWithout /= n, rU /= n, rA /= n, rWithout /= n;
  std::printf("  mean over %d muscles with EMG: excitations RMSE %.3f, r %.2f; activations RMSE %.3f, r %.2f; without dynamics RMSE %.3f, r %.2f\n",
              n, rmseU, rU, rmseA, rA, rmseWithout, rWithout);
  MYOKNEE_FIGURE("excitation_mean_rmse", rmseU);
  MYOKNEE_FIGURE("excitation_mean_pearson_r", rU);
  MYOKNEE_FIGURE("activation_mean_rmse", rmseA);
  MYOKNEE_FIGURE("activation_mean_pearson_r", rA);
  MYOKNEE_FIGURE("without_dynamics_mean_rmse", rmseWithout);
  MYOKNEE_FIGURE("without_dynamics_mean_pearson_r", rWithout);
  EXPECT_EQ(n, 23);
  EXPECT_NEAR(rmseU, 0.089, 0.003);
  EXPECT_NEAR(rU, 0.60, 0.02);
  EXPECT_NEAR(rmseWithout, 0.098, 0.003);  // the EMG-assisted test's figure
  EXPECT_LT(rmseU, rmseWithout);
  EXPECT_GT(rU, rWithout);

  // Tibiofemoral peaks (first and second half) against plain COMAK, as for EMG-assisted COMAK.
  std::vector<double> times;
  for (int i = 0; i <= 100; ++i) times.push_back(0.008 * i);
  const Eigen::VectorXd lat = contactForceAt(d, r, 0, times), med = contactForceAt(d, r, 1, times);
  const Eigen::VectorXd lat0 = contactForceAt(plainD, plain, 0, times), med0 = contactForceAt(plainD, plain, 1, times);
  const std::map<std::string, std::pair<Eigen::VectorXd, Eigen::VectorXd>> series{
      {"lateral", {lat, lat0}}, {"medial", {med, med0}}, {"total", {lat + med, lat0 + med0}}};
  for (const auto& [name, v] : series) {
    const auto [p1, p2] = peaks(v.first);
    const auto [q1, q2] = peaks(v.second);
    std::printf("  %-8s first peak %.0f N (plain %.0f, %+.1f %%), second %.0f N (plain %.0f, %+.1f %%)\n", name.c_str(), p1, q1,
                100 * (p1 / q1 - 1), p2, q2, 100 * (p2 / q2 - 1));
    MYOKNEE_FIGURE(name + "_first_peak_N", p1);
    MYOKNEE_FIGURE(name + "_first_peak_change_percent", 100 * (p1 / q1 - 1));
    MYOKNEE_FIGURE(name + "_second_peak_change_percent", 100 * (p2 / q2 - 1));
    // Achieved (%), asserted to ±2 points.
    const std::map<std::string, std::pair<double, double>> achieved{{"lateral", {30.8, 18.6}}, {"medial", {1.4, 37.9}}, {"total", {6.0, 27.8}}};
    EXPECT_NEAR(100 * (p1 / q1 - 1), achieved.at(name).first, 2.0) << name;
    EXPECT_NEAR(100 * (p2 / q2 - 1), achieved.at(name).second, 2.0) << name;
  }
}

// The linearisation each COMAK iteration's QP stands on, checked against full evaluations of the
// residual R (the equations of motion on the primary + secondary rows, as the solver builds them:
// mechanics::calcEquilibriumResidual, speeds q̇_s = Δq/Δt, the trial's loads) at a stance frame of
// dm-bouncy. The muscle columns r_m·Fmax are exact (R is linear in the tensions); the secondary
// columns ∂R/∂q_s (analytic contact stiffness + forward differences) predict a small step to
// at least second order. In accelerations: ü = M_ff⁻¹ R, the quantity COMAK's tolerance is on.
TEST(Comak, LinearisationPredictsTheFullEvaluation) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_IK.mot");
  const DmBouncy d = loadDmBouncy();
  const model::Model& m = *d.model;
  std::vector<model::CoordinateId> secondary, rows;
  for (const char* n : {"knee_add_r", "knee_rot_r", "knee_tx_r", "knee_ty_r", "knee_tz_r", "pf_flex_r", "pf_rot_r", "pf_tilt_r",
                        "pf_tx_r", "pf_ty_r", "pf_tz_r"})
    secondary.push_back(m.requireCoordinate(n, "test"));
  for (const char* n : {"hip_flex_r", "hip_add_r", "hip_rot_r", "knee_flex_r", "ankle_flex_r"}) rows.push_back(m.requireCoordinate(n, "test"));
  rows.insert(rows.end(), secondary.begin(), secondary.end());
  const Eigen::Index nr = static_cast<Eigen::Index>(rows.size()), ns = static_cast<Eigen::Index>(secondary.size());

  const int f = 20;  // 0.20 s, loaded stance
  const double dt = d.trial.time[1] - d.trial.time[0];
  model::Data data(m);
  data.q = d.trial.q.row(f).transpose();
  data.qdot = d.trial.qdot.row(f).transpose();
  data.qddot = d.trial.qddot.row(f).transpose();
  Eigen::VectorXd qPrev(ns);
  for (Eigen::Index i = 0; i < ns; ++i) {
    const int c = secondary[static_cast<size_t>(i)].value;
    qPrev[i] = d.trial.q(f - 1, c);
    data.qdot[c] = (data.q[c] - qPrev[i]) / dt;
    data.qddot[c] = 0;
  }
  mechanics::ResidualWorkspace ws(m, secondary, rows);
  mechanics::ResidualOptions opt = solve::ComakSettings{}.forces;
  opt.speedPerPosition = 1 / dt;
  mechanics::EquilibriumLoads loads;
  loads.tension = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(m.muscles().size()), 0.0);
  for (size_t j = 0; j < m.muscles().size(); ++j) loads.tension[static_cast<Eigen::Index>(j)] = 0.05 * m.muscles()[j].parameters.maxIsometricForce;
  const model::Data base = data;
  // Evaluates R at secondary coordinates q0 + dq (speeds following) and the given tensions.
  const auto evaluate = [&](const Eigen::VectorXd& dq, Eigen::VectorXd& R) {
    data = base;
    for (Eigen::Index i = 0; i < ns; ++i) {
      const int c = secondary[static_cast<size_t>(i)].value;
      data.q[c] += dq[i];
      data.qdot[c] = (data.q[c] - qPrev[i]) / dt;
    }
    mechanics::calcPositionKinematics(m, data);
    loads.external.clear();
    d.loads->calcLoads(m, data, d.trial.time[f], loads.external);
    mechanics::calcEquilibriumResidual(m, data, loads, opt, ws, R, true);
  };
  Eigen::VectorXd R0(nr), R1(nr);
  Eigen::MatrixXd J(nr, ns);
  evaluate(Eigen::VectorXd::Zero(ns), R0);
  mechanics::calcEquilibriumJacobian(m, data, loads, opt, ws, R0, J, true);
  // M_ff at the frame, for accelerations.
  SimTK::Matrix M;
  m.matter().calcM(data.state, M);
  Eigen::MatrixXd Mff(nr, nr);
  for (Eigen::Index i = 0; i < nr; ++i)
    for (Eigen::Index k = 0; k < nr; ++k) Mff(i, k) = M(static_cast<int>(m.coordinate(rows[static_cast<size_t>(i)]).q), static_cast<int>(m.coordinate(rows[static_cast<size_t>(k)]).q));
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(Mff);

  // Muscle columns: moment arm × Fmax per unit activation, against R after raising one muscle's
  // activation by 0.1 (its tension by 0.1·Fmax), for every muscle that spans a row.
  double worstMuscle = 0, largestColumn = 0;
  int checked = 0;
  Eigen::VectorXd arms(m.numCoordinates()), column(nr);
  for (size_t j = 0; j < m.muscles().size(); ++j) {
    const model::Muscle& mu = m.muscles()[j];
    data = base;
    mechanics::calcVelocityKinematics(m, data);
    muscle::calcPathState(m, data, mu.path, true, data.pathState);
    muscle::calcMomentArms(m, data, mu.path, data.pathState, arms);
    for (Eigen::Index i = 0; i < nr; ++i) column[i] = arms[rows[static_cast<size_t>(i)].value] * mu.parameters.maxIsometricForce;
    if (column.cwiseAbs().maxCoeff() == 0) continue;
    const double t0 = loads.tension[static_cast<Eigen::Index>(j)];
    loads.tension[static_cast<Eigen::Index>(j)] = t0 + 0.1 * mu.parameters.maxIsometricForce;
    evaluate(Eigen::VectorXd::Zero(ns), R1);
    loads.tension[static_cast<Eigen::Index>(j)] = t0;
    const Eigen::VectorXd predicted = lu.solve(R0 + 0.1 * column), full = lu.solve(R1);
    worstMuscle = std::max(worstMuscle, (predicted - full).cwiseAbs().maxCoeff());
    largestColumn = std::max(largestColumn, lu.solve(0.1 * column).cwiseAbs().maxCoeff());
    ++checked;
  }
  std::printf("muscle columns: %d muscles, worst |ü predicted − ü evaluated| %.3g (largest change %.3g) rad/s² or m/s²\n", checked,
              worstMuscle, largestColumn);
  MYOKNEE_FIGURE("muscle_columns_checked", checked);
  MYOKNEE_FIGURE("muscle_column_worst_udot_error", worstMuscle);
  MYOKNEE_FIGURE("muscle_column_largest_udot_change", largestColumn);
  EXPECT_GE(checked, 40);
  EXPECT_LT(worstMuscle, 1e-14 * largestColumn);  // round-off (1.3e-16 relative)

  // Secondary columns: a step along a fixed direction (1e-4 rad and 1e-5 m per coordinate,
  // alternating signs), and half of it: the prediction error falls at least quadratically.
  Eigen::VectorXd dir(ns);
  for (Eigen::Index i = 0; i < ns; ++i) {
    const bool translational = m.coordinate(secondary[static_cast<size_t>(i)]).motionType == model::MotionType::Translational;
    dir[i] = (i % 2 ? -1.0 : 1.0) * (translational ? 1e-5 : 1e-4) * (1 + 0.1 * static_cast<double>(i));
  }
  double err[2], change[2];
  for (int h = 0; h < 2; ++h) {
    const Eigen::VectorXd dq = dir * (h == 0 ? 1.0 : 0.5);
    evaluate(dq, R1);
    const Eigen::VectorXd predicted = lu.solve(R0 + J * dq), full = lu.solve(R1);
    err[h] = (predicted - full).cwiseAbs().maxCoeff();
    change[h] = (full - lu.solve(R0)).cwiseAbs().maxCoeff();
  }
  const double ratio = err[0] / err[1];
  std::printf("secondary columns: step 1: |ü error| %.3g of a change %.3g; half step: %.3g of %.3g; ratio %.2f\n", err[0], change[0],
              err[1], change[1], ratio);
  MYOKNEE_FIGURE("secondary_column_relative_error", err[0] / change[0]);
  MYOKNEE_FIGURE("secondary_column_relative_error_half_step", err[1] / change[1]);
  MYOKNEE_FIGURE("secondary_column_error_ratio", ratio);
  // Printed 1.7e-3 and 3.3e-4: at least second order (the ratio is 10, above 4, because the contact
  // part is exact for fixed hit triangles and the rest is a forward difference of step 1e-6).
  EXPECT_LT(err[0] / change[0], 2.5e-3);
  EXPECT_LT(err[1] / change[1], 5e-4);
  EXPECT_GT(ratio, 3.5);
}
