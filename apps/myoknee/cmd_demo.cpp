// myoknee demo: the whole pipeline on the embedded demo leg and its synthetic trial, with
// nothing from outside the project, every model with the seed's muscle model (rigid tendon,
// Millard's force–length–velocity, no passive fibre force: what a study's muscle_model="seed"
// variant runs). Writes the inputs it made and every output into --out, the report's inputs in the
// study layout (--out/study: report/study_folder.h) and the report of them (demo_report.html, the
// study's report code), and prints a short table of the stages and the knee contact force of each
// model against the range measured in vivo. docs/cli.md ("demo") lists the files.
#include "commands.h"

#include "myoknee/demo/demo_knee.h"
#include "myoknee/demo/demo_model.h"
#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/output_set.h"
#include "myoknee/io/score_table.h"
#include "myoknee/io/study_spec.h"
#include "myoknee/io/table.h"
#include "myoknee/io/trc.h"
#include "myoknee/mechanics/external_loads.h"
#include "myoknee/mechanics/inverse_dynamics_trial.h"
#include "myoknee/mechanics/inverse_kinematics.h"
#include "myoknee/mechanics/joint_mechanics.h"
#include "myoknee/mechanics/joint_reaction.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/mechanics/knee_compartments.h"
#include "myoknee/report/html_report.h"
#include "myoknee/report/study_folder.h"
#include "myoknee/solve/comak.h"
#include "myoknee/solve/comak_tables.h"
#include "myoknee/solve/emg_assisted.h"
#include "myoknee/solve/solve_status.h"
#include "myoknee/solve/static_optimization.h"
#include "myoknee/study/neural_scores.h"
#include "myoknee/study/score.h"
#include "myoknee/study/variant_solvers.h"
#include "myoknee/units.h"
#include "myoknee/version.h"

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

/// In vivo tibiofemoral force in level walking, average peaks of instrumented knee implants [BW]:
/// 2.2 (D'Lima et al. 2006, J Arthroplasty 21:255) and 2.61 (Kutzner et al. 2010, J Biomech 43:2164).
constexpr double kInVivoLow = 2.2, kInVivoHigh = 2.6;

// The study layout the report reads (report/study_folder.h): one subject, one trial, a variant per model.
constexpr const char* kStudy = "study";
constexpr const char* kSubject = "demo";
constexpr const char* kTrial = "walk";
const std::vector<std::string> kVariants{"so_1dof", "emg_assisted_1dof", "comak_12dof"};

/// A study variant with the seed's muscle model (muscle_model="seed", io/study_spec.h), resolved
/// as the study file's reader resolves it; the demo takes its solvers' muscle settings from it
/// through study/variant_solvers.h, the study's own mapping.
io::VariantSpec seedVariant(io::Solver solver) {
  io::VariantSpec v;
  v.solver = solver;
  v.muscleModel = "seed";
  v.activationDynamics = io::defaultActivationDynamics(solver, v.muscleModel, false);
  v.settings["muscle_model"] = "seed";
  return v;
}

/// The demo's files, one output set under --out: nothing is written unless every one is.
struct DemoFiles {
  fs::path dir;
  io::OutputSet set;
  DemoFiles(const std::string& out, bool overwrite) : dir(out), set(overwrite) {}
  std::string operator()(const std::string& name) { return set.stage((dir / name).string()); }
};

/// Declares every file of the demo (before anything is computed: an existing folder is refused).
void declareDemoFiles(DemoFiles& files, bool overwrite) {
  if (fs::exists(files.dir) && !fs::is_empty(files.dir) && !overwrite)
    throw InputError(inputMessage(files.dir.string(), "", "output folder exists and is not empty; pass --overwrite to replace its files"));
  files.set.folder(files.dir.string());
  for (const char* name : {"demo_markers.trc", "demo_coordinates_true.mot", "demo_grf.mot", "demo_external_loads.xml", "demo_ik.mot",
                           "demo_ik_marker_errors.sto", "demo_id.sto", "demo_so_activation.sto", "demo_so_force.sto",
                           "demo_so_muscle_moments.sto", "demo_emg_envelopes.sto", "demo_emg_map.csv",
                           "demo_emg_assisted_excitation.sto", "demo_emg_assisted_force.sto", "demo_emg_assisted_moments.sto",
                           "demo_so_knee_contact_forces.sto", "demo_emg_assisted_knee_contact_forces.sto",
                           "demo_comak_values.sto", "demo_comak_activation.sto", "demo_comak_force.sto",
                           "demo_comak_convergence.sto", "demo_comak_contact.sto", "demo_comak_ligaments.sto",
                           "demo_comak_knee_contact_forces.sto", "demo_scores_so.csv", "demo_scores_emg_assisted.csv",
                           "demo_report.html"})
    files.set.add((files.dir / name).string());
  const fs::path study = files.dir / kStudy;
  files.set.folder(study.string());
  files.set.add((study / "scores.csv").string());
  for (const std::string& v : kVariants) {
    const fs::path run = study / kSubject / kTrial / v;
    files.set.folder(run.string());
    std::vector<std::string> names{"contact_force_estimate.sto", "convergence.sto"};
    if (v != "comak_12dof")  // the neural solutions' moments and muscle activity
      for (const char* n : {"moment_estimate.sto", "moment_reference.sto", "excitation_estimate.sto", "excitation_reference.sto"})
        names.push_back(n);
    for (const auto& n : names) files.set.add((run / n).string());
  }
}

