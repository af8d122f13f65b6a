#include "myoknee/study/trial_run.h"

#include "myoknee/error.h"
#include "myoknee/version.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/c3d.h"
#include "myoknee/io/c3d_export.h"
#include "myoknee/io/emg_map.h"
#include "myoknee/io/c3d_force_plates.h"
#include "myoknee/io/ik_settings.h"
#include "myoknee/mechanics/inverse_kinematics.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/opensim_labels.h"
#include "myoknee/io/osim.h"
#include "myoknee/mechanics/external_loads.h"
#include "myoknee/mechanics/joint_mechanics.h"
#include "myoknee/mechanics/joint_reaction.h"
#include "myoknee/mechanics/knee_compartments.h"
#include "myoknee/model/model.h"
#include "myoknee/signal/emg.h"
#include "myoknee/solve/comak.h"
#include "myoknee/solve/comak_tables.h"
#include "myoknee/solve/comak_tool_settings.h"
#include "myoknee/solve/emg_assisted.h"
#include "myoknee/solve/static_optimization.h"
#include "myoknee/study/neural_scores.h"
#include "myoknee/study/score.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

namespace myoknee::study {

namespace fs = std::filesystem;

namespace {

using io::makeTable;

/// The excitations at (t − delay) for every frame time t, linear, the first/last sample held outside.
io::Table emgAtFrames(const io::Table& ex, const std::vector<double>& frames, double delay) {
  io::Table out = makeTable(fmt::format("EMG excitations at the frames, delayed by {} s", delay), ex.labels, frames);
  for (size_t f = 0; f < frames.size(); ++f) {
    const double t = frames[f] - delay;
    const auto it = std::lower_bound(ex.time.begin(), ex.time.end(), t);
    Eigen::Index hi = std::min<Eigen::Index>(it - ex.time.begin(), ex.rows() - 1), lo = std::max<Eigen::Index>(hi - 1, 0);
    double w = 0;
    if (t <= ex.time.front()) lo = hi = 0;
    else if (t >= ex.time.back()) lo = hi = ex.rows() - 1;
    else w = (t - ex.time[lo]) / (ex.time[hi] - ex.time[lo]);
    out.data.row(static_cast<Eigen::Index>(f)) = (1 - w) * ex.data.row(lo) + w * ex.data.row(hi);
  }
  return out;
}

struct Quantity {
  std::string name;  ///< excitation | moment | contact_force
  std::vector<std::pair<std::string, std::string>> columns;  ///< estimate, reference labels
  std::vector<std::string> items;
  ScoreSettings settings;
  bool peaks = false;
  double bodyWeight = 0;
  std::string units;  ///< of the series, as the report labels its axes
};

/// Scores one quantity into rows, and its aligned estimate/reference series as a table.
void scoreQuantity(const Quantity& q, const io::Table& estimate, const io::Table& reference, TrialRunResult& out) {
  if (q.columns.empty()) return;
  const auto scores = scoreColumns(estimate, reference, q.columns, q.settings);
  auto add = [&](const std::string& item, const char* window, const char* metric, double v) {
    out.scores.push_back({out.subject, out.trial, out.variant, q.name, item, window, metric, v});
  };
  for (size_t i = 0; i < scores.size(); ++i) {
    const auto& s = scores[i];
    std::vector<std::pair<const char*, const PeakScore*>> windows{{"whole", &s.whole}};
    if (q.peaks) windows.push_back({"first_peak", &s.peaks.at(0)}), windows.push_back({"second_peak", &s.peaks.at(1)});
    for (const auto& [w, p] : windows) {
      add(q.items[i], w, "rmse", p->fit.rmse);
      if (q.bodyWeight > 0) add(q.items[i], w, "rmse_bw", p->fit.rmse / q.bodyWeight);
      add(q.items[i], w, "r2", p->fit.r2);
      if (q.peaks) {
        add(q.items[i], w, "peak_error", p->errorAtPeak);
        add(q.items[i], w, "peak_estimate", p->estimateAtPeak);
        add(q.items[i], w, "peak_reference", p->referencePeak);
      }
    }
  }
  // The aligned series, as the scores saw them: <quantity>_estimate.sto and _reference.sto, one
  // column per item on the same samples (the layout report/study_folder.h reads).
  io::Table est, ref;
  est.name = q.name + " estimate on the aligned samples";
  ref.name = q.name + " reference on the aligned samples";
  for (size_t i = 0; i < q.columns.size(); ++i) {
    const auto& [e, r] = q.columns[i];
    const int ec = estimate.requireColumn(e), rc = reference.requireColumn(r);
    const AlignedSeries a = q.settings.alignment == Alignment::Time
                                ? alignInTime(estimate.time, estimate.data.col(ec), reference.time, reference.data.col(rc))
                                : alignInPercent(estimate.time, estimate.data.col(ec), reference.time, reference.data.col(rc),
                                                 q.settings.percentPoints);
    if (i == 0)
      for (io::Table* t : {&est, &ref}) {
        t->time = a.time;
        t->timeLabel = q.settings.alignment == Alignment::Time ? "time" : "percent";
        t->data.resize(static_cast<Eigen::Index>(a.time.size()), static_cast<Eigen::Index>(q.columns.size()));
      }
    est.labels.push_back(q.items[i]);
    ref.labels.push_back(q.items[i]);
    est.data.col(static_cast<Eigen::Index>(i)) = a.estimate;
    ref.data.col(static_cast<Eigen::Index>(i)) = a.reference;
  }
  for (io::Table* t : {&est, &ref}) {
    t->header["units"] = q.units;
    t->comments.push_back(q.settings.alignment == Alignment::Time
                              ? "aligned in time: the estimate interpolated linearly at the reference times"
                              : "aligned in percent: both resampled linearly onto 101 points (0 % first frame, 100 % last)");
  }
  out.tables.emplace_back(q.name + "_estimate.sto", std::move(est));
  out.tables.emplace_back(q.name + "_reference.sto", std::move(ref));
}

std::string itemOfMomentLabel(const std::string& l) {
  for (const char* s : {"_moment", "_force"}) {
    const std::string tail = s;
    if (l.size() > tail.size() && l.compare(l.size() - tail.size(), tail.size(), tail) == 0) return l.substr(0, l.size() - tail.size());
  }
  return l;
}

/// Moment columns to score: the subject's coordinates (their ID labels) or every column of `estimate`.
Quantity momentQuantity(const SubjectSpec& subject, const model::Model& model, const io::Table& estimate) {
  Quantity q;
  q.name = "moment";
  q.units = "N·m or N";
  std::vector<std::string> labels;
  if (subject.momentCoordinates.empty()) labels = estimate.labels;
  for (const auto& c : subject.momentCoordinates) {
    bool found = false;
    for (const auto& mc : model.coordinates())
      if (mc.name == c) labels.push_back(io::generalizedForceLabel(c, mc.motionType)), found = true;
    if (!found) throw InputError(inputMessage(model.name(), "moment_coordinates", "a coordinate of the model (got '" + c + "')"));
  }
  for (const auto& l : labels)
    if (estimate.column(l) >= 0) q.columns.emplace_back(l, l), q.items.push_back(itemOfMomentLabel(l));
  return q;
}

io::Table convergenceTable(const std::vector<double>& time, const std::vector<int>& status, const std::vector<int>& iterations,
                           const std::string& codes) {
  io::Table t = makeTable("convergence", {"converged", "status", "iterations"}, time);
  for (size_t f = 0; f < time.size(); ++f)
    t.data.row(static_cast<Eigen::Index>(f)) << (status[f] == 0 ? 1 : 0), status[f], iterations[f];
  t.comments.push_back("status: " + codes);
  return t;
}

/// The knee contact (total, medial, lateral [N]) from a joint reaction on the subject's knee.
io::Table contactFromReaction(const model::Model& model, const SubjectSpec& subject, const io::Table& coordinates,
                              const mechanics::ExternalLoadSet* loads, const io::Table& forces, double lowpass,
                              TrialRunResult& out) {
  mechanics::JointReactionTrialSettings js;
  js.trial.lowpassCutoff = lowpass;
  js.joints = {subject.kneeJoint};
  const auto r = mechanics::runJointReactionTrial(model, coordinates, loads, forces, js);
  for (const auto& a : r.actuatorsNotGiven) out.warnings.push_back(fmt::format("joint reaction: actuator {} has no force: taken as 0", a));
  const io::Table k = mechanics::kneeContactTable(model, r, {}, subject.bodyWeight);
  out.tables.emplace_back("knee_contact_forces.sto", k);
  io::Table c = makeTable("knee contact force", {"total", "medial", "lateral"}, k.time);
  c.data.col(0) = k.data.col(k.requireColumn(subject.kneeJoint + "_F_total"));
  c.data.col(1) = k.data.col(k.requireColumn(subject.kneeJoint + "_F_medial"));
  c.data.col(2) = k.data.col(k.requireColumn(subject.kneeJoint + "_F_lateral"));
  return c;
}

/// What a run says about its COMAKTool settings file: the per-trial entries it does not use (the
/// study's subject and trial give them), its force set when the subject has reserves, the variant's
/// attributes that replace the file's values, and the reader's notes on settings that do not apply.
std::vector<std::string> comakSettingsWarnings(const io::ComakToolSettings& s, const VariantSpec& variant, const SubjectSpec& subject) {
  std::vector<std::string> out;
  std::vector<std::string> perTrial;
  const std::pair<const char*, bool> entries[] = {{"model_file", !s.modelFile.empty()},
                                                  {"coordinates_file", !s.coordinatesFile.empty()},
                                                  {"external_loads_file", !s.externalLoadsFile.empty()},
                                                  {"start_time", s.startTime >= 0},
                                                  {"stop_time", s.stopTime >= 0},
                                                  {"results_directory", !s.resultsDirectory.empty()},
                                                  {"results_prefix", s.resultsPrefix != "comak"}};
  for (const auto& [name, present] : entries)
    if (present) perTrial.push_back(name);
  std::string list, overridden;
  for (const auto& n : perTrial) list += (list.empty() ? "" : ", ") + n;
  if (!list.empty())
    out.push_back(fmt::format("comak_settings {}: {} not used (per trial in a study: the subject's model, the trial's files and window, "
                              "the study's output folder)", s.file, list));
  if (!subject.reserves.empty() && !s.forceSetFile.empty())
    out.push_back(fmt::format("comak_settings {}: force_set_file {} not used (the subject's reserves {})", s.file, s.forceSetFile, subject.reserves));
  for (const char* a : {"lowpass", "coordinates", "step", "emg_weight", "activation_dynamics", "c1", "c2", "shape_factor", "muscle_force"})
    if (variant.written(a)) overridden += std::string(overridden.empty() ? "" : ", ") + a;
  if (!overridden.empty()) out.push_back(fmt::format("comak_settings {}: variant {} replaces its values with {}", s.file, variant.name, overridden));
  for (const auto& n : s.notes) out.push_back("comak_settings: " + n);
  return out;
}

}  // namespace

void applyCalibratedMuscles(const std::vector<io::CeinmsMtuSpec>& calibrated, model::ModelSpec& spec) {
  for (const io::CeinmsMtuSpec& m : calibrated) {
    model::MuscleSpec* found = nullptr;
    for (auto& mu : spec.muscles)
      if (mu.name == m.name) found = &mu;
    if (!found) throw InputError(inputMessage(spec.file, "ForceSet", "the calibrated muscle " + m.name + " (the calibration is of another model)"));
    found->parameters.maxIsometricForce = m.maxIsometricForce * m.strengthCoefficient;
    found->parameters.optimalFibreLength = m.optimalFibreLength;
    found->parameters.tendonSlackLength = m.tendonSlackLength;
  }
}

std::pair<std::string, int> trialEmgC3d(const TrialSpec& trial) {
  if (fs::path(trial.emg).extension() == ".c3d") return {trial.emg, trial.c3dFrameAtZero};
  if (trial.emg.empty() && !trial.c3d.empty()) return {trial.c3d, -1};  // t = 0 at the first frame
  return {"", -1};
}

namespace {

int frameAtZero(int given, const io::C3dFile& c3d) { return given >= 0 ? given : c3d.firstFrame; }

}  // namespace

io::Table trialCoordinates(const TrialSpec& trial, const model::Model& model, std::vector<std::string>& warnings) {
  if (trial.c3d.empty() || !trial.coordinates.empty()) return io::readSto(trial.coordinates);
  const io::C3dFile c3d = io::readC3d(trial.c3d);
  const io::MarkerTable markers = io::c3dMarkerTable(c3d, io::parseAxisRotation(trial.c3dRotation));
  std::optional<io::IKTaskSet> tasks;
  if (!trial.ikTasks.empty()) tasks = io::readIKTaskSet(trial.ikTasks);
  const mechanics::IKProblem problem = mechanics::makeIKProblem(model, markers, tasks ? &*tasks : nullptr);
  mechanics::IKResult ik = mechanics::runInverseKinematics(model, markers, problem, markers.time.front(), markers.time.back());
  int bad = 0;
  for (const auto& st : ik.status) bad += st.converged ? 0 : 1;
  const Eigen::Index rms = ik.markerErrors.column("marker_error_RMS");
  warnings.push_back(fmt::format("{}: inverse kinematics of {} frames ({} markers tracked{}), {} not converged, marker RMS error mean {:.1f} mm",
                                 trial.c3d, ik.status.size(), problem.markers.size(), tasks ? ", tasks " + trial.ikTasks : ", weight 1",
                                 bad, rms >= 0 ? 1000 * ik.markerErrors.data.col(rms).mean() : std::nan("")));
  ik.coordinates.comments.push_back("inverse kinematics by myoknee of the markers of " + trial.c3d);
  return ik.coordinates;
}

bool trialHasEmg(const SubjectSpec& subject, const TrialSpec& trial) {
  return !trial.emg.empty() || (!trial.c3d.empty() && !subject.emgMap.empty());
}

io::Table trialExcitations(const SubjectSpec& subject, const TrialSpec& trial, const model::Model& model) {
  const io::EmgMap map = io::readEmgMap(subject.emgMap);
  if (const auto [file, atZero] = trialEmgC3d(trial); !file.empty()) {
    const io::C3dFile c3d = io::readC3d(file);
    io::Table raw = io::c3dAnalogTable(c3d, map.channels());
    const double shift = -(frameAtZero(atZero, c3d) - c3d.firstFrame) / c3d.frameRate;
    for (double& t : raw.time) t += shift;
    std::vector<std::string> names;
    for (const auto& m : model.muscles()) names.push_back(m.name);
    return signal::calcExcitations(raw, {}, map, names, nullptr, signal::EmgSettings{}).excitations;
  }
  return emgPerMuscle(io::readSto(trial.emg), map);
}

std::pair<double, double> trialWindow(const SubjectSpec& subject, const TrialSpec& trial, const io::Table& q) {
  if (trial.window.empty())
    return {std::isfinite(trial.start) ? trial.start : q.time.front(), std::isfinite(trial.end) ? trial.end : q.time.back()};
  const bool left = subject.kneeJoint.size() > 2 && subject.kneeJoint.compare(subject.kneeJoint.size() - 2, 2, "_l") == 0;
  const std::string side = left ? "Left" : "Right";
  const auto [file, atZero] = trialEmgC3d(trial);
  if (file.empty()) throw InputError("trial " + trial.name + ": window " + trial.window + " takes the gait events of a .c3d (c3d or a .c3d emg)");
  const io::C3dFile c3d = io::readC3d(file);
  const double shift = (frameAtZero(atZero, c3d) - 1) / c3d.pointRate;  // c3d event time: frame 1 at 0 s
  const double slack = 1.5 / c3d.pointRate;
  std::vector<double> strikes, offs;
  for (const auto& e : c3d.events) {
    if (e.context != side) continue;
    const double t = e.time - shift;
    if (e.label == "Foot Strike") strikes.push_back(t);
    else if (e.label == "Foot Off") offs.push_back(t);
  }
  std::sort(strikes.begin(), strikes.end());
  std::sort(offs.begin(), offs.end());
  auto firstAfter = [](const std::vector<double>& v, double t) {
    for (double x : v)
      if (x > t) return x;
    return std::numeric_limits<double>::quiet_NaN();
  };
  const double start = firstAfter(strikes, q.time.front() - slack);
  const double end = firstAfter(trial.window == "stance" ? offs : strikes, start);
  if (!std::isfinite(start) || !std::isfinite(end))
    throw InputError(inputMessage(file, "EVENT", fmt::format("a {} Foot Strike and its next {} {} within the coordinates (window {})", side, side,
                                                                  trial.window == "stance" ? "Foot Off" : "Foot Strike", trial.window)));
  if (end > q.time.back() + slack)
    throw InputError(inputMessage(file, "EVENT", fmt::format("window {} {:.4f}–{:.4f} s within the coordinates' {:.4f}–{:.4f} s", trial.window,
                                                                  start, end, q.time.front(), q.time.back())));
  return {std::max(start, q.time.front()), std::min(end, q.time.back())};
}

std::unique_ptr<mechanics::ExternalLoadSet> trialLoads(const TrialSpec& trial, const model::Model& model,
                                                       std::vector<std::string>& warnings) {
  if (trial.externalLoads.empty() && !trial.c3d.empty()) {
    const io::C3dFile c3d = io::readC3d(trial.c3d);
    io::ForcePlateOptions opt;
    opt.unloaded = io::CopWhenUnloaded::Zero;
    const auto plates = io::calcForcePlateLoads(c3d, opt);
    if (plates.empty()) return nullptr;
    std::vector<io::PlateFootAssignment> feet = io::assignPlatesToFeet(c3d, plates, opt.fzThreshold);
    for (const auto& [plate, side] : trial.plateFeet) {
      if (plate < 1 || plate > static_cast<int>(feet.size()))
        throw InputError(inputMessage(trial.c3d, "plate_feet", fmt::format("a plate from 1 to {} (got {})", feet.size(), plate)));
      auto& p = feet[static_cast<size_t>(plate - 1)];
      p.side = side == "none" ? "" : side;
      p.note = "as given";
    }
    io::ExternalLoads ext = io::externalLoadsForPlates(feet, trial.leftFootBody, trial.rightFootBody);
    ext.file = trial.c3d;
    ext.data = io::c3dGrfTable(c3d, plates, io::parseAxisRotation(trial.c3dRotation));
    io::resolveExternalForceColumns(ext);
    for (const auto& p : feet)
      warnings.push_back(fmt::format("{}: force plate {} {}{}", trial.c3d, p.plate,
                                     p.side.empty() ? std::string("not applied") : "applied to the " + p.side + " foot (" +
                                                                                      (p.side == "left" ? trial.leftFootBody : trial.rightFootBody) + ")",
                                     p.note.empty() ? fmt::format(", COP {:.3f} m from its markers (median)", p.medianDistance) : " — " + p.note));
    return std::make_unique<mechanics::ExternalLoadSet>(model, ext);
  }
  if (trial.externalLoads.empty()) return nullptr;
  const io::ExternalLoads ext = io::readExternalLoads(trial.externalLoads, trial.grf.empty() ? std::nullopt : std::optional<std::string>(trial.grf));
  for (const auto& w : ext.warnings) warnings.push_back(w);
  return std::make_unique<mechanics::ExternalLoadSet>(model, ext);
}

TrialRunResult runTrialVariant(const SubjectSpec& subject, const TrialSpec& trial, const VariantSpec& variant,
                               const std::vector<io::CeinmsMtuSpec>* calibrated) {
  TrialRunResult out;
  out.subject = subject.name;
  out.trial = trial.name;
  out.variant = variant.name;
  const std::string modelFile = variant.model.empty() ? subject.model : subject.models.at(variant.model);
  model::ModelSpec spec = io::readOsim(modelFile);
  const bool comak = variant.solver == Solver::Comak;
  // A COMAKTool settings file: its solver settings, frames and filter; its reserves where the subject has none.
  std::optional<solve::ComakToolRun> tool;
  if (comak && variant.comakTool) {
    tool = solve::mapComakToolSettings(*variant.comakTool);
    for (const auto& w : comakSettingsWarnings(*variant.comakTool, variant, subject)) out.warnings.push_back(w);
  }
  const std::string reserves = !subject.reserves.empty() ? subject.reserves : tool ? tool->reserves : std::string();
  if (!reserves.empty()) io::readActuatorForceSet(reserves, spec);
  if (variant.calibrated && !calibrated)
    throw InputError("variant " + variant.name + ": a calibrated variant needs the subject's calibration (myoknee study calibrates it)");
  if (comak && variant.calibrated) applyCalibratedMuscles(*calibrated, spec);
  const auto model = model::compile(spec, comak ? model::CompileOptions{} : model::CompileOptions::withoutContact());
  for (const auto& w : model->warnings()) out.warnings.push_back(w);
  const io::Table q = trialCoordinates(trial, *model, out.warnings);
  if (trial.coordinates.empty()) out.tables.emplace_back("inverse_kinematics.mot", q);
  const std::unique_ptr<mechanics::ExternalLoadSet> loads = trialLoads(trial, *model, out.warnings);
  std::optional<io::Table> excitations;
  if (trialHasEmg(subject, trial)) excitations = trialExcitations(subject, trial, *model);
  const auto [start, end] = trialWindow(subject, trial, q);

  io::Table excitationEstimate, contact;
  std::optional<Quantity> moments;
  io::Table momentEstimate, momentReference;
  std::vector<double> frameTime;
  std::vector<int> status, iterations;
  std::string codes;
  if (variant.solver == Solver::StaticOptimization) {
    solve::StaticOptimizationSettings s;
    s.trial.lowpassCutoff = variant.lowpass;
    s.trial.startTime = start;
    s.trial.endTime = end;
    s.convention = variant.convention == "tendon" ? solve::MuscleForceConvention::TendonForce
                                                  : solve::MuscleForceConvention::FibreForceOpenSim33;
    s.volumeWeighted = variant.volumeWeighted;
    const auto r = solve::runStaticOptimizationTrial(*model, q, loads.get(), s);
    for (const auto& f : r.frames) {
      frameTime.push_back(f.time);
      status.push_back(static_cast<int>(f.status));
      iterations.push_back(f.iterations);
    }
    codes = "0 optimal, 1 infeasible, 2 hessian not positive definite, 3 iteration limit";
    excitationEstimate = r.activation;
    momentEstimate = r.muscleMoment;
    momentReference = r.momentTarget;
    out.tables.emplace_back("solution_activations.sto", r.activation);
    out.tables.emplace_back("solution_forces.sto", r.force);
    contact = contactFromReaction(*model, subject, q, loads.get(), r.force, variant.lowpass, out);
  } else if (variant.solver == Solver::EmgAssisted) {
    solve::EmgAssistedSettings s;
    s.coordinates = variant.coordinates;
    s.secondaryCoordinates = variant.secondaryCoordinates;
    s.secondaryDriver = variant.secondaryDriver;
    s.trial.lowpassCutoff = variant.lowpass;
    s.trial.startTime = start;
    s.trial.endTime = end;
    s.trial.electromechanicalDelay = variant.electromechanicalDelay;
    if (variant.maxIterations > 0) s.solver.maxIterations = variant.maxIterations;
    if (variant.calibrated) s.subjectMtus = *calibrated;
    const auto r = solve::runEmgAssistedTrial(*model, q, loads.get(), *excitations, s);
    for (const auto& w : r.warnings) out.warnings.push_back(w);
    for (const auto& f : r.frames) {
      frameTime.push_back(f.time);
      status.push_back(static_cast<int>(f.report.status));
      iterations.push_back(f.report.iterations);
    }
    codes = "0 converged, 1 iteration limit, 2 line search failed, 3 QP failed";
    excitationEstimate = r.excitation;
    momentEstimate = r.torque;
    momentReference = r.inverseDynamics;
    // Joint reaction takes every muscle: those not solved carry no force.
    std::vector<std::string> names;
    for (const auto& m : model->muscles()) names.push_back(m.name);
    io::Table forces = makeTable("EMG-assisted muscle forces (muscles not solved: 0)", names, r.force.time);
    for (size_t c = 0; c < r.muscles.size(); ++c)
      forces.data.col(forces.requireColumn(r.muscles[c])) = r.force.data.col(static_cast<Eigen::Index>(c));
    out.tables.emplace_back("solution_excitations.sto", r.excitation);
    out.tables.emplace_back("solution_activations.sto", r.activation);
    out.tables.emplace_back("solution_forces.sto", forces);
    contact = contactFromReaction(*model, subject, q, loads.get(), forces, variant.lowpass, out);
  } else {
    // The settings file's values, then the variant's attributes as written over them.
    const auto given = [&](const char* attribute) { return !tool || variant.written(attribute); };
    const double lowpass = given("lowpass") ? variant.lowpass : tool->lowpassCutoff;
    const double step = given("step") ? variant.comakStep : std::max(tool->timeStep, 0.0);
    mechanics::TrialSettings ts;
    ts.lowpassCutoff = lowpass;
    ts.startTime = start;
    ts.endTime = end;
    if (step > 0)
      for (double t = start; t <= end + 1e-9; t += step) ts.times.push_back(std::min(t, end));
    ts.inverseDynamics = ts.musclePaths = false;
    ts.electromechanicalDelay = variant.electromechanicalDelay;
    const bool withEmg = variant.emgWeight > 0;
    const mechanics::Trial tr = mechanics::prepareTrial(*model, q, loads.get(), withEmg ? &*excitations : nullptr, ts);
    for (const auto& w : tr.warnings) out.warnings.push_back(w);
    solve::ComakSettings s = tool ? tool->solver : solve::ComakSettings{};
    if (given("coordinates")) s.primary = variant.coordinates;
    s.emgWeight = variant.emgWeight;                          // the reader took is_emg_assisted into account
    s.volumeWeighted = variant.volumeWeighted;
    s.activationDynamics.enabled = variant.activationDynamics;  // and use_activation_dynamics
    if (given("c1")) s.activationDynamics.c1 = variant.c1;
    if (given("c2")) s.activationDynamics.c2 = variant.c2;
    if (given("shape_factor")) s.activationDynamics.shapeFactor = variant.shapeFactor;
    if (variant.calibrated && variant.activationDynamics)
      for (const io::CeinmsMtuSpec& m : *calibrated) s.activationDynamics.muscles.push_back({m.name, m.c1, m.c2, m.shapeFactor});
    if (given("muscle_force"))
      s.muscleForce = variant.muscleForce == "rigid_tendon" ? solve::ComakMuscleForce::RigidTendon : solve::ComakMuscleForce::MaxIsometric;
    s.passiveMuscleForce = variant.passiveMuscleForce;
    const auto r = solve::solveComak(*model, tr, s);
    for (const auto& w : r.warnings) out.warnings.push_back(w);
    for (const auto& f : r.frames) {
      frameTime.push_back(f.time);
      status.push_back(static_cast<int>(f.status));
      iterations.push_back(f.iterations);
    }
    codes = "0 converged, 1 iteration limit, 2 QP failed, 3 line search failed";
    std::vector<std::string> names;
    for (model::MuscleId j : r.muscles) names.push_back(model->muscle(j).name);
    for (model::ActuatorId k : r.reserves) names.push_back(model->actuator(k).name);
    io::Table act = makeTable("COMAK activations", names, r.time), force = makeTable("COMAK forces", names, r.time);
    act.data = r.activation;
    force.data = r.force;
    excitationEstimate = act;
    if (variant.activationDynamics) {
      // The excitations are the unknowns, scored against the EMG; the activations follow by the filter.
      std::vector<std::string> muscles(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(r.muscles.size()));
      excitationEstimate = makeTable("COMAK excitations", muscles, r.time);
      excitationEstimate.data = r.excitation;
      out.tables.emplace_back("solution_excitations.sto", excitationEstimate);
    }
    out.tables.emplace_back("solution_activations.sto", act);
    out.tables.emplace_back("solution_forces.sto", force);
    out.tables.emplace_back("solution_kinematics.sto", solve::comakValuesTable(*model, r));
    const mechanics::JointMechanicsTables jm = mechanics::calcJointMechanics(*model, r.time, r.q, r.qdot);
    out.tables.emplace_back("joint_mechanics_contact.sto", jm.contact);
    if (subject.tibiofemoralContact.empty())
      throw InputError("subject " + subject.name + ": a COMAK variant needs tibiofemoral_contact (the contact force(s) of the knee)");
    contact = mechanics::tibiofemoralContact(jm.contact, subject.tibiofemoralContact, subject.kneeJoint);
  }
  out.frames = static_cast<int>(frameTime.size());
  for (int s : status) out.unconverged += s != 0;
  out.tables.emplace_back("convergence.sto", convergenceTable(frameTime, status, iterations, codes));
  contact.comments.push_back(fmt::format("body weight {} N", subject.bodyWeight));
  out.tables.emplace_back("contact_force_solution.sto", contact);

  // Scores.
  if (excitations) {
    const io::Table ref = emgAtFrames(*excitations, frameTime, variant.electromechanicalDelay);
    Quantity e;
    e.name = "excitation";
    e.units = "normalised";
    for (const auto& m : ref.labels)
      if (excitationEstimate.column(m) >= 0) e.columns.emplace_back(m, m), e.items.push_back(m);
    io::Table est = excitationEstimate;
    est.time = frameTime;  // the solver's frames, the same rows
    scoreQuantity(e, est, ref, out);
  }
  if (momentEstimate.rows() > 0) scoreQuantity(momentQuantity(subject, *model, momentEstimate), momentEstimate, momentReference, out);
  if (trial.hasContactReference) {
    const auto& cr = trial.contactReference;
    const io::Table ref = io::readSto(cr.file);
    Quantity c;
    c.name = "contact_force";
    c.units = "N";
    c.peaks = true;
    c.bodyWeight = subject.bodyWeight;
    c.settings.alignment = cr.alignment == "time" ? Alignment::Time : Alignment::Percent;
    c.settings.peakWindows = {{0, 50}, {50, 100}};
    const std::pair<const char*, std::string> items[] = {{"total", cr.total}, {"medial", cr.medial}, {"lateral", cr.lateral}};
    for (const auto& [item, col] : items)
      if (!col.empty()) c.columns.emplace_back(item, col), c.items.push_back(item);
    scoreQuantity(c, contact, ref, out);
  }
  out.status = out.unconverged == 0 ? "ok" : "unconverged";
  if (out.unconverged > 0) out.message = fmt::format("{} of {} frames not converged (convergence.sto)", out.unconverged, out.frames);
  return out;
}

TrialRunResult failedTrialRun(const SubjectSpec& subject, const TrialSpec& trial, const VariantSpec& variant, std::string message) {
  TrialRunResult r;
  r.subject = subject.name;
  r.trial = trial.name;
  r.variant = variant.name;
  r.status = "failed";
  for (auto& c : message)
    if (c == '\n' || c == '\t') c = ' ';
  r.message = std::move(message);
  return r;
}

TrialRunResult runTrialVariantCatching(const SubjectSpec& subject, const TrialSpec& trial, const VariantSpec& variant,
                                       const std::vector<io::CeinmsMtuSpec>* calibrated) {
  try {
    return runTrialVariant(subject, trial, variant, calibrated);
  } catch (const std::exception& e) {
    return failedTrialRun(subject, trial, variant,
                          dynamic_cast<const InputError*>(&e) ? std::string("input error: ") + e.what() : std::string("internal error: ") + e.what());
  }
}

void writeTrialResult(const TrialRunResult& result, const std::string& folder) {
  io::writeFolderAtomically(folder, [&](const fs::path& tmp) {
    for (const auto& [name, table] : result.tables) io::writeSto(table, (tmp / name).string());
    io::writeScoreTable(io::ScoreTable{result.scores, ""}, (tmp / "scores.csv").string());
    {
      io::AtomicFile f((tmp / "log.txt").string());
      for (const auto& w : result.warnings) f.stream() << w << "\n";
      f.commit();
    }
    io::AtomicFile f((tmp / "run.txt").string());
    f.stream() << "myoknee_version=" << version() << "\nstatus=" << result.status << "\nframes=" << result.frames << "\nunconverged=" << result.unconverged
               << "\nmessage=" << result.message << "\n";
    f.commit();
  });
}

TrialRunResult readTrialResult(const std::string& folder) {
  TrialRunResult r;
  const fs::path p(folder);
  std::ifstream in(p / "run.txt");
  if (!in) throw InputError(inputMessage((p / "run.txt").string(), "", "the run summary of a committed result folder"));
  for (std::string line; std::getline(in, line);) {
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string k = line.substr(0, eq), v = line.substr(eq + 1);
    if (k == "status") r.status = v;
    else if (k == "frames") r.frames = std::stoi(v);
    else if (k == "unconverged") r.unconverged = std::stoi(v);
    else if (k == "message") r.message = v;
    else if (k == "myoknee_version") r.version = v;
  }
  r.scores = io::readScoreTable((p / "scores.csv").string()).rows;
  return r;
}

}  // namespace myoknee::study
