// myoknee calibrate: muscle–tendon calibration, by simulated annealing, on either route:
//   --setup: CEINMS users' files (a CEINMScalibrate setup XML: subject, excitation generator,
//     calibration XML with its trials), as CEINMS calibrates (open-loop, stiff tendon,
//     MinTorqueError); writes the calibrated subject XML and a text report.
//   --study/--subject: a study file's subject (OpenSim model, its calibration_trials with IK, GRF
//     and EMG), the seed's objective with the knee contact-force terms (study/subject_calibration.h);
//     writes a folder: calibrated_subject.xml, calibrated.osim, calibration_report.txt.
// Progress per temperature stage; outputs written atomically; nothing on bad input.
#include "commands.h"

#include "myoknee/calibrate/calibration.h"
#include "myoknee/calibrate/ceinms_problem.h"
#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/ceinms_calibration.h"
#include "myoknee/io/study_file.h"
#include "myoknee/study/subject_calibration.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <utility>

namespace myoknee::cli {
namespace {

struct CalibrateArgs {
  std::string setup, out, report, study, subject, variant, root;
  long maxEvaluations = 0;
  std::uint64_t seed = 1;
  bool overwrite = false;
};

int runStudyCalibration(const CalibrateArgs& a) {
  if (a.out.empty()) throw InputError("--study needs --out (the calibration folder to write)");
  if (!a.report.empty()) throw InputError("--report applies to --setup (the --study route writes calibration_report.txt in --out)");
  if (std::filesystem::exists(a.out) && !a.overwrite) throw InputError(inputMessage(a.out, "", "output exists; pass --overwrite to replace it"));
  checkOutputPath(std::filesystem::absolute(a.out).string(), true);
  const study::StudySpec spec = io::readStudyFile(a.study, a.root);
  study::checkStudySettings(spec);
  const study::SubjectSpec* subject = nullptr;
  for (const auto& s : spec.subjects)
    if (s.name == a.subject) subject = &s;
  if (!subject) throw InputError(inputMessage(a.study, "--subject", "the name of one of its <Subject>s (got '" + a.subject + "')"));
  const study::VariantSpec* variant = nullptr;
  for (const auto& v : spec.variants)
    if (a.variant.empty() ? v.calibrated && std::find(subject->variants.begin(), subject->variants.end(), v.name) != subject->variants.end()
                          : v.name == a.variant)
      variant = variant ? variant : &v;
  if (!variant)
    throw InputError(inputMessage(a.study, "--variant", a.variant.empty() ? "a calibrated variant of subject " + a.subject + " (or name one with --variant)"
                                                                          : "the name of one of its <Variant>s (got '" + a.variant + "')"));
  if (variant->solver == study::Solver::StaticOptimization)
    throw InputError(inputMessage(a.study, "--variant", "an emg_assisted or comak variant (its settings drive the calibration)"));
  study::SubjectCalibrationSettings cs;
  cs.seed = a.seed;
  cs.maxEvaluations = a.maxEvaluations;
  cs.progress = [](int stage, long evaluations, double f) {
    fmt::print(stderr, "stage {}: {} evaluations, objective {:.6g}\n", stage, evaluations, f);
  };
  cs.iterationProgress = [](const study::KneeCalibrationIteration& it) {
    fmt::print(stderr, "calibration iteration {} with the 12-DoF knee: objective {:.6g} -> {:.6g}; change from the previous: "
                       "calibrated values {:.3g} ({}), muscle forces {:.3g} ({}); COMAK {} of {} frames unconverged\n",
               it.iteration, it.objectiveStart, it.objectiveEnd, it.parameterChange, it.parameterChanged.empty() ? "-" : it.parameterChanged,
               it.forceChange, it.forceChanged.empty() ? "-" : it.forceChanged, it.comakUnconverged, it.comakFrames);
  };
  const study::SubjectCalibration c = study::calibrateSubject(*subject, *variant, cs);
  for (const auto& w : c.warnings) spdlog::warn("{}", w);
  study::writeSubjectCalibration(c, *subject, a.out);
  spdlog::info("objective {:.6f} -> {:.6f} ({} evaluations, {:.1f} s); wrote {}/calibrated_subject.xml, calibrated.osim, calibration_report.txt",
               c.result.before.objective, c.result.after.objective, c.result.sa.evaluations, c.result.seconds, a.out);
  if (!c.converged) {
    spdlog::error("the calibration loop with the 12-DoF knee did not converge in {} iterations (calibration_report.txt): exit code 1",
                  c.iterations.size());
    return 1;
  }
  return 0;
}

int runCalibrate(const CalibrateArgs& a) {
  if (a.setup.empty() == a.study.empty()) throw InputError("give either --setup (CEINMS files) or --study with --subject");
  if (!a.study.empty()) {
    if (a.subject.empty()) throw InputError("--study needs --subject");
    return runStudyCalibration(a);
  }
  if (!a.subject.empty() || !a.variant.empty() || !a.root.empty()) throw InputError("--subject, --variant and --root apply to --study");
  const auto setup = io::readCeinmsCalibrationSetup(a.setup);
  const std::string out = a.out.empty() ? setup.outputSubjectFile : a.out;
  const std::string report = a.report.empty() ? out + ".report.txt" : a.report;
  checkOutputPath(out, a.overwrite);
  checkOutputPath(report, a.overwrite);
  for (const auto& [file, element] : {std::pair{&setup.subjectFile, "subjectFile"}, {&setup.excitationGeneratorFile, "excitationGeneratorFile"},
                                      {&setup.calibrationFile, "calibrationFile"}})
    if (!std::filesystem::is_regular_file(*file))
      throw InputError(inputMessage(*file, "", fmt::format("file not found ({} in {})", element, a.setup)));
  const auto subject = io::readCeinmsSubject(setup.subjectFile);
  const auto map = io::readCeinmsExcitationMap(setup.excitationGeneratorFile);
  const auto settings = io::readCeinmsCalibrationSettings(setup.calibrationFile);
  if (settings.steps.size() != 1)
    throw InputError(inputMessage(setup.calibrationFile, "<calibrationSteps>", "only one <step> is supported yet"));
  std::vector<std::string> warnings;
  const auto problem = calibrate::makeCeinmsCalibrationProblem(subject, map, settings.steps.front(), settings.trialFiles, warnings);
  for (const auto& w : warnings) spdlog::warn("{}", w);
  auto sa = calibrate::ceinmsAnnealingSettings(settings, a.seed);
  if (a.maxEvaluations > 0) {  // the user's budget: exact (the XML's maxNoEval keeps CEINMS's rule)
    sa.maxNoEval = a.maxEvaluations;
    sa.budget = calibrate::SimulatedAnnealingSettings::Budget::exact;
  }
  const auto r = calibrate::calibrate(problem, sa, [](int stage, long evaluations, double f) {
    fmt::print(stderr, "stage {}: {} evaluations, objective {:.6g}\n", stage, evaluations, f);
  });
  std::vector<io::CeinmsCalibratedMtu> mtus;
  for (const auto& m : r.calibrated)
    mtus.push_back({m.name, m.p.c1, m.p.c2, m.p.shapeFactor, m.p.mtu.optimalFibreLength, m.p.mtu.tendonSlackLength,
                    m.p.mtu.strengthCoefficient});
  const std::string text = calibrate::calibrationReport(fmt::format("myoknee calibrate {} (seed {})", a.setup, a.seed), problem, r);
  io::AtomicFile rep(report);
  rep.stream() << text;
  io::writeCalibratedCeinmsSubject(setup.subjectFile, mtus, setup.calibrationFile, out);
  rep.commit();
  spdlog::info("objective {:.6f} -> {:.6f}; wrote {}, {}", r.before.objective, r.after.objective, out, report);
  return 0;
}

}  // namespace

Command addCalibrate(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  Command c;
  c.app = app.add_subcommand("calibrate", "Muscle–tendon calibration: from a CEINMS calibration setup XML, or a study subject's OpenSim model and trials");
  auto* cmd = c.app;
  cmd->add_option("--setup", args->setup, "CEINMS calibration setup (.xml: subjectFile, excitationGeneratorFile, calibrationFile, outputSubjectFile)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--study", args->study, "study file (.xml) whose --subject is calibrated on its calibration_trials")->check(CLI::ExistingFile);
  cmd->add_option("--subject", args->subject, "--study: the subject to calibrate");
  cmd->add_option("--variant", args->variant, "--study: the EMG-assisted variant whose settings are used (default: the subject's calibrated one)");
  cmd->add_option("--root", args->root, "--study: folder its relative data paths are resolved against");
  cmd->add_option("--out", args->out, "--setup: calibrated subject XML (default: the setup's outputSubjectFile); --study: the folder to write");
  cmd->add_option("--report", args->report, "calibration report (default: <out>.report.txt)");
  cmd->add_option("--max-evaluations", args->maxEvaluations, "evaluation budget, never exceeded (default: the calibration XML's maxNoEval)")
      ->check(positiveNumber());
  cmd->add_option("--seed", args->seed, "random seed of the simulated annealing (default 1)");
  cmd->add_flag("--overwrite", args->overwrite, "replace existing output files");
  c.run = [args] { return runCalibrate(*args); };
  return c;
}

}  // namespace myoknee::cli