/// The model (demo leg, its muscles and reserves) and the synthetic trial, written as users bring them.
struct DemoInputs {
  std::shared_ptr<const model::Model> model;
  demo::DemoTrial trial;
  demo::DemoEmg emg;
  io::Table emgMuscles;  ///< the EMG per muscle (channels mapped)
  double bodyWeight = 0;
  double stanceOn = 0, stanceOff = 0;  ///< the frames with a vertical ground reaction [s]
};

DemoInputs makeDemoInputs(DemoFiles& files) {
  DemoInputs in;
  model::ModelSpec spec = demo::makeDemoLegSpec();
  demo::addDemoMuscles(spec);
  in.model = model::compile(spec);
  in.trial = demo::makeDemoTrial(*in.model, 1.0, 100.0);
  in.bodyWeight = in.model->totalMass() * in.model->gravity().norm();
  spdlog::info("demo model '{}': {} bodies, {} coordinates, {} markers, {:.2f} kg", in.model->name(), in.model->numBodies() - 1,
               in.model->numCoordinates(), in.model->numMarkers(), in.model->totalMass());
  io::writeTrc(in.trial.markers, files("demo_markers.trc"));
  io::writeSto(in.trial.coordinates, files("demo_coordinates_true.mot"));
  io::writeSto(in.trial.loads.data, files("demo_grf.mot"));
  io::writeExternalLoads(in.trial.loads, files("demo_external_loads.xml"), "demo_grf.mot");
  in.emg = demo::makeDemoEmg(in.trial.coordinates.time);
  io::writeSto(in.emg.envelopes, files("demo_emg_envelopes.sto"));
  io::AtomicFile mapFile(files("demo_emg_map.csv"));
  mapFile.stream() << "emg_channel,muscle\n";
  for (const auto& e : in.emg.map.entries) mapFile.stream() << e.channel << "," << e.muscle << "\n";
  mapFile.commit();
  in.emgMuscles = study::emgPerMuscle(in.emg.envelopes, in.emg.map);
  const io::Table& grf = in.trial.loads.data;
  in.stanceOn = std::numeric_limits<double>::infinity(), in.stanceOff = -in.stanceOn;
  const int grfY = grf.requireColumn("ground_force_vy");
  for (size_t f = 0; f < grf.time.size(); ++f)
    if (grf.data(static_cast<Eigen::Index>(f), grfY) > 0) in.stanceOn = std::min(in.stanceOn, grf.time[f]), in.stanceOff = std::max(in.stanceOff, grf.time[f]);
  return in;
}

/// Inverse kinematics from the noisy markers (every marker weight 1), against the true coordinates.
struct DemoIk {
  mechanics::IKResult result;
  int unconverged = 0;
  double worstAngle = 0, worstTranslation = 0;  ///< largest |IK − truth| [rad], [m]
};

DemoIk runDemoIk(const DemoInputs& in, DemoFiles& files) {
  const model::Model& model = *in.model;
  const auto& markers = in.trial.markers;
  DemoIk d;
  d.result = mechanics::runInverseKinematics(model, markers, mechanics::makeIKProblem(model, markers, nullptr), markers.time.front(),
                                             markers.time.back());
  io::writeSto(d.result.coordinates, files("demo_ik.mot"));
  io::writeSto(d.result.markerErrors, files("demo_ik_marker_errors.sto"));
  for (const auto& st : d.result.status) d.unconverged += st.converged ? 0 : 1;
  const Eigen::MatrixXd qIk = mechanics::coordinatesFromTable(model, d.result.coordinates);
  const Eigen::MatrixXd qTrue = mechanics::coordinatesFromTable(model, in.trial.coordinates);
  for (int c = 0; c < model.numCoordinates(); ++c) {
    const double e = (qIk.col(c) - qTrue.col(c)).cwiseAbs().maxCoeff();
    double& worst = model.coordinates()[c].motionType == model::MotionType::Rotational ? d.worstAngle : d.worstTranslation;
    worst = std::max(worst, e);
  }
  return d;
}

