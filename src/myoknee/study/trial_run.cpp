#include "myoknee/study/trial_run.h"

#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/opensim_labels.h"
#include "myoknee/io/osim.h"
#include "myoknee/mechanics/joint_mechanics.h"
#include "myoknee/mechanics/joint_reaction.h"
#include "myoknee/mechanics/knee_compartments.h"
#include "myoknee/model/model.h"
#include "myoknee/muscle/activation.h"
#include "myoknee/solve/comak_tool_settings.h"
#include "myoknee/mechanics/gait_events.h"
#include "myoknee/model/frame_table.h"
#include "myoknee/study/cycle_kinematics.h"
#include "myoknee/study/score.h"
#include "myoknee/study/trial_inputs.h"
#include "myoknee/study/variant_solvers.h"
#include "myoknee/version.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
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

/// The excitations at (t − delay) for every frame time t (muscle::delayedExcitation: linear, the
/// first/last sample held outside).
io::Table emgAtFrames(const io::Table& ex, const std::vector<double>& frames, double delay) {
  io::Table out = makeTable(fmt::format("EMG excitations at the frames, delayed by {} s", delay), ex.labels, frames);
  for (Eigen::Index c = 0; c < ex.data.cols(); ++c) {
    const Eigen::VectorXd v = ex.data.col(c);
    for (size_t f = 0; f < frames.size(); ++f)
      out.data(static_cast<Eigen::Index>(f), c) = muscle::delayedExcitation(ex.time.data(), v.data(), ex.rows(), frames[f], delay);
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

io::Table convergenceTable(const std::vector<SolverFrame>& frames) {
  std::vector<double> time;
  for (const auto& f : frames) time.push_back(f.time);
  io::Table t = makeTable("convergence", {"converged", "status", "iterations"}, time);
  for (size_t f = 0; f < frames.size(); ++f)
    t.data.row(static_cast<Eigen::Index>(f)) << (frames[f].status == solve::SolveStatus::Converged ? 1 : 0),
        static_cast<int>(frames[f].status), frames[f].iterations;
  t.comments.push_back(std::string("status: ") + solve::solveStatusCodes());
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
  for (const char* a : {"lowpass", "coordinates", "secondary_coordinates", "step", "emg_weight", "activation_dynamics", "c1", "c2",
                        "shape_factor", "muscle_force", "muscle_model", "contact_energy_weight", "reserve_weight", "udot_tolerance", "settle", "line_search",
                        "max_iterations"})
    if (variant.written(a)) overridden += std::string(overridden.empty() ? "" : ", ") + a;
  if (!overridden.empty()) out.push_back(fmt::format("comak_settings {}: variant {} replaces its values with {}", s.file, variant.name, overridden));
  for (const auto& n : s.notes) out.push_back("comak_settings: " + n);
  return out;
}


/// The implant kinematics over the run's gait cycles (study/cycle_kinematics.h): when the model has
/// /bodyset/femur_<s>/femur_implant and /bodyset/tibia_<s>/tibia_implant (s: the knee's side) and
/// the trial's plates give whole cycles of that side's foot within the solved frames, the pose of
/// femur_implant in tibia_implant over them; cycles holding an unconverged frame are left out (named
/// in the warnings and the header). Else nothing.
std::optional<io::Table> implantCycleKinematics(const model::Model& model, const SubjectSpec& subject, const TrialSpec& trial,
                                                const TrialFiles& files, const solve::ComakResult& r, const std::vector<SolverFrame>& frames,
                                                std::vector<std::string>& warnings) {
  if (!files.externalLoads || r.time.size() < 2) return std::nullopt;
  const bool left = subject.kneeJoint.size() > 2 && subject.kneeJoint.compare(subject.kneeJoint.size() - 2, 2, "_l") == 0;
  const char s = left ? 'l' : 'r';
  const model::FrameTable table(model);
  const auto femur = table.find(fmt::format("/bodyset/femur_{}/femur_implant", s)), tibia = table.find(fmt::format("/bodyset/tibia_{}/tibia_implant", s));
  if (!femur || !tibia) return std::nullopt;
  const std::string body = left ? trial.leftFootBody : trial.rightFootBody;
  std::vector<mechanics::GaitWindow> cycles;
  try {
    const auto events = mechanics::footEventsFromLoads(*files.externalLoads, body, {trial.windowThreshold, trial.windowMinDuration}, trial.name);
    cycles = cyclesWithin(mechanics::gaitWindows(events.strikes(), events.offs(), mechanics::GaitWindowKind::Cycle), r.time.front(), r.time.back());
  } catch (const InputError&) {
    return std::nullopt;  // the foot has no plates: no cycles
  }
  std::string leftOut;
  for (size_t i = cycles.size(); i-- > 0;) {
    int bad = 0;
    for (const auto& f : frames)
      if (f.time >= cycles[i].start - 1e-9 && f.time <= cycles[i].end + 1e-9 && f.status != solve::SolveStatus::Converged) ++bad;
    if (bad == 0) continue;
    leftOut = fmt::format("{:.4f}-{:.4f} s ({} unconverged){}{}", cycles[i].start, cycles[i].end, bad, leftOut.empty() ? "" : ", ", leftOut);
    cycles.erase(cycles.begin() + static_cast<std::ptrdiff_t>(i));
  }
  if (!leftOut.empty()) warnings.push_back("cycle_kinematics.sto: cycles left out of the mean for unconverged frames: " + leftOut);
  if (cycles.empty()) return std::nullopt;
  model::Data data(model);
  io::Table t = cycleKinematicsTable(normaliseCycles(r.time, calcPoseSeries(model, data, r.q, *femur, *tibia), cycles, trial.name));
  t.header["child_frame"] = femur->name;
  t.header["parent_frame"] = tibia->name;
  if (!leftOut.empty()) t.header["left_out"] = leftOut;
  return t;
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

TrialRunResult runTrialVariant(const SubjectSpec& subject, const TrialSpec& trial, const VariantSpec& variant,
                               const io::CeinmsSubject* calibrated) {
  TrialRunResult out;
  out.subject = subject.name;
  out.trial = trial.name;
  out.variant = variant.name;
  // Every input is read and checked first: the model (with reserves, and a calibrated COMAK
  // variant's muscles), a COMAKTool settings file's mapping, the trial's files.
  const std::string modelFile = variant.model.empty() ? subject.model : subject.models.at(variant.model);
  model::ModelSpec spec = io::readOsim(modelFile);
  const bool comak = variant.solver == Solver::Comak;
  std::optional<solve::ComakToolRun> tool;
  if (comak && variant.comakTool) {
    tool = solve::mapComakToolSettings(*variant.comakTool);
    for (const auto& w : comakSettingsWarnings(*variant.comakTool, variant, subject)) out.warnings.push_back(w);
  }
  const auto own = variant.model.empty() ? subject.modelReserves.end() : subject.modelReserves.find(variant.model);
  const std::string reserves = own != subject.modelReserves.end() ? own->second
                               : !subject.reserves.empty()         ? subject.reserves
                               : tool                              ? tool->reserves
                                                                   : std::string();
  if (!reserves.empty()) io::readActuatorForceSet(reserves, spec);
  if (variant.calibrated && !calibrated)
    throw InputError("variant " + variant.name + ": a calibrated variant needs the subject's calibration (myoknee study calibrates it)");
  if (comak && variant.calibrated) applyCalibratedMuscles(calibrated->mtus, spec);
  if (comak && subject.tibiofemoralContact.empty())
    throw InputError("subject " + subject.name + ": a COMAK variant needs tibiofemoral_contact (the contact force(s) of the knee)");
  const bool hasEmg = trialHasEmg(subject, trial);
  const TrialFiles files = readTrialFiles(subject, trial, hasEmg);
  out.warnings.insert(out.warnings.end(), files.warnings.begin(), files.warnings.end());

  // Then the computing: the model, the trial's coordinates, loads, EMG and window, the solver.
  const auto model = model::compile(spec, comak ? model::CompileOptions{} : model::CompileOptions::withoutContact());
  for (const auto& w : model->warnings()) out.warnings.push_back(w);
  const io::Table q = trialCoordinates(trial, files, *model, out.warnings);
  if (!files.coordinates) out.tables.emplace_back("inverse_kinematics.mot", q);
  const std::unique_ptr<mechanics::ExternalLoadSet> loads = trialLoads(trial, files, *model, out.warnings);
  std::optional<io::Table> excitations;
  if (hasEmg) excitations = trialExcitations(trial, files, *model, out.warnings);
  const auto [start, end] = excitations ? emgCoveredWindow(trial, trialWindow(subject, trial, files, q), *excitations,
                                                          variant.electromechanicalDelay,
                                                          comak && variant.comakStep > 0 ? 0.0 : frameStep(q), out.warnings)
                                         : trialWindow(subject, trial, files, q);
  SolverInputs in;
  in.model = model.get();
  in.coordinates = &q;
  in.loads = loads.get();
  in.excitations = excitations ? &*excitations : nullptr;
  in.start = start;
  in.end = end;
  in.calibrated = calibrated;
  in.comakTool = tool ? &*tool : nullptr;
  SolverRun run = runVariantSolver(in, variant);
  out.warnings.insert(out.warnings.end(), run.warnings.begin(), run.warnings.end());
  for (auto& t : run.tables) out.tables.push_back(std::move(t));

  // The knee contact force of the solution: the joint reaction of the muscle forces (SO,
  // EMG-assisted), the articular contact at the solved kinematics (COMAK).
  io::Table contact;
  if (run.comak) {
    const mechanics::JointMechanicsTables jm = mechanics::calcJointMechanics(*model, run.comak->time, run.comak->q, run.comak->qdot);
    out.tables.emplace_back("joint_mechanics_contact.sto", jm.contact);
    contact = mechanics::tibiofemoralContact(jm.contact, subject.tibiofemoralContact, subject.kneeJoint);
    if (auto k = implantCycleKinematics(*model, subject, trial, files, *run.comak, run.frames, out.warnings))
      out.tables.emplace_back("cycle_kinematics.sto", std::move(*k));
  } else {
    contact = contactFromReaction(*model, subject, q, loads.get(), run.muscleForces, variant.lowpass, out);
  }
  std::vector<double> frameTime;
  for (const auto& f : run.frames) frameTime.push_back(f.time);
  out.frames = static_cast<int>(run.frames.size());
  out.unconverged = run.unconverged();
  out.tables.emplace_back("convergence.sto", convergenceTable(run.frames));
  contact.comments.push_back(fmt::format("body weight {} N", subject.bodyWeight));
  out.tables.emplace_back("contact_force_solution.sto", contact);

  // Scores.
  if (excitations) {
    const io::Table ref = emgAtFrames(*excitations, frameTime, variant.electromechanicalDelay);
    Quantity e;
    e.name = "excitation";
    e.units = "normalised";
    for (const auto& m : ref.labels)
      if (run.excitation.column(m) >= 0) e.columns.emplace_back(m, m), e.items.push_back(m);
    io::Table est = run.excitation;
    est.time = frameTime;  // the solver's frames, the same rows
    scoreQuantity(e, est, ref, out);
  }
  if (run.muscleMoment.rows() > 0) scoreQuantity(momentQuantity(subject, *model, run.muscleMoment), run.muscleMoment, run.momentTarget, out);
  if (files.contactReference) {
    const auto& cr = trial.contactReference;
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
    scoreQuantity(c, contact, *files.contactReference, out);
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
                                       const io::CeinmsSubject* calibrated) {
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
  const std::string file = (p / "run.txt").string();
  std::ifstream in(file);
  if (!in) throw InputError(inputMessage(file, "", "the run summary of a committed result folder"));
  // frames= and unconverged=: counts (a whole number 0 … 2^31 − 1, nothing else on the line).
  const auto count = [&](const std::string& v, int line, const std::string& key) {
    int n = -1;
    const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
    if (ec != std::errc() || end != v.data() + v.size() || n < 0)
      throw InputError(inputMessage(file, fmt::format("line {}", line), key + "= with a whole number of frames >= 0, not '" + v + "'"));
    return n;
  };
  bool hasStatus = false;
  int number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string k = line.substr(0, eq), v = line.substr(eq + 1);
    if (k == "status") {
      if (v != "ok" && v != "unconverged" && v != "failed")
        throw InputError(inputMessage(file, fmt::format("line {}", number), "status=ok, unconverged or failed, not '" + v + "'"));
      r.status = v;
      hasStatus = true;
    } else if (k == "frames") {
      r.frames = count(v, number, k);
    } else if (k == "unconverged") {
      r.unconverged = count(v, number, k);
    } else if (k == "message") {
      r.message = v;
    } else if (k == "myoknee_version") {
      r.version = v;
    }
  }
  if (!hasStatus) throw InputError(inputMessage(file, "", "a status= line (the run summary of a committed result folder)"));
  if (r.unconverged > r.frames)
    throw InputError(inputMessage(file, "", fmt::format("at most frames={} unconverged frames, not {}", r.frames, r.unconverged)));
  r.scores = io::readScoreTable((p / "scores.csv").string()).rows;
  return r;
}

}  // namespace myoknee::study
