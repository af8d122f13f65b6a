#include "myoknee/study/subject_calibration.h"

#include "myoknee/calibrate/model_problem.h"
#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/ceinms_calibration.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/knee_compartments.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/model/model.h"
#include "myoknee/solve/emg_assisted.h"
#include "myoknee/study/trial_run.h"

#include <fmt/format.h>

#include <cmath>
#include <deque>
#include <filesystem>
#include <limits>
#include <memory>
#include <tuple>

namespace myoknee::study {

namespace fs = std::filesystem;

calibrate::CalibrationProblem makeSubjectCalibrationProblem(const SubjectSpec& subject, const VariantSpec& variant,
                                                            std::vector<std::string>& warnings) {
  if (subject.calibrationTrials.empty())
    throw InputError("subject " + subject.name + ": calibration needs calibration_trials (names of its trials)");
  const std::string modelFile = variant.model.empty() ? subject.model : subject.models.at(variant.model);
  const auto model = model::compile(io::readOsim(modelFile), model::CompileOptions::withoutContact());
  for (const auto& w : model->warnings()) warnings.push_back(w);
  calibrate::ModelCalibrationSettings ms;
  ms.dofs = subject.calibrationDofs.empty() ? subject.momentCoordinates : subject.calibrationDofs;
  ms.medialWeight = subject.calibrationMedialWeight;
  ms.lateralWeight = subject.calibrationLateralWeight;

  // The calibration trials: the trial stage, the hybrid solution's excitations of the muscles
  // without EMG, and the knee's contact map. (Deques: the calibration trials point into them.)
  std::deque<std::unique_ptr<mechanics::ExternalLoadSet>> loads;
  std::deque<mechanics::Trial> prepared;
  std::deque<mechanics::KneeCompartmentMap> maps;
  std::vector<calibrate::ModelCalibrationTrial> trials;
  const Eigen::Index nmModel = static_cast<Eigen::Index>(model->muscles().size());
  for (const auto& name : subject.calibrationTrials) {
    const TrialSpec* spec = nullptr;
    for (const auto& t : subject.trials)
      if (t.name == name) spec = &t;
    if (!spec) throw InputError("subject " + subject.name + ": calibration_trials names '" + name + "', which is not one of its trials");
    if (spec->emg.empty()) throw InputError("subject " + subject.name + ": calibration trial " + name + " has no EMG");
    const io::Table q = io::readSto(spec->coordinates);
    loads.push_back(trialLoads(*spec, *model, warnings));
    const io::Table ex = trialExcitations(subject, *spec, *model);
    mechanics::TrialSettings ts;
    ts.lowpassCutoff = variant.lowpass;
    std::tie(ts.startTime, ts.endTime) = trialWindow(subject, *spec, q);
    ts.electromechanicalDelay = variant.electromechanicalDelay;
    prepared.push_back(mechanics::prepareTrial(*model, q, loads.back().get(), &ex, ts));
    const mechanics::Trial& tr = prepared.back();
    for (const auto& w : tr.warnings) warnings.push_back(name + ": " + w);

    solve::EmgAssistedSettings hs;
    hs.mode = solve::EmgAssistedMode::Hybrid;
    hs.coordinates = variant.coordinates.empty() ? ms.dofs : variant.coordinates;
    hs.secondaryCoordinates = variant.secondaryCoordinates;
    hs.secondaryDriver = variant.secondaryDriver;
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
    maps.push_back(mechanics::calcKneeCompartmentMap(*model, tr, subject.kneeJoint, {}));
    ct.contact = &maps.back();
    trials.push_back(std::move(ct));
  }

  return calibrate::makeModelCalibrationProblem(*model, trials, ms, warnings);
}

SubjectCalibration calibrateSubject(const SubjectSpec& subject, const VariantSpec& variant, const SubjectCalibrationSettings& settings) {
  SubjectCalibration out;
  out.subject = subject.name;
  out.variant = variant.name;
  out.problem = makeSubjectCalibrationProblem(subject, variant, out.warnings);
  const std::string modelFile = variant.model.empty() ? subject.model : subject.models.at(variant.model);
  const double kSpans = calibrate::ModelCalibrationSettings{}.momentArmThreshold;  // [m] a muscle spans a DoF above this
  calibrate::SimulatedAnnealingSettings sa;
  sa.seed = settings.seed;
  if (settings.maxEvaluations > 0) sa.maxNoEval = settings.maxEvaluations;
  else if (subject.calibrationEvaluations > 0) sa.maxNoEval = subject.calibrationEvaluations;
  out.result = calibrate::calibrate(out.problem, sa, settings.progress);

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
  if (!out.warnings.empty()) {
    out.report += "# warnings\n";
    for (const auto& w : out.warnings) out.report += w + "\n";
  }
  return out;
}

void writeSubjectCalibration(const SubjectCalibration& c, const SubjectSpec& subject, const std::string& folder) {
  io::writeFolderAtomically(folder, [&](const fs::path& tmp) {
    io::writeCeinmsSubject(c.calibrated, "myoknee calibration of subject " + subject.name + " (calibration_report.txt)",
                           (tmp / "calibrated_subject.xml").string());
    io::writeOsimWithMuscleValues(subject.model, c.osim,
                                  "calibrated by myoknee (calibration_report.txt): max_isometric_force = F0 x strength, "
                                  "optimal_fiber_length, tendon_slack_length",
                                  (tmp / "calibrated.osim").string());
    io::AtomicFile f((tmp / "calibration_report.txt").string());
    f.stream() << c.report;
    f.commit();
  });
}

std::vector<io::CeinmsMtuSpec> readSubjectCalibration(const std::string& folder) {
  return io::readCeinmsSubject((fs::path(folder) / "calibrated_subject.xml").string()).mtus;
}

}  // namespace myoknee::study