/// The trial prepared once from the IK result (OpenSim's filtering, inverse dynamics, muscle paths),
/// and inverse dynamics of the true kinematics for comparison.
struct DemoDynamics {
  std::unique_ptr<mechanics::ExternalLoadSet> loads;
  mechanics::Trial prepared;
  io::Table id, idTrue;
  double lowpass = 6;
};

DemoDynamics runDemoInverseDynamics(const DemoInputs& in, const DemoIk& ik, DemoFiles& files) {
  const model::Model& model = *in.model;
  DemoDynamics d;
  d.loads = std::make_unique<mechanics::ExternalLoadSet>(model, in.trial.loads);
  mechanics::TrialSettings s;
  s.lowpassCutoff = d.lowpass;
  d.prepared = mechanics::prepareTrial(model, ik.result.coordinates, d.loads.get(), nullptr, s);
  d.id = mechanics::inverseDynamicsTable(model, d.prepared);
  io::writeSto(d.id, files("demo_id.sto"));
  s.musclePaths = false;
  d.idTrue = mechanics::inverseDynamicsTable(model, mechanics::prepareTrial(model, in.trial.coordinates, d.loads.get(), nullptr, s));
  return d;
}

/// The knee contact forces of a solution's muscle and actuator forces (`myoknee jcf`'s table: the
/// knee_r reaction on the tibia, total, compressive, medial, lateral by Winby's split, N and BW).
io::Table kneeContact(const DemoInputs& in, const DemoIk& ik, const DemoDynamics& dyn, const io::Table& forces, const std::string& what) {
  mechanics::JointReactionTrialSettings js;
  js.trial.lowpassCutoff = dyn.lowpass;
  js.joints = {"knee_r"};
  js.missingMusclesAreZero = true;  // EMG-assisted writes its solved muscles only
  const mechanics::JointReactionTrialResult r =
      mechanics::runJointReactionTrial(*in.model, ik.result.coordinates, dyn.loads.get(), forces, js);
  const mechanics::KneeCompartmentGeometry geometry;  // Winby's distances, as jcf's defaults
  io::Table t = mechanics::kneeContactTable(*in.model, r, geometry, in.bodyWeight);
  t.comments = {"Knee contact force on the tibia (tibia frame, compressive positive), N and body weights (_BW): as myoknee jcf.",
                fmt::format("method=Winby2009 medial_distance={} m lateral_distance={} m body_weight={} N (model mass x |g|)",
                            geometry.medialDistance, geometry.lateralDistance, in.bodyWeight),
                "myoknee demo: the knee_r joint reaction with the muscle forces of " + what + " (the seed's muscle model)"};
  return t;
}

/// Static optimisation with the seed's muscle force (the tendon force a·Fmax·fL·fV·cos α of a rigid
/// tendon; OpenSim 4's convention), warm-started QPs, and its knee contact force.
struct DemoSo {
  solve::StaticOptimizationResult result;
  io::Table contact;
  int optimal = 0, iterations = 0;
};

DemoSo runDemoStaticOptimisation(const DemoInputs& in, const DemoIk& ik, const DemoDynamics& dyn, DemoFiles& files) {
  const solve::StaticOptimizationSettings s = study::staticOptimizationSettings(seedVariant(io::Solver::StaticOptimization), 0, 0);
  DemoSo d;
  d.result = solve::solveStaticOptimization(*in.model, dyn.prepared, s);
  io::writeSto(d.result.activation, files("demo_so_activation.sto"));
  io::writeSto(d.result.force, files("demo_so_force.sto"));
  io::writeSto(d.result.muscleMoment, files("demo_so_muscle_moments.sto"));
  for (const auto& f : d.result.frames) d.optimal += f.status == solve::QPStatus::Optimal ? 1 : 0, d.iterations += f.iterations;
  d.contact = kneeContact(in, ik, dyn, d.result.force, "static optimisation");
  io::writeSto(d.contact, files("demo_so_knee_contact_forces.sto"));
  return d;
}

