#include "myoknee/study/subject_calibration.h"

#include "myoknee/calibrate/model_problem.h"
#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/ceinms_calibration.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/knee_compartments.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/model/knee_side.h"
#include "myoknee/model/model.h"
#include "myoknee/muscle/millard_curves.h"
#include "myoknee/solve/comak.h"
#include "myoknee/solve/emg_assisted.h"
#include "myoknee/study/trial_inputs.h"
#include "myoknee/study/trial_run.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <limits>
#include <memory>
#include <stdexcept>
#include <tuple>

namespace myoknee::study {

namespace fs = std::filesystem;

namespace {

/// The subject's trial named in its calibration_trials. Throws InputError when it has none of that name.
const TrialSpec& calibrationTrial(const SubjectSpec& subject, const std::string& name) {
  for (const auto& t : subject.trials)
    if (t.name == name) return t;
  throw InputError("subject " + subject.name + ": calibration_trials names '" + name + "', which is not one of its trials");
}

/// The contact map of the knee joint of `contactModel` (calibration_contact_model) at the trial's
/// kinematics `q` (its columns by coordinate name; a coupled coordinate follows its coupler), as a
/// map of the calibrated model's muscles (by name; a muscle the contact model lacks has gain 0).
mechanics::KneeCompartmentMap contactMapOn(const model::Model& contactModel, const model::Model& model, const io::Table& q,
                                           const TrialSpec& spec, const TrialFiles& files, mechanics::TrialSettings ts,
                                           const SubjectSpec& subject, Eigen::Index frames, std::vector<std::string>& warnings) {
  const std::unique_ptr<mechanics::ExternalLoadSet> loads = trialLoads(spec, files, contactModel, warnings);
  ts.musclePaths = false;
  const mechanics::Trial tr = mechanics::prepareTrial(contactModel, q, loads.get(), nullptr, ts);
  const mechanics::KneeCompartmentMap m = mechanics::calcKneeCompartmentMap(contactModel, tr, subject.kneeJoint, {});
  if (m.medialGain.rows() != frames)
    throw std::logic_error(fmt::format("calibration_contact_model: {} frames on the contact model against {}", m.medialGain.rows(), frames));
  mechanics::KneeCompartmentMap out;
  out.medialOffset = m.medialOffset;
  out.lateralOffset = m.lateralOffset;
  const Eigen::Index nf = m.medialGain.rows(), nm = static_cast<Eigen::Index>(model.muscles().size());
  out.medialGain = Eigen::MatrixXd::Zero(nf, nm);
  out.lateralGain = Eigen::MatrixXd::Zero(nf, nm);
  for (Eigen::Index j = 0; j < nm; ++j) {
    bool found = false;
    for (size_t c = 0; c < contactModel.muscles().size(); ++c)
      if (contactModel.muscles()[c].name == model.muscles()[static_cast<size_t>(j)].name) {
        out.medialGain.col(j) = m.medialGain.col(static_cast<Eigen::Index>(c));
        out.lateralGain.col(j) = m.lateralGain.col(static_cast<Eigen::Index>(c));
        found = true;
      }
    if (!found)
      warnings.push_back(fmt::format("{}: calibration_contact_model {} has no muscle {} (no share in the contact terms)", spec.name,
                                     subject.calibrationContactModel, model.muscles()[static_cast<size_t>(j)].name));
  }
  return out;
}

}  // namespace

calibrate::CalibrationProblem makeSubjectCalibrationProblem(const SubjectSpec& subject, const VariantSpec& variant,
                                                            std::vector<std::string>& warnings,
                                                            const std::map<std::string, io::Table>* kinematics) {
  if (subject.calibrationTrials.empty())
    throw InputError("subject " + subject.name + ": calibration needs calibration_trials (names of its trials)");
  const std::string modelFile = variant.model.empty() ? subject.model : subject.models.at(variant.model);
  const auto model = model::compile(io::readOsim(modelFile), model::CompileOptions::withoutContact());
  for (const auto& w : model->warnings()) warnings.push_back(w);
  calibrate::ModelCalibrationSettings ms;
  const bool knee12 = variant.solver == Solver::Comak;
  ms.dofs = subject.calibrationDofs.empty() ? subject.momentCoordinates : subject.calibrationDofs;
  // The 12-DoF knee's side: the variant's, else the model's (model/knee_side.h).
  const auto side = [&] { return model::resolveKneeSide(*model, variant.side); };
  if (ms.dofs.empty() && knee12) ms.dofs = variant.coordinates.empty() ? model::comakDefaultPrimary(side()) : variant.coordinates;
  ms.medialWeight = subject.calibrationMedialWeight;
  ms.lateralWeight = subject.calibrationLateralWeight;
  if (knee12) {
    ms.secondaryCoordinates = variant.secondaryCoordinates.empty() ? solve::comakDefaultSecondary(*model, side()) : variant.secondaryCoordinates;
    ms.secondaryDriver = variant.secondaryDriver.empty() ? model::onSide("knee_flex", side()) : variant.secondaryDriver;
  } else {
    ms.secondaryCoordinates = variant.secondaryCoordinates;
    ms.secondaryDriver = variant.secondaryDriver;
  }

  std::shared_ptr<const model::Model> contactModel;
  if (knee12 && !subject.calibrationContactModel.empty())
    contactModel = model::compile(io::readOsim(subject.models.at(subject.calibrationContactModel)), model::CompileOptions::withoutContact());

  // The calibration trials: the trial stage, the hybrid solution's excitations of the muscles
  // without EMG, and the knee's contact map. (Deques: the calibration trials point into them.)
  std::deque<std::unique_ptr<mechanics::ExternalLoadSet>> loads;
  std::deque<mechanics::Trial> prepared;
  std::deque<mechanics::KneeCompartmentMap> maps;
  std::vector<calibrate::ModelCalibrationTrial> trials;
  const Eigen::Index nmModel = static_cast<Eigen::Index>(model->muscles().size());
  // Every calibration trial's files first, then the computing.
  std::vector<TrialFiles> files;
  for (const auto& name : subject.calibrationTrials) {
    const TrialSpec& spec = calibrationTrial(subject, name);
    if (!trialHasEmg(subject, spec)) throw InputError("subject " + subject.name + ": calibration trial " + name + " has no EMG");
    files.push_back(readTrialFiles(subject, spec, true));
    for (const auto& w : files.back().warnings) warnings.push_back(name + ": " + w);
  }
  for (size_t i = 0; i < subject.calibrationTrials.size(); ++i) {
    const std::string& name = subject.calibrationTrials[i];
    const TrialSpec* spec = &calibrationTrial(subject, name);
    const io::Table q = kinematics && kinematics->count(name) ? kinematics->at(name) : trialCoordinates(*spec, files[i], *model, warnings);
    loads.push_back(trialLoads(*spec, files[i], *model, warnings));
    const io::Table ex = trialExcitations(*spec, files[i], *model, warnings);
    mechanics::TrialSettings ts;
    ts.lowpassCutoff = variant.lowpass;
    std::tie(ts.startTime, ts.endTime) = emgCoveredWindow(*spec, trialWindow(subject, *spec, files[i], q), ex, variant.electromechanicalDelay,
                                                          kinematics && kinematics->count(name) ? 0.0 : frameStep(q), warnings);
    ts.electromechanicalDelay = variant.electromechanicalDelay;
    prepared.push_back(mechanics::prepareTrial(*model, q, loads.back().get(), &ex, ts));
    const mechanics::Trial& tr = prepared.back();
    for (const auto& w : tr.warnings) warnings.push_back(name + ": " + w);

    solve::EmgAssistedSettings hs;
    hs.mode = solve::EmgAssistedMode::Hybrid;
    hs.coordinates = variant.coordinates.empty() || knee12 ? ms.dofs : variant.coordinates;
    hs.secondaryCoordinates = ms.secondaryCoordinates;
    hs.secondaryDriver = ms.secondaryDriver;
    if (variant.muscleModel == "seed") hs.muscleForce = solve::EmgAssistedMuscleForce::RigidTendon;
    const solve::EmgAssistedResult hybrid = solve::solveEmgAssisted(*model, tr, hs);
    if (const int n = hybrid.unconverged(); n > 0)
      warnings.push_back(fmt::format("{}: the hybrid solution that synthesises the muscles without EMG left {} of {} frames unconverged",
                                         name, n, tr.frames()));
    calibrate::ModelCalibrationTrial ct;
    ct.name = name;
    ct.trial = &tr;
    ct.synthesised = Eigen::MatrixXd::Constant(tr.frames(), nmModel, std::numeric_limits<double>::quiet_NaN());
    for (size_t c = 0; c < hybrid.muscles.size(); ++c) {
      if (hybrid.hasEmg[c]) continue;
      for (Eigen::Index j = 0; j < nmModel; ++j)
        if (model->muscles()[static_cast<size_t>(j)].name == hybrid.muscles[c])
          ct.synthesised.col(j) = hybrid.excitation.data.col(static_cast<Eigen::Index>(c));
    }
    maps.push_back(knee12 && contactModel ? contactMapOn(*contactModel, *model, q, *spec, files[i], ts, subject, tr.frames(), warnings)
                                          : mechanics::calcKneeCompartmentMap(*model, tr, subject.kneeJoint, {}));
    ct.contact = &maps.back();
    trials.push_back(std::move(ct));
  }

  calibrate::CalibrationProblem problem = calibrate::makeModelCalibrationProblem(*model, trials, ms, warnings);
  // A seed-muscle variant is calibrated on the muscle it runs (rigid tendon, the model's Millard
  // curves, no passive force), not on CEINMS's.
  if (variant.muscleModel == "seed") {
    std::vector<muscle::MillardCurves> curves;
    for (const calibrate::CalibratedMtu& m : problem.start)
      for (const auto& mu : model->muscles())
        if (mu.name == m.name) curves.push_back(muscle::buildMillardCurves(mu.curveParameters, mu.name));
    for (muscle::OpenLoopTrial& t : problem.trials) t.seedCurves = curves;
  }
  return problem;
}

namespace {

/// The SA on out.problem and what follows from its result (calibrated subject, .osim values, report).
/// `from` (with `temperature`): continue from a previous calibration's SA coordinates at that temperature.
void runCalibration(SubjectCalibration& out, const SubjectSpec& subject, const VariantSpec& variant,
                    const SubjectCalibrationSettings& settings, const Eigen::VectorXd* from = nullptr, double temperature = 0) {
  const std::string modelFile = variant.model.empty() ? subject.model : subject.models.at(variant.model);
  const double kSpans = calibrate::ModelCalibrationSettings{}.momentArmThreshold;  // [m] a muscle spans a DoF above this
  calibrate::SimulatedAnnealingSettings sa;
  sa.seed = settings.seed;
  if (settings.maxEvaluations > 0) sa.maxNoEval = settings.maxEvaluations;
  else if (subject.calibrationEvaluations > 0) sa.maxNoEval = subject.calibrationEvaluations;
  // A budget given to myoknee is exact; CEINMS's default (200,000) keeps CEINMS's end-of-stage rule.
  if (settings.maxEvaluations > 0 || subject.calibrationEvaluations > 0) sa.budget = calibrate::SimulatedAnnealingSettings::Budget::exact;
  if (from) sa.T = temperature;
  out.modelFile = modelFile;
  out.result = calibrate::calibrate(out.problem, sa, settings.progress, from);

  // The calibrated subject (CEINMS) and model values (OpenSim).
  const calibrate::CalibrationProblem& p = out.problem;
  auto curve = [](const char* name, const muscle::CeinmsCurve& c) { return io::CeinmsCurveSpec{name, c.x(), c.y()}; };
  out.calibrated.emDelay = variant.electromechanicalDelay;
  out.calibrated.curves = {curve("activeForceLength", p.curves.activeForceLength), curve("passiveForceLength", p.curves.passiveForceLength),
                           curve("forceVelocity", p.curves.forceVelocity), curve("tendonForceStrain", p.curves.tendonForceStrain)};
  for (const auto& m : out.result.calibrated) {
    io::CeinmsMtuSpec s;
    s.name = m.name;
    s.c1 = m.p.c1;
    s.c2 = m.p.c2;
    s.shapeFactor = m.p.shapeFactor;
    s.optimalFibreLength = m.p.mtu.optimalFibreLength;
    s.pennationAngle = m.p.mtu.pennationAngleAtOptimal;
    s.tendonSlackLength = m.p.mtu.tendonSlackLength;
    s.maxIsometricForce = m.p.mtu.maxIsometricForce;
    s.strengthCoefficient = m.p.mtu.strengthCoefficient;
    s.maxContractionVelocity = m.p.mtu.maxContractionVelocity;
    s.damping = m.p.mtu.damping;
    out.calibrated.mtus.push_back(s);
    out.osim.push_back({m.name, m.p.mtu.maxIsometricForce * m.p.mtu.strengthCoefficient, m.p.mtu.optimalFibreLength,
                        m.p.mtu.tendonSlackLength});
  }
  out.calibrated.damping = out.calibrated.mtus.empty() ? 0.1 : out.calibrated.mtus.front().damping;
  for (size_t k = 0; k < p.dofs.size(); ++k) {
    io::CeinmsDofSpec d;
    d.name = p.dofs[k];
    for (size_t j = 0; j < p.start.size(); ++j) {
      bool spans = false;
      for (const auto& t : p.trials) spans = spans || t.momentArm[k].col(static_cast<Eigen::Index>(j)).cwiseAbs().maxCoeff() > kSpans;
      if (spans) d.mtuNames.push_back(p.start[j].name);
    }
    out.calibrated.dofs.push_back(std::move(d));
  }
  std::string trialsText;
  for (const auto& t : subject.calibrationTrials) trialsText += (trialsText.empty() ? "" : " ") + t;
  out.report = calibrate::calibrationReport(
      fmt::format("myoknee calibration of subject {} on {} (model {}, settings of variant {}, seed {}); {} parameters, {} muscles",
                  subject.name, trialsText, modelFile, variant.name, settings.seed, p.parameters.size(), p.start.size()),
      p, out.result);
}

void appendWarnings(SubjectCalibration& out) {
  if (out.warnings.empty()) return;
  out.report += "# warnings\n";
  for (const auto& w : out.warnings) out.report += w + "\n";
}

/// The COMAK runs of `variant` on the subject's calibration trials: their kinematics and forces
/// by trial name; frames and unconverged frames added up.
void runComakOnCalibrationTrials(const SubjectSpec& subject, const VariantSpec& variant, const io::CeinmsSubject* calibrated,
                                 std::map<std::string, io::Table>& kinematics, std::map<std::string, io::Table>& forces,
                                 KneeCalibrationIteration& it, std::vector<std::string>& warnings) {
  for (const auto& name : subject.calibrationTrials) {
    const TrialSpec* spec = &calibrationTrial(subject, name);
    TrialRunResult r = runTrialVariant(subject, *spec, variant, calibrated);
    for (auto& [file, table] : r.tables) {
      if (file == "solution_kinematics.sto") kinematics[name] = table;
      if (file == "solution_forces.sto") forces[name] = table;
    }
    it.comakFrames += r.frames;
    it.comakUnconverged += r.unconverged;
    if (r.unconverged > 0)
      warnings.push_back(fmt::format("{}: COMAK ({}) left {} of {} frames unconverged", name, variant.name, r.unconverged, r.frames));
  }
}

/// The largest change of an SA coordinate between two calibrations, as a fraction of its range
/// (coordinates by label; one that is in only one of them counts as a change of 1).
void parameterChange(const SubjectCalibration& now, const SubjectCalibration& before, KneeCalibrationIteration& it) {
  std::map<std::string, double> previous;
  for (size_t i = 0; i < before.problem.parameters.size(); ++i)
    previous[before.problem.parameters[i].label] = before.result.sa.x[static_cast<Eigen::Index>(i)];
  it.parameterChange = 0;
  for (size_t i = 0; i < now.problem.parameters.size(); ++i) {
    const calibrate::CalibrationParameter& p = now.problem.parameters[i];
    const auto f = previous.find(p.label);
    const double change = f == previous.end() ? 1.0 : std::abs(now.result.sa.x[static_cast<Eigen::Index>(i)] - f->second) / (p.upper - p.lower);
    if (change > it.parameterChange) it.parameterChange = change, it.parameterChanged = p.label;
  }
  if (now.problem.parameters.size() != before.problem.parameters.size() && it.parameterChange < 1)
    it.parameterChange = 1, it.parameterChanged = "the parameter set (functional groups changed)";
}

/// Whether two problems have the same SA coordinates (labels and ranges), so one can continue from the other.
bool sameParameters(const calibrate::CalibrationProblem& a, const calibrate::CalibrationProblem& b) {
  if (a.parameters.size() != b.parameters.size()) return false;
  for (size_t i = 0; i < a.parameters.size(); ++i)
    if (a.parameters[i].label != b.parameters[i].label || a.parameters[i].lower != b.parameters[i].lower ||
        a.parameters[i].upper != b.parameters[i].upper)
      return false;
  return true;
}

/// The largest relative change of a muscle's COMAK force over the calibration trials:
/// ‖F − F_previous‖ / max(‖F_previous‖, 5 % of the largest muscle's ‖F_previous‖).
void forceChange(const std::map<std::string, io::Table>& now, const std::map<std::string, io::Table>& before,
                 const std::vector<io::CeinmsMtuSpec>& muscles, KneeCalibrationIteration& it) {
  std::map<std::string, double> diff, norm;
  double largest = 0;
  for (const auto& [trial, table] : now) {
    const io::Table& prev = before.at(trial);
    for (const io::CeinmsMtuSpec& m : muscles) {
      const Eigen::Index c = table.column(m.name), cp = prev.column(m.name);
      if (c < 0 || cp < 0) continue;
      diff[m.name] += (table.data.col(c) - prev.data.col(cp)).squaredNorm();
      norm[m.name] += prev.data.col(cp).squaredNorm();
    }
  }
  for (const auto& [name, n] : norm) largest = std::max(largest, n);
  it.forceChange = 0;
  for (const auto& [name, d] : diff) {
    const double change = std::sqrt(d / std::max({norm[name], 0.05 * 0.05 * largest, 1e-300}));
    if (change > it.forceChange) it.forceChange = change, it.forceChanged = name;
  }
}

std::string loopReport(const SubjectCalibration& c, const SubjectSpec& subject) {
  std::string r = fmt::format(
      "# calibration loop with the 12-DoF knee (tolerance {} relative, at most {} iterations): {}\n"
      "iteration\tobjective_start\tobjective_end\tevaluations\tmax_parameter_change\tof\tmax_force_change\tof\tcomak_frames\tcomak_unconverged\n",
      subject.calibrationTolerance, subject.calibrationIterations,
      c.converged ? fmt::format("converged after {} iterations", c.iterations.size())
                  : fmt::format("NOT converged after {} iterations", c.iterations.size()));
  for (const auto& it : c.iterations)
    r += fmt::format("{}\t{:.6g}\t{:.6g}\t{}\t{:.4g}\t{}\t{:.4g}\t{}\t{}\t{}\n", it.iteration, it.objectiveStart, it.objectiveEnd,
                     it.evaluations, it.parameterChange, it.parameterChanged.empty() ? "-" : it.parameterChanged, it.forceChange,
                     it.forceChanged.empty() ? "-" : it.forceChanged, it.comakFrames, it.comakUnconverged);
  return r;
}

/// The loop with the 12-DoF knee (header).
SubjectCalibration calibrateWithKnee(const SubjectSpec& subject, const VariantSpec& variant, const SubjectCalibrationSettings& settings) {
  VariantSpec so = variant;
  so.name = variant.name + " uncalibrated, static optimisation";
  so.calibrated = so.activationDynamics = false;
  so.emgWeight = 0;
  std::map<std::string, io::Table> kinematics, forces, unusedForces;
  std::vector<std::string> loopWarnings;
  KneeCalibrationIteration first;
  runComakOnCalibrationTrials(subject, so, nullptr, kinematics, unusedForces, first, loopWarnings);

  SubjectCalibration out;
  std::vector<KneeCalibrationIteration> iterations;
  bool converged = false;
  for (int k = 1; k <= subject.calibrationIterations && !converged; ++k) {
    SubjectCalibration c;
    c.subject = subject.name;
    c.variant = variant.name;
    c.problem = makeSubjectCalibrationProblem(subject, variant, c.warnings, &kinematics);
    // After the first, each calibration continues from the previous optimum at the temperature of
    // its last stage (the same parameters), so a change measures the new kinematics, not the SA's
    // exploration of a flat objective from a fresh start.
    const bool warm = k > 1 && sameParameters(c.problem, out.problem);
    if (warm && subject.calibrationProximalWeight > 0) {
      c.problem.proximalCentre = out.result.sa.x;
      c.problem.proximalWeight = subject.calibrationProximalWeight * (out.result.after.objective - out.result.after.proximalTerm);
    }
    const double temperature = warm ? calibrate::SimulatedAnnealingSettings{}.T * std::pow(calibrate::SimulatedAnnealingSettings{}.rt, out.result.sa.stages - 1) : 0;
    runCalibration(c, subject, variant, settings, warm ? &out.result.sa.x : nullptr, temperature);
    KneeCalibrationIteration it;
    it.iteration = k;
    it.objectiveStart = c.result.before.objective;
    it.objectiveEnd = c.result.after.objective;
    it.evaluations = c.result.sa.evaluations;
    std::map<std::string, io::Table> nextKinematics, nextForces;
    runComakOnCalibrationTrials(subject, variant, &c.calibrated, nextKinematics, nextForces, it, loopWarnings);
    if (k > 1) {
      parameterChange(c, out, it);
      forceChange(nextForces, forces, c.calibrated.mtus, it);
      converged = it.parameterChange < subject.calibrationTolerance && it.forceChange < subject.calibrationTolerance;
    }
    if (settings.iterationProgress) settings.iterationProgress(it);
    iterations.push_back(it);
    out = std::move(c);
    kinematics = std::move(nextKinematics);
    forces = std::move(nextForces);
  }
  out.iterations = std::move(iterations);
  out.converged = converged;
  for (auto& w : loopWarnings) out.warnings.push_back(w);
  if (!converged)
    out.warnings.push_back(fmt::format("the calibration loop with the 12-DoF knee did not converge in {} iterations: the last changed a "
                                       "calibrated value by {:.3g} ({}) and a muscle force by {:.3g} ({}), tolerance {}",
                                       out.iterations.size(), out.iterations.back().parameterChange, out.iterations.back().parameterChanged,
                                       out.iterations.back().forceChange, out.iterations.back().forceChanged, subject.calibrationTolerance));
  out.report += loopReport(out, subject);
  appendWarnings(out);
  return out;
}

}  // namespace

SubjectCalibration calibrateSubject(const SubjectSpec& subject, const VariantSpec& variant, const SubjectCalibrationSettings& settings) {
  if (variant.solver == Solver::Comak) return calibrateWithKnee(subject, variant, settings);
  SubjectCalibration out;
  out.subject = subject.name;
  out.variant = variant.name;
  out.problem = makeSubjectCalibrationProblem(subject, variant, out.warnings);
  runCalibration(out, subject, variant, settings);
  appendWarnings(out);
  return out;
}

void writeSubjectCalibration(const SubjectCalibration& c, const SubjectSpec& subject, const std::string& folder) {
  io::writeFolderAtomically(folder, [&](const fs::path& tmp) {
    io::writeCeinmsSubject(c.calibrated, "myoknee calibration of subject " + subject.name + " (calibration_report.txt)",
                           (tmp / "calibrated_subject.xml").string());
    io::writeOsimWithMuscleValues(c.modelFile.empty() ? subject.model : c.modelFile, c.osim,
                                  "calibrated by myoknee (calibration_report.txt): max_isometric_force = F0 x strength, "
                                  "optimal_fiber_length, tendon_slack_length",
                                  (tmp / "calibrated.osim").string());
    io::AtomicFile f((tmp / "calibration_report.txt").string());
    f.stream() << c.report;
    f.commit();
  });
}

io::CeinmsSubject readSubjectCalibration(const std::string& folder) {
  return io::readCeinmsSubject((fs::path(folder) / "calibrated_subject.xml").string());
}

}  // namespace myoknee::study
