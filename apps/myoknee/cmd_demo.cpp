// myoknee demo: the whole pipeline on the embedded demo leg and its synthetic trial, with
// nothing from outside the project. Writes the inputs it made and every output into --out.
#include "commands.h"

#include "myoknee/demo/demo_knee.h"
#include "myoknee/demo/demo_model.h"
#include "myoknee/error.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/table.h"
#include "myoknee/io/trc.h"
#include "myoknee/mechanics/external_loads.h"
#include "myoknee/mechanics/inverse_dynamics_trial.h"
#include "myoknee/mechanics/inverse_kinematics.h"
#include "myoknee/mechanics/joint_mechanics.h"
#include "myoknee/mechanics/joint_reaction.h"
#include "myoknee/mechanics/knee_compartments.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/output_set.h"
#include "myoknee/solve/static_optimization.h"
#include "myoknee/solve/comak.h"
#include "myoknee/solve/comak_tables.h"
#include "myoknee/solve/emg_assisted.h"
#include "myoknee/study/neural_scores.h"
#include "myoknee/units.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <limits>

namespace myoknee::cli {

namespace {

namespace fs = std::filesystem;

struct DemoArgs {
  std::string out = "demo-out";
  bool overwrite = false;
};

/// Largest |a − b| over a column present in both tables (matched by label), per label.
double maxColumnDifference(const io::Table& a, const io::Table& b, const std::string& label) {
  const int ca = a.requireColumn(label), cb = b.requireColumn(label);
  return (a.data.col(ca) - b.data.col(cb)).cwiseAbs().maxCoeff();
}

/// The first and second peak of a knee contact column: its largest value in the first and in the
/// second half of stance [tOn, tOff] (the windows 0–50 % and 50–100 % the study scores contact in).
struct StancePeaks {
  double first = 0, second = 0;
};

StancePeaks stancePeaks(const io::Table& contact, const std::string& label, double tOn, double tOff) {
  const int c = contact.requireColumn(label);
  const double mid = 0.5 * (tOn + tOff);
  StancePeaks p{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (size_t f = 0; f < contact.time.size(); ++f) {
    const double t = contact.time[f], v = contact.data(static_cast<Eigen::Index>(f), c);
    if (t >= tOn && t <= mid) p.first = std::max(p.first, v);
    if (t >= mid && t <= tOff) p.second = std::max(p.second, v);
  }
  return p;
}

/// The knee contact forces of a solution's muscle and actuator forces (`myoknee jcf`'s table: the
/// knee_r reaction on the tibia, total, compressive, medial, lateral by Winby's split, N and BW).
io::Table kneeContact(const model::Model& model, const io::Table& coordinates, const mechanics::ExternalLoadSet& loads,
                      const io::Table& forces, double lowpass, double bodyWeight, const std::string& what) {
  mechanics::JointReactionTrialSettings js;
  js.trial.lowpassCutoff = lowpass;
  js.joints = {"knee_r"};
  js.missingMusclesAreZero = true;  // EMG-assisted writes its solved muscles only
  const mechanics::JointReactionTrialResult r = mechanics::runJointReactionTrial(model, coordinates, &loads, forces, js);
  const mechanics::KneeCompartmentGeometry geometry;  // Winby's distances, as jcf's defaults
  io::Table t = mechanics::kneeContactTable(model, r, geometry, bodyWeight);
  t.comments = {"Knee contact force on the tibia (tibia frame, compressive positive), N and body weights (_BW): as myoknee jcf.",
                fmt::format("method=Winby2009 medial_distance={} m lateral_distance={} m body_weight={} N (model mass x |g|)",
                            geometry.medialDistance, geometry.lateralDistance, bodyWeight),
                "myoknee demo: the knee_r joint reaction with the muscle forces of " + what};
  return t;
}

/// COMAK on the demo leg with its 12-DoF knee (demo/demo_knee.h): the IK coordinates with the
/// secondary ones solved, the same ground reaction; the joint mechanics at the solution.
struct DemoComak {
  std::shared_ptr<const model::Model> model;
  solve::ComakResult result;
  io::Table values, activation, force, convergence;  ///< COMAK's tables (solve/comak_tables.h)
  io::Table contact, ligaments;                      ///< the joint mechanics at the solution
  io::Table tibiofemoral, patellofemoral;            ///< total/medial/lateral, total [N]
  int retried = 0;                                   ///< frames solved after a retry
  double seconds = 0;
};

DemoComak runDemoComak(const io::Table& coordinates, const io::ExternalLoads& grf, double lowpass) {
  const auto t0 = std::chrono::steady_clock::now();
  DemoComak d;
  d.model = model::compile(demo::makeDemoKneeLegSpec());
  const model::Model& m = *d.model;
  const mechanics::ExternalLoadSet loads(m, grf);
  mechanics::TrialSettings ts;
  ts.lowpassCutoff = lowpass;
  ts.inverseDynamics = ts.musclePaths = false;
  const mechanics::Trial trial = mechanics::prepareTrial(m, demo::withSecondaryColumns(m, coordinates), &loads, nullptr, ts);
  const solve::ComakSettings s = demo::demoKneeComakSettings(m);
  d.result = solve::solveComak(m, trial, s, [](const solve::ComakFrameReport& f, int i, int n) {
    if (!f.converged())
      spdlog::warn("COMAK frame {}/{} (t = {:.3f} s) not converged: {} after {} iterations, largest ü error {:.3g}", i + 1, n, f.time,
                   solve::toString(f.status), f.iterations, std::max(f.maxPrimaryUdotError, f.maxSecondaryUdotError));
  });
  for (const auto& w : d.result.warnings) spdlog::warn("COMAK: {}", w);
  for (const auto& f : d.result.frames) d.retried += f.attempts > 1 && f.converged();
  d.values = solve::comakValuesTable(m, d.result);
  d.activation = solve::comakActuatorTable(m, d.result, false);
  d.force = solve::comakActuatorTable(m, d.result, true);
  d.convergence = solve::comakConvergenceTable(d.result);
  const mechanics::JointMechanicsTables jm = mechanics::calcJointMechanics(m, d.result.time, d.result.q, d.result.qdot);
  d.contact = jm.contact;
  d.ligaments = jm.ligaments;
  d.tibiofemoral = mechanics::tibiofemoralContact(d.contact, {"tf_contact"}, "knee_r");
  d.patellofemoral = io::makeTable("patellofemoral contact force", {"total"}, d.contact.time);
  for (Eigen::Index f = 0; f < d.contact.rows(); ++f) {
    double s2 = 0;
    for (const char* x : {"x", "y", "z"})
      s2 += std::pow(d.contact.data(f, d.contact.requireColumn(std::string("pf_contact.patella_cartilage.total.contact_force_") + x)), 2);
    d.patellofemoral.data(f, 0) = std::sqrt(s2);
  }
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return d;
}

int runDemo(const DemoArgs& a) {
  const fs::path dir(a.out);
  if (fs::exists(dir) && !fs::is_empty(dir) && !a.overwrite)
    throw InputError(inputMessage(a.out, "", "output folder exists and is not empty; pass --overwrite to replace its files"));
  io::OutputSet outputs(a.overwrite);
  outputs.folder(a.out);
  for (const char* name : {"demo_markers.trc", "demo_coordinates_true.mot", "demo_grf.mot", "demo_external_loads.xml", "demo_ik.mot",
                           "demo_ik_marker_errors.sto", "demo_id.sto", "demo_so_activation.sto", "demo_so_force.sto",
                           "demo_so_muscle_moments.sto", "demo_emg_envelopes.sto", "demo_emg_map.csv",
                           "demo_emg_assisted_excitation.sto", "demo_emg_assisted_force.sto", "demo_emg_assisted_moments.sto",
                           "demo_so_knee_contact_forces.sto", "demo_emg_assisted_knee_contact_forces.sto",
                           "demo_comak_values.sto", "demo_comak_activation.sto", "demo_comak_force.sto",
                           "demo_comak_convergence.sto", "demo_comak_contact.sto", "demo_comak_ligaments.sto",
                           "demo_comak_knee_contact_forces.sto",
                           "demo_scores_so.csv", "demo_scores_emg_assisted.csv"})
    outputs.add((dir / name).string());
  auto output = [&](const std::string& name) { return outputs.stage((dir / name).string()); };
  const auto t0 = std::chrono::steady_clock::now();

  // The model (with muscles and reserves) and a synthetic trial: true coordinates, noisy
  // markers, a ground reaction force, EMG envelopes for eight muscles.
  model::ModelSpec spec = demo::makeDemoLegSpec();
  demo::addDemoMuscles(spec);
  const auto model = model::compile(spec);
  const demo::DemoTrial trial = demo::makeDemoTrial(*model, 1.0, 100.0);
  spdlog::info("demo model '{}': {} bodies, {} coordinates, {} markers, {:.2f} kg", model->name(), model->numBodies() - 1,
               model->numCoordinates(), model->numMarkers(), model->totalMass());
  io::writeTrc(trial.markers, output("demo_markers.trc"));
  io::writeSto(trial.coordinates, output("demo_coordinates_true.mot"));
  io::writeSto(trial.loads.data, output("demo_grf.mot"));
  io::writeExternalLoads(trial.loads, output("demo_external_loads.xml"), "demo_grf.mot");

  // Inverse kinematics from the noisy markers (every marker weight 1).
  const mechanics::IKProblem problem = mechanics::makeIKProblem(*model, trial.markers, nullptr);
  const mechanics::IKResult ik =
      mechanics::runInverseKinematics(*model, trial.markers, problem, trial.markers.time.front(), trial.markers.time.back());
  io::writeSto(ik.coordinates, output("demo_ik.mot"));
  io::writeSto(ik.markerErrors, output("demo_ik_marker_errors.sto"));
  int unconverged = 0;
  for (const auto& st : ik.status) unconverged += st.converged ? 0 : 1;
  const Eigen::MatrixXd qIk = mechanics::coordinatesFromTable(*model, ik.coordinates);
  const Eigen::MatrixXd qTrue = mechanics::coordinatesFromTable(*model, trial.coordinates);
  double worstAngle = 0, worstTranslation = 0;
  for (int c = 0; c < model->numCoordinates(); ++c) {
    const double e = (qIk.col(c) - qTrue.col(c)).cwiseAbs().maxCoeff();
    if (model->coordinates()[c].motionType == model::MotionType::Rotational) worstAngle = std::max(worstAngle, e);
    else worstTranslation = std::max(worstTranslation, e);
  }

  // The trial, prepared once from the IK result (OpenSim's filtering, inverse dynamics, muscle
  // paths); inverse dynamics of the true kinematics for comparison.
  const mechanics::ExternalLoadSet loads(*model, trial.loads);
  mechanics::TrialSettings s;
  s.lowpassCutoff = 6;
  mechanics::Trial prepared = mechanics::prepareTrial(*model, ik.coordinates, &loads, nullptr, s);
  const io::Table id = mechanics::inverseDynamicsTable(*model, prepared);
  io::writeSto(id, output("demo_id.sto"));
  s.musclePaths = false;
  const io::Table idTrue = mechanics::inverseDynamicsTable(*model, mechanics::prepareTrial(*model, trial.coordinates, &loads, nullptr, s));

  // Static optimisation (OpenSim 3.3 convention, warm-started QPs).
  const solve::StaticOptimizationResult so = solve::solveStaticOptimization(*model, prepared, solve::StaticOptimizationSettings{});
  io::writeSto(so.activation, output("demo_so_activation.sto"));
  io::writeSto(so.force, output("demo_so_force.sto"));
  io::writeSto(so.muscleMoment, output("demo_so_muscle_moments.sto"));
  int soOptimal = 0, soIterations = 0;
  for (const auto& f : so.frames) soOptimal += f.status == solve::QPStatus::Optimal ? 1 : 0, soIterations += f.iterations;

  // Synthetic EMG and its channel → muscle map, written as users bring them.
  const demo::DemoEmg emg = demo::makeDemoEmg(prepared.time);
  io::writeSto(emg.envelopes, output("demo_emg_envelopes.sto"));
  {
    io::AtomicFile mapFile(output("demo_emg_map.csv"));
    mapFile.stream() << "emg_channel,muscle\n";
    for (const auto& e : emg.map.entries) mapFile.stream() << e.channel << "," << e.muscle << "\n";
    mapFile.commit();
  }
  const io::Table emgMuscles = study::emgPerMuscle(emg.envelopes, emg.map);

  // The EMG-assisted neural solution (CEINMS, elastic tendon, activation dynamics) on the same
  // trial, tracking the synthetic EMG of the eight muscles that have it.
  solve::EmgAssistedSettings eas;
  eas.coordinates = {"hip_flexion_r", "knee_angle_r", "ankle_angle_r"};
  mechanics::setTrialEmg(*model, emgMuscles, eas.trial.electromechanicalDelay, prepared);
  const solve::EmgAssistedResult ea = solve::solveEmgAssisted(*model, prepared, eas);
  io::writeSto(ea.excitation, output("demo_emg_assisted_excitation.sto"));
  io::writeSto(ea.force, output("demo_emg_assisted_force.sto"));
  io::writeSto(ea.torque, output("demo_emg_assisted_moments.sto"));
  const int eaUnconverged = ea.unconverged();

  // The knee contact force of each solution: the knee joint reaction with its muscle forces, split
  // into medial and lateral (Winby), as `myoknee jcf` computes it; peaks in the two halves of stance.
  const double bodyWeight = model->totalMass() * model->gravity().norm();
  const io::Table soContact = kneeContact(*model, ik.coordinates, loads, so.force, s.lowpassCutoff, bodyWeight, "static optimisation");
  const io::Table eaContact = kneeContact(*model, ik.coordinates, loads, ea.force, s.lowpassCutoff, bodyWeight, "EMG-assisted");
  io::writeSto(soContact, output("demo_so_knee_contact_forces.sto"));
  io::writeSto(eaContact, output("demo_emg_assisted_knee_contact_forces.sto"));
  // COMAK on the 12-DoF knee.
  const DemoComak comak = runDemoComak(ik.coordinates, trial.loads, s.lowpassCutoff);
  io::writeSto(comak.values, output("demo_comak_values.sto"));
  io::writeSto(comak.activation, output("demo_comak_activation.sto"));
  io::writeSto(comak.force, output("demo_comak_force.sto"));
  io::writeSto(comak.convergence, output("demo_comak_convergence.sto"));
  io::writeSto(comak.contact, output("demo_comak_contact.sto"));
  io::writeSto(comak.ligaments, output("demo_comak_ligaments.sto"));
  io::writeSto(comak.tibiofemoral, output("demo_comak_knee_contact_forces.sto"));

  double stanceOn = std::numeric_limits<double>::infinity(), stanceOff = -stanceOn;
  const int grfY = trial.loads.data.requireColumn("ground_force_vy");
  for (size_t f = 0; f < trial.loads.data.time.size(); ++f)
    if (trial.loads.data.data(static_cast<Eigen::Index>(f), grfY) > 0)
      stanceOn = std::min(stanceOn, trial.loads.data.time[f]), stanceOff = std::max(stanceOff, trial.loads.data.time[f]);

  // Scores of each neural solution: activations (SO) or excitations (EMG-assisted) vs EMG, muscle
  // moments vs inverse dynamics.
  study::ScoreSettings scoreSettings;
  scoreSettings.alignment = study::Alignment::Time;
  const std::vector<std::string> moments = {"hip_flexion_r_moment", "knee_angle_r_moment", "ankle_angle_r_moment"};
  std::vector<study::NeuralSolutionScores> scored;
  scored.push_back(study::scoreNeuralSolution({"so", &so.activation, &so.muscleMoment, &so.momentTarget}, emgMuscles, moments,
                                              scoreSettings));
  scored.push_back(study::scoreNeuralSolution({"emg_assisted", &ea.excitation, &ea.torque, &ea.inverseDynamics}, emgMuscles,
                                              moments, scoreSettings));
  for (const auto& sc : scored) {
    std::vector<study::ColumnScore> all = sc.emg;
    all.insert(all.end(), sc.moments.begin(), sc.moments.end());
    io::AtomicFile f(output("demo_scores_" + sc.name + ".csv"));
    f.stream() << study::scoresToCsv(all);
    f.commit();
  }

  outputs.commit();

  auto peak = [&](const std::string& label) {
    const auto col = id.data.col(id.requireColumn(label));
    return std::max(-col.minCoeff(), col.maxCoeff());
  };
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fmt::print("\nmyoknee demo — {} frames in {:.2f} s, outputs in {}\n", id.rows(), secs, dir.string());
  fmt::print("  inverse kinematics: {} frames, {} not converged; marker RMS mean {:.2f} mm, max {:.2f} mm\n", ik.status.size(),
             unconverged, 1e3 * mechanics::meanMarkerRms(ik.markerErrors), 1e3 * ik.markerErrors.data.col(2).maxCoeff());
  fmt::print("  coordinates vs the truth: worst angle {:.2f} deg, worst translation {:.2f} mm\n", worstAngle * kRadToDeg,
             1e3 * worstTranslation);
  fmt::print("  knee moment from IK vs from the true kinematics: max difference {:.2f} N·m\n",
             maxColumnDifference(id, idTrue, "knee_angle_r_moment"));
  fmt::print("  inverse dynamics (6 Hz): peak |moment| hip flexion {:.1f}, knee {:.1f}, ankle {:.1f} N·m\n",
             peak("hip_flexion_r_moment"), peak("knee_angle_r_moment"), peak("ankle_angle_r_moment"));
  auto reserve = [&](const std::string& name) {
    return so.force.data.col(so.force.requireColumn(name)).cwiseAbs().maxCoeff();
  };
  fmt::print("  static optimisation ({} muscles): {}/{} frames optimal, {:.1f} active-set changes a frame; largest reserve "
             "hip {:.2f}, knee {:.2f}, ankle {:.2f} N·m\n",
             model->muscles().size(), soOptimal, so.frames.size(), static_cast<double>(soIterations) / so.frames.size(),
             reserve("reserve_hip_flexion_r"), reserve("reserve_knee_angle_r"), reserve("reserve_ankle_angle_r"));
  fmt::print("  EMG-assisted ({} muscles, {} with EMG): {}/{} frames converged\n", ea.muscles.size(),
             std::count(ea.hasEmg.begin(), ea.hasEmg.end(), 1), ea.frames.size() - eaUnconverged, ea.frames.size());
  {
    const int frames = static_cast<int>(comak.result.frames.size()), bad = comak.result.unconverged();
    double reserve = 0;
    for (size_t k = 0; k < comak.result.reserves.size(); ++k)
      reserve = std::max(reserve, comak.force.data.col(static_cast<Eigen::Index>(comak.result.muscles.size() + k)).cwiseAbs().maxCoeff());
    fmt::print("  COMAK on a 12-DoF knee ({} muscles; {} secondary coordinates solved with them, held by contact and {} ligaments):\n"
               "    {}/{} frames converged ({} after a retry), {:.0f} ms a frame; largest reserve {:.2f} N·m or N\n",
               comak.result.muscles.size(), comak.result.secondary.size(), comak.model->ligaments().size(), frames - bad, frames,
               comak.retried, 1e3 * comak.seconds / std::max(frames, 1), reserve);
  }
  fmt::print("  knee contact force in stance ({:.2f}–{:.2f} s), first / second peak, in N and in BW = the model's weight, {:.0f} N:\n",
             stanceOn, stanceOff, bodyWeight);
  const std::tuple<const char*, const io::Table*, const char*> contacts[] = {
      {"static optimisation", &soContact, "knee_r_F_"}, {"EMG-assisted", &eaContact, "knee_r_F_"}, {"COMAK, 12-DoF knee", &comak.tibiofemoral, ""}};
  for (const auto& [name, table, prefix] : contacts) {
    fmt::print("    {:<20}", std::string(name) + ":");
    for (const char* part : {"total", "medial", "lateral"}) {
      const StancePeaks p = stancePeaks(*table, std::string(prefix) + part, stanceOn, stanceOff);
      fmt::print(" {} {:.0f} / {:.0f} N ({:.2f} / {:.2f} BW){}", part, p.first, p.second, p.first / bodyWeight, p.second / bodyWeight,
                 std::string(part) == "lateral" ? "" : ",");
    }
    fmt::print("\n");
  }
  const StancePeaks pf = stancePeaks(comak.patellofemoral, "total", stanceOn, stanceOff);
  fmt::print("    {:<20} patellofemoral {:.0f} / {:.0f} N ({:.2f} / {:.2f} BW)\n", "", pf.first, pf.second, pf.first / bodyWeight,
             pf.second / bodyWeight);
  // The largest knee extension moment in stance (inverse dynamics), and when.
  double kneeExtension = 0, kneeExtensionTime = 0;
  {
    const int k = id.requireColumn("knee_angle_r_moment");
    for (size_t f = 0; f < id.time.size(); ++f)
      if (id.time[f] >= stanceOn && id.time[f] <= stanceOff && -id.data(static_cast<Eigen::Index>(f), k) > kneeExtension)
        kneeExtension = -id.data(static_cast<Eigen::Index>(f), k), kneeExtensionTime = id.time[f];
  }
  fmt::print("    (the knee joint reaction on the tibia with the solution's muscle forces, medial/lateral by moment balance about\n"
             "     points 20 mm either side of the knee centre, Winby 2009: demo_*_knee_contact_forces.sto. BW is the leg's: it is the\n"
             "     whole subject, its ground reaction peaks at about its own weight. The knee follows normal gait, 5° at heel strike,\n"
             "     18° in loading response, 5° at 40 %, 37° at toe-off; its extension moment in stance peaks at {:.0f} N·m ({:.2f} s).\n"
             "     EMG-assisted's forces are higher: its muscles have passive force, and the hamstrings, stretched at heel strike\n"
             "     (hip flexed, knee extended), and the gastrocnemius and soleus, in terminal stance (knee extended, ankle\n"
             "     dorsiflexed), pull unexcited while the iliopsoas and tibialis anterior pull against them)\n",
             kneeExtension, kneeExtensionTime);
  {
    // The peaks' times; at the first the patellar tendon's force against the quadriceps', at the
    // second the gastrocnemius's and soleus's forces in COMAK and in static optimisation.
    const int total = comak.tibiofemoral.requireColumn("total");
    Eigen::Index first = -1, second = -1;
    for (Eigen::Index f = 0; f < comak.tibiofemoral.rows(); ++f) {
      const double t = comak.tibiofemoral.time[static_cast<size_t>(f)], v = comak.tibiofemoral.data(f, total);
      Eigen::Index& peak = t <= 0.5 * (stanceOn + stanceOff) ? first : second;
      if (t >= stanceOn && t <= stanceOff && (peak < 0 || v > comak.tibiofemoral.data(peak, total))) peak = f;
    }
    first = std::max<Eigen::Index>(first, 0);
    second = std::max<Eigen::Index>(second, 0);
    auto at = [](const io::Table& t, Eigen::Index f, const std::string& column) { return t.data(f, t.requireColumn(column)); };
    double quadriceps = 0;
    for (const char* m : {"/forceset/recfem_r", "/forceset/vaslat_r", "/forceset/vasmed_r"}) quadriceps += at(comak.force, first, m);
    const double tendon = at(comak.ligaments, first, "patellar_tendon.force_total");
    fmt::print("    (COMAK: the articular contact of the 12-DoF knee's meshes at its solved kinematics, elastic foundation, medial and\n"
               "     lateral the two tibial dishes: demo_comak_*.sto. Above static optimisation's 1-DoF reaction: the quadriceps pull\n"
               "     the tibia through the patella and its tendon ({:.0f} N of tendon for {:.0f} N of quadriceps at the first peak,\n"
               "     {:.2f} s); every muscle keeps COMAK's 1 % activation floor; and its force a·Fmax (OpenSim JAM's) has no\n"
               "     force-length curve, so at the second peak ({:.2f} s) the gastrocnemius shares the plantarflexion with the soleus,\n"
               "     {:.0f} / {:.0f} N against static optimisation's {:.0f} / {:.0f} N, and flexes the knee against the rectus femoris)\n",
               tendon, quadriceps, comak.tibiofemoral.time[static_cast<size_t>(first)], comak.tibiofemoral.time[static_cast<size_t>(second)],
               at(comak.force, second, "/forceset/gasmed_r"), at(comak.force, second, "/forceset/soleus_r"),
               at(so.force, second, "gasmed_r"), at(so.force, second, "soleus_r"));
  }
  fmt::print("  muscle moments vs inverse dynamics, R² (1 − SSres/SStot) / RMSE — near 1 / small: the muscles, not reserves, carry them:\n");
  for (const auto& sc : scored) {
    fmt::print("    {:<20}", (sc.name == "so" ? std::string("static optimisation") : std::string("EMG-assisted")) + ":");
    for (size_t i = 0; i < sc.moments.size(); ++i) {
      const auto& c = sc.moments[i];
      const std::string joint = c.estimate.substr(0, c.estimate.find('_'));
      fmt::print(" {} {:.3f} / {:.2f} N·m{}", joint, c.whole.fit.r2, c.whole.fit.rmse, i + 1 < sc.moments.size() ? "," : "");
    }
    fmt::print("\n");
  }
  const auto eaAnkle = ea.torque.data.col(ea.torque.requireColumn("ankle_angle_r_moment"));
  fmt::print("    (EMG-assisted's ankle: the passive gastrocnemius and soleus give up to {:.0f} N·m of plantarflexion in terminal\n"
             "     stance, with tibialis anterior fully excited against them: more than this trial's ankle moment, peak {:.1f} N·m)\n",
             std::max(-eaAnkle.minCoeff(), eaAnkle.maxCoeff()), peak("ankle_angle_r_moment"));
  fmt::print("  activations vs the synthetic EMG: in demo_scores_so.csv and demo_scores_emg_assisted.csv, not shown — the EMG is a\n"
             "    textbook walking pattern, not made from this model's solution, so its R² measures the pattern, not the model\n");
  return unconverged == 0 && soOptimal == static_cast<int>(so.frames.size()) && eaUnconverged == 0 && comak.result.unconverged() == 0 ? 0 : 1;
}

}  // namespace

Command addDemo(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  Command c;
  c.app = app.add_subcommand("demo", "Run the pipeline on the embedded demo leg and its synthetic trial");
  c.app->add_option("--out", args->out, "Output folder (created)")->capture_default_str();
  c.app->add_flag("--overwrite", args->overwrite, "Replace files in an existing output folder");
  c.run = [args] { return runDemo(*args); };
  return c;
}

}  // namespace myoknee::cli