/// The EMG-assisted neural solution (CEINMS's, tracking hip, knee and ankle flexion) with the seed's
/// muscle (rigid tendon, no passive fibre force) and activation dynamics, on the eight muscles with
/// EMG and the two without; its knee contact force.
struct DemoEmgAssisted {
  solve::EmgAssistedResult result;
  io::Table contact;
};

DemoEmgAssisted runDemoEmgAssisted(const DemoInputs& in, const DemoIk& ik, DemoDynamics& dyn, DemoFiles& files) {
  io::VariantSpec v = seedVariant(io::Solver::EmgAssisted);
  v.coordinates = {"hip_flexion_r", "knee_angle_r", "ankle_angle_r"};
  const solve::EmgAssistedSettings s = study::emgAssistedSettings(v, 0, 0, nullptr);
  mechanics::setTrialEmg(*in.model, in.emgMuscles, s.trial.electromechanicalDelay, dyn.prepared);
  DemoEmgAssisted d;
  d.result = solve::solveEmgAssisted(*in.model, dyn.prepared, s);
  io::writeSto(d.result.excitation, files("demo_emg_assisted_excitation.sto"));
  io::writeSto(d.result.force, files("demo_emg_assisted_force.sto"));
  io::writeSto(d.result.torque, files("demo_emg_assisted_moments.sto"));
  d.contact = kneeContact(in, ik, dyn, d.result.force, "EMG-assisted");
  io::writeSto(d.contact, files("demo_emg_assisted_knee_contact_forces.sto"));
  return d;
}

/// COMAK on the demo leg with its 12-DoF knee (demo/demo_knee.h) and the seed's muscle (rigid
/// tendon, no passive force, activation dynamics): the IK coordinates with the secondary ones
/// solved, the same ground reaction; the joint mechanics at the solution.
struct DemoComak {
  std::shared_ptr<const model::Model> model;
  solve::ComakResult result;
  io::Table values, activation, force, convergence;  ///< COMAK's tables (solve/comak_tables.h)
  io::Table contact, ligaments;                      ///< the joint mechanics at the solution
  io::Table tibiofemoral, patellofemoral;            ///< total/medial/lateral, total [N]
  int retried = 0;                                   ///< frames solved after a retry
  double seconds = 0;
};

/// The demo knee's COMAK settings (demo::demoKneeComakSettings) with the muscle of a seed variant
/// as the study maps it (study::comakRunSettings): rigid tendon, no passive force, activation dynamics.
solve::ComakSettings seedComakSettings(const model::Model& m) {
  solve::ComakSettings s = demo::demoKneeComakSettings(m);
  const solve::ComakSettings seed = study::comakRunSettings(seedVariant(io::Solver::Comak), nullptr, 0, 0, nullptr).solver;
  s.muscleForce = seed.muscleForce;
  s.passiveMuscleForce = seed.passiveMuscleForce;
  s.activationDynamics = seed.activationDynamics;
  return s;
}

/// The patellofemoral contact force's magnitude per frame [N], from the joint mechanics' contact table.
io::Table patellofemoralContact(const io::Table& contact) {
  io::Table t = io::makeTable("patellofemoral contact force", {"total"}, contact.time);
  int c[3];
  for (int k = 0; k < 3; ++k) c[k] = contact.requireColumn(std::string("pf_contact.patella_cartilage.total.contact_force_") + "xyz"[k]);
  for (Eigen::Index f = 0; f < contact.rows(); ++f)
    t.data(f, 0) = std::sqrt(std::pow(contact.data(f, c[0]), 2) + std::pow(contact.data(f, c[1]), 2) + std::pow(contact.data(f, c[2]), 2));
  return t;
}

DemoComak runDemoComak(const DemoInputs& in, const DemoIk& ik, const DemoDynamics& dyn, DemoFiles& files) {
  const auto t0 = std::chrono::steady_clock::now();
  DemoComak d;
  d.model = model::compile(demo::makeDemoKneeLegSpec());
  const model::Model& m = *d.model;
  const mechanics::ExternalLoadSet loads(m, in.trial.loads);
  mechanics::TrialSettings ts;
  ts.lowpassCutoff = dyn.lowpass;
  ts.inverseDynamics = ts.musclePaths = false;
  const mechanics::Trial trial = mechanics::prepareTrial(m, demo::withSecondaryColumns(m, ik.result.coordinates), &loads, nullptr, ts);
  d.result = solve::solveComak(m, trial, seedComakSettings(m), [](const solve::ComakFrameReport& f, int i, int n) {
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
  d.patellofemoral = patellofemoralContact(d.contact);
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  io::writeSto(d.values, files("demo_comak_values.sto"));
  io::writeSto(d.activation, files("demo_comak_activation.sto"));
  io::writeSto(d.force, files("demo_comak_force.sto"));
  io::writeSto(d.convergence, files("demo_comak_convergence.sto"));
  io::writeSto(d.contact, files("demo_comak_contact.sto"));
  io::writeSto(d.ligaments, files("demo_comak_ligaments.sto"));
  io::writeSto(d.tibiofemoral, files("demo_comak_knee_contact_forces.sto"));
  return d;
}

/// Scores of each neural solution (study/neural_scores.h): activations (SO) or excitations
/// (EMG-assisted) against the synthetic EMG, muscle moments against inverse dynamics.
std::vector<study::NeuralSolutionScores> scoreDemoSolutions(const DemoInputs& in, const DemoSo& so, const DemoEmgAssisted& ea,
                                                            DemoFiles& files) {
  study::ScoreSettings settings;
  settings.alignment = study::Alignment::Time;
  const std::vector<std::string> moments = {"hip_flexion_r_moment", "knee_angle_r_moment", "ankle_angle_r_moment"};
  std::vector<study::NeuralSolutionScores> scored;
  const auto& s = so.result;
  const auto& e = ea.result;
  scored.push_back(study::scoreNeuralSolution({"so", &s.activation, &s.muscleMoment, &s.momentTarget}, in.emgMuscles, moments, settings));
  scored.push_back(study::scoreNeuralSolution({"emg_assisted", &e.excitation, &e.torque, &e.inverseDynamics}, in.emgMuscles, moments, settings));
  for (const auto& sc : scored) {
    std::vector<study::ColumnScore> all = sc.emg;
    all.insert(all.end(), sc.moments.begin(), sc.moments.end());
    io::AtomicFile f(files("demo_scores_" + sc.name + ".csv"));
    f.stream() << study::scoresToCsv(all);
    f.commit();
  }
  return scored;
}

/// The item of a moment label ("knee_angle_r_moment" → "knee_angle_r").
std::string momentItem(const std::string& label) {
  const std::string tail = "_moment";
  return label.size() > tail.size() && label.compare(label.size() - tail.size(), tail.size(), tail) == 0
             ? label.substr(0, label.size() - tail.size())
             : label;
}

/// A pair of series as the report reads them (<quantity>_estimate.sto, _reference.sto): the
/// estimate's columns `columns` (estimate label, reference label) renamed to `items`, the
/// reference interpolated at the estimate's times (study::alignInTime, as the scores align them).
std::pair<io::Table, io::Table> alignedPair(const std::string& quantity, const io::Table& estimate, const io::Table& reference,
                                            const std::vector<std::pair<std::string, std::string>>& columns,
                                            const std::vector<std::string>& items, const std::string& units) {
  io::Table est, ref;
  for (size_t i = 0; i < columns.size(); ++i) {
    const study::AlignedSeries a = study::alignInTime(reference.time, reference.data.col(reference.requireColumn(columns[i].second)),
                                                      estimate.time, estimate.data.col(estimate.requireColumn(columns[i].first)));
    if (i == 0) est = io::makeTable(quantity + " estimate", items, a.time), ref = io::makeTable(quantity + " reference", items, a.time);
    est.data.col(static_cast<Eigen::Index>(i)) = a.reference;  // alignInTime(ref, est): the estimate's own samples
    ref.data.col(static_cast<Eigen::Index>(i)) = a.estimate;
  }
  for (io::Table* t : {&est, &ref}) t->header["units"] = units, t->comments = {"myoknee demo: aligned in time (at the estimate's frames)"};
  return {est, ref};
}

/// The knee contact force in stance [BW] (items total, medial, lateral): the report's estimate
/// (no reference: the demo has no measured force; the range in vivo is in its text).
io::Table stanceContactBw(const DemoInputs& in, const io::Table& contact, const std::string& prefix, const std::string& what) {
  std::vector<double> time;
  std::vector<Eigen::Index> rows;
  for (Eigen::Index f = 0; f < contact.rows(); ++f) {
    const double t = contact.time[static_cast<size_t>(f)];
    if (t >= in.stanceOn - 1e-9 && t <= in.stanceOff + 1e-9) time.push_back(t), rows.push_back(f);
  }
  io::Table out = io::makeTable("contact_force estimate", {"total", "medial", "lateral"}, time);
  for (int k = 0; k < 3; ++k) {
    const int c = contact.requireColumn(prefix + out.labels[static_cast<size_t>(k)]);
    for (size_t r = 0; r < rows.size(); ++r) out.data(static_cast<Eigen::Index>(r), k) = contact.data(rows[r], c) / in.bodyWeight;
  }
  out.header["units"] = "BW";
  out.comments = {fmt::format("myoknee demo: {} knee contact force in stance ({:.2f}-{:.2f} s), BW = {:.1f} N", what, in.stanceOn,
                              in.stanceOff, in.bodyWeight)};
  return out;
}

/// Per frame: status (0 converged, else solve/solve_status.h's code) and iterations.
io::Table convergenceTable(const std::vector<double>& time, const std::vector<std::pair<solve::SolveStatus, int>>& frames) {
  io::Table t = io::makeTable("convergence", {"status", "iterations"}, time);
  for (size_t f = 0; f < frames.size(); ++f)
    t.data(static_cast<Eigen::Index>(f), 0) = static_cast<double>(frames[f].first), t.data(static_cast<Eigen::Index>(f), 1) = frames[f].second;
  return t;
}

/// The report's inputs in the study layout (--out/study, report/study_folder.h) and the report
/// itself (demo_report.html, report::buildReport as `myoknee report` makes it): per model its knee
/// contact force in stance, its convergence, and (SO, EMG-assisted) its muscles' moments against
/// inverse dynamics and its activations or excitations against the EMG; scores.csv holds their
/// RMSE and R². Returns the report's path.
std::string writeDemoReport(const DemoInputs& in, const DemoSo& so, const DemoEmgAssisted& ea, const DemoComak& comak,
                            const std::vector<study::NeuralSolutionScores>& scored, DemoFiles& files) {
  const fs::path study = fs::path(kStudy);
  report::StudyFiles sf;
  sf.folder = (files.dir / kStudy).string();
  sf.scores = files((study / "scores.csv").string());
  io::ScoreTable scores;
  auto run = [&](const std::string& v) { return study / kSubject / kTrial / v; };
  auto write = [&](const std::string& v, const std::string& name, const io::Table& t) {
    const std::string staged = files((run(v) / name).string());
    io::writeSto(t, staged);
    return staged;
  };
  // Contact force and convergence of the three models.
  const io::Table* contacts[] = {&so.contact, &ea.contact, &comak.tibiofemoral};
  const char* prefixes[] = {"knee_r_F_", "knee_r_F_", ""};
  const char* names[] = {"static optimisation", "EMG-assisted", "COMAK (12-DoF knee)"};
  for (size_t v = 0; v < kVariants.size(); ++v) {
    const report::RunId id{kSubject, kTrial, kVariants[v]};
    sf.series.push_back({id, "contact_force", write(kVariants[v], "contact_force_estimate.sto",
                                                    stanceContactBw(in, *contacts[v], prefixes[v], names[v])), ""});
    std::vector<std::pair<solve::SolveStatus, int>> frames;
    std::vector<double> time;
    if (v == 0)
      for (const auto& f : so.result.frames) frames.emplace_back(solve::solveStatus(f.status), f.iterations), time.push_back(f.time);
    if (v == 1)
      for (const auto& f : ea.result.frames) frames.emplace_back(f.report.status, f.report.iterations), time.push_back(f.time);
    if (v == 2)
      for (const auto& f : comak.result.frames) frames.emplace_back(f.status, f.iterations), time.push_back(f.time);
    sf.convergence.push_back({id, write(kVariants[v], "convergence.sto", convergenceTable(time, frames))});
  }
  // Moments and muscle activity of the two neural solutions, with their scores.
  for (size_t v = 0; v < scored.size(); ++v) {
    const study::NeuralSolutionScores& sc = scored[v];
    const report::RunId id{kSubject, kTrial, kVariants[v]};
    for (const auto& [quantity, list] : {std::pair{std::string("moment"), &sc.moments}, std::pair{std::string("excitation"), &sc.emg}}) {
      std::vector<std::pair<std::string, std::string>> columns;
      std::vector<std::string> items;
      for (const study::ColumnScore& c : *list) {
        columns.emplace_back(c.estimate, c.reference);
        items.push_back(quantity == "moment" ? momentItem(c.estimate) : c.estimate);
        scores.rows.push_back({kSubject, kTrial, kVariants[v], quantity, items.back(), "whole", "rmse", c.whole.fit.rmse, 0});
        scores.rows.push_back({kSubject, kTrial, kVariants[v], quantity, items.back(), "whole", "r2", c.whole.fit.r2, 0});
      }
      const io::Table& estimate = quantity == "moment" ? (v == 0 ? so.result.muscleMoment : ea.result.torque)
                                                       : (v == 0 ? so.result.activation : ea.result.excitation);
      const io::Table& reference = quantity == "moment" ? (v == 0 ? so.result.momentTarget : ea.result.inverseDynamics) : in.emgMuscles;
      const auto [est, ref] = alignedPair(quantity, estimate, reference, columns, items, quantity == "moment" ? "N·m" : "normalised, 0–1");
      sf.series.push_back({id, quantity, write(kVariants[v], quantity + "_estimate.sto", est), write(kVariants[v], quantity + "_reference.sto", ref)});
    }
  }
  io::writeScoreTable(scores, sf.scores);
  report::ReportSettings rs;
  rs.title = "myoknee demo: a synthetic walk on the embedded leg";
  rs.versions = {{"myoknee", myoknee::version()}};
  const report::Report r = report::buildReport(sf, rs);
  io::AtomicFile html(files("demo_report.html"));
  html.stream() << r.html;
  html.commit();
  return (files.dir / "demo_report.html").string();
}

/// The largest value of a column in the first and in the second half of stance [on, off].
std::pair<double, double> stancePeaks(const io::Table& t, const std::string& label, double on, double off) {
  const int c = t.requireColumn(label);
  const double mid = 0.5 * (on + off);
  std::pair<double, double> p{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (size_t f = 0; f < t.time.size(); ++f) {
    const double time = t.time[f], v = t.data(static_cast<Eigen::Index>(f), c);
    if (time >= on && time <= mid) p.first = std::max(p.first, v);
    if (time >= mid && time <= off) p.second = std::max(p.second, v);
  }
  return p;
}

/// The R² of a solution's muscle moments against inverse dynamics, hip / knee / ankle, as printed.
std::string momentR2(const study::NeuralSolutionScores& sc) {
  std::string s;
  for (const auto& c : sc.moments) s += fmt::format("{}{:.3f}", s.empty() ? "" : " / ", c.whole.fit.r2);
  return s;
}

/// The summary: a row per stage (what it gave, and against what the demo knows: the true motion,
/// inverse dynamics), then the knee contact force of each model against the range in vivo.
void printDemoSummary(const DemoInputs& in, const DemoIk& ik, const DemoDynamics& dyn, const DemoSo& so, const DemoEmgAssisted& ea,
                      const DemoComak& comak, const std::vector<study::NeuralSolutionScores>& scored, const std::string& reportPath,
                      const fs::path& dir, double seconds) {
  auto peak = [&](const std::string& label) {
    const auto col = dyn.id.data.col(dyn.id.requireColumn(label));
    return std::max(-col.minCoeff(), col.maxCoeff());
  };
  const auto& idKnee = dyn.id.data.col(dyn.id.requireColumn("knee_angle_r_moment"));
  const auto& idTrueKnee = dyn.idTrue.data.col(dyn.idTrue.requireColumn("knee_angle_r_moment"));
  double soReserve = 0;
  for (const char* r : {"reserve_hip_flexion_r", "reserve_knee_angle_r", "reserve_ankle_angle_r"})
    soReserve = std::max(soReserve, so.result.force.data.col(so.result.force.requireColumn(r)).cwiseAbs().maxCoeff());
  double comakReserve = 0;
  for (size_t k = 0; k < comak.result.reserves.size(); ++k)
    comakReserve = std::max(comakReserve, comak.force.data.col(static_cast<Eigen::Index>(comak.result.muscles.size() + k)).cwiseAbs().maxCoeff());
  const int frames = static_cast<int>(ik.result.status.size()), comakFrames = static_cast<int>(comak.result.frames.size());
  const long withEmg = std::count(ea.result.hasEmg.begin(), ea.result.hasEmg.end(), 1);
  fmt::print("\nmyoknee demo: a synthetic 1 s walk on the embedded 10-muscle leg, the seed's muscle model, {:.1f} s\n", seconds);
  fmt::print("  {:<22}{:<50}{}\n", "stage", "result", "against");
  fmt::print("  {:<22}{:<50}{}\n", "inverse kinematics", fmt::format("{}/{} frames, marker RMS {:.2f} mm", frames - ik.unconverged, frames,
             1e3 * mechanics::meanMarkerRms(ik.result.markerErrors)),
             fmt::format("true motion: {:.2f}°, {:.2f} mm worst", ik.worstAngle * kRadToDeg, 1e3 * ik.worstTranslation));
  fmt::print("  {:<22}{:<50}{}\n", "inverse dynamics", fmt::format("peak hip {:.0f}, knee {:.0f}, ankle {:.0f} N·m", peak("hip_flexion_r_moment"),
             peak("knee_angle_r_moment"), peak("ankle_angle_r_moment")),
             fmt::format("true motion's knee: {:.2f} N·m apart", (idKnee - idTrueKnee).cwiseAbs().maxCoeff()));
  fmt::print("  {:<22}{:<50}{}\n", "static optimisation", fmt::format("{}/{} optimal, reserves ≤ {:.2f} N·m", so.optimal, so.result.frames.size(), soReserve),
             "ID moments R² " + momentR2(scored[0]));
  fmt::print("  {:<22}{:<50}{}\n", "EMG-assisted", fmt::format("{}/{} converged, {} of {} muscles with EMG", ea.result.frames.size() - ea.result.unconverged(),
             ea.result.frames.size(), withEmg, ea.result.muscles.size()), "ID moments R² " + momentR2(scored[1]));
  fmt::print("  {:<22}{:<50}{}\n", "COMAK, 12-DoF knee", fmt::format("{}/{} converged ({} on a retry), {:.0f} ms a frame", comakFrames - comak.result.unconverged(),
             comakFrames, comak.retried, 1e3 * comak.seconds / std::max(comakFrames, 1)), fmt::format("reserves ≤ {:.2f} N·m or N", comakReserve));
  fmt::print("  {:<72}{}\n", fmt::format("knee contact force in stance [BW = {:.0f} N], 1st / 2nd peak", in.bodyWeight),
             fmt::format("in vivo, walking: {:.1f}–{:.1f} BW", kInVivoLow, kInVivoHigh));
  const std::tuple<const char*, const io::Table*, const char*> contacts[] = {
      {"static optimisation", &so.contact, "knee_r_F_"}, {"EMG-assisted", &ea.contact, "knee_r_F_"}, {"COMAK, 12-DoF knee", &comak.tibiofemoral, ""}};
  for (const auto& [name, table, prefix] : contacts) {
    std::string row;
    for (const char* part : {"total", "medial", "lateral"}) {
      const auto [a, b] = stancePeaks(*table, std::string(prefix) + part, in.stanceOn, in.stanceOff);
      row += fmt::format("{}{} {:.2f} / {:.2f}", row.empty() ? "" : "   ", part, a / in.bodyWeight, b / in.bodyWeight);
    }
    fmt::print("    {:<22}{}\n", name, row);
  }
  const auto [pf1, pf2] = stancePeaks(comak.patellofemoral, "total", in.stanceOn, in.stanceOff);
  fmt::print("    {:<22}patellofemoral {:.2f} / {:.2f} (COMAK)\n", "", pf1 / in.bodyWeight, pf2 / in.bodyWeight);
  fmt::print("  report: {}  (every file in {}: docs/cli.md, \"demo\")\n", reportPath, dir.string());
}

int runDemo(const DemoArgs& a) {
  DemoFiles files(a.out, a.overwrite);
  declareDemoFiles(files, a.overwrite);
  const auto t0 = std::chrono::steady_clock::now();
  const DemoInputs in = makeDemoInputs(files);
  const DemoIk ik = runDemoIk(in, files);
  DemoDynamics dyn = runDemoInverseDynamics(in, ik, files);
  const DemoSo so = runDemoStaticOptimisation(in, ik, dyn, files);
  const DemoEmgAssisted ea = runDemoEmgAssisted(in, ik, dyn, files);
  const DemoComak comak = runDemoComak(in, ik, dyn, files);
  const std::vector<study::NeuralSolutionScores> scored = scoreDemoSolutions(in, so, ea, files);
  const std::string reportPath = writeDemoReport(in, so, ea, comak, scored, files);
  files.set.commit();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  printDemoSummary(in, ik, dyn, so, ea, comak, scored, reportPath, files.dir, seconds);
  const bool converged = ik.unconverged == 0 && so.optimal == static_cast<int>(so.result.frames.size()) && ea.result.unconverged() == 0 &&
                         comak.result.unconverged() == 0;
  return converged ? 0 : 1;
}

}  // namespace

Command addDemo(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  Command c;
  c.app = app.add_subcommand("demo", "Run the pipeline on the embedded demo leg and its synthetic trial; write its report");
  c.app->add_option("--out", args->out, "Output folder (created)")->capture_default_str();
  c.app->add_flag("--overwrite", args->overwrite, "Replace files in an existing output folder");
  c.run = [args] { return runDemo(*args); };
  return c;
}

}  // namespace myoknee::cli
