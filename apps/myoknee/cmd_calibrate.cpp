// myoknee calibrate: muscle–tendon calibration from CEINMS users' files (a CEINMScalibrate setup
// XML: subject, excitation generator, calibration XML with its trials), as CEINMS calibrates
// (open-loop, stiff tendon, MinTorqueError, simulated annealing). Progress per temperature stage;
// writes the calibrated subject XML and a text report atomically; nothing on bad input.
#include "commands.h"

#include "myoknee/calibrate/calibration.h"
#include "myoknee/calibrate/ceinms_problem.h"
#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/ceinms_calibration.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>
#include <utility>

namespace myoknee::cli {
namespace {

struct CalibrateArgs {
  std::string setup, out, report;
  long maxEvaluations = 0;
  std::uint64_t seed = 1;
  bool overwrite = false;
};

int runCalibrate(const CalibrateArgs& a) {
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
  if (a.maxEvaluations > 0) sa.maxNoEval = a.maxEvaluations;
  const auto r = calibrate::calibrate(problem, sa, [](int stage, long evaluations, double f) {
    fmt::print(stderr, "stage {}: {} evaluations, objective {:.6g}\n", stage, evaluations, f);
  });
  std::vector<io::CeinmsCalibratedMtu> mtus;
  for (const auto& m : r.calibrated)
    mtus.push_back({m.name, m.p.c1, m.p.c2, m.p.shapeFactor, m.p.mtu.optimalFibreLength, m.p.mtu.tendonSlackLength,
                    m.p.mtu.strengthCoefficient});
  std::string text = fmt::format("# myoknee calibrate {} (seed {})\nobjective {:.6f} -> {:.6f}; {} evaluations, {} stages, {}; {:.2f} s\n",
                                 a.setup, a.seed, r.before.objective, r.after.objective, r.sa.evaluations, r.sa.stages,
                                 r.sa.converged ? "converged" : "evaluation budget spent", r.seconds);
  text += "# objective over evaluations (after each stage)\n";
  for (const auto& [e, f] : r.history) text += fmt::format("{}\t{:.6f}\n", e, f);
  text += "# moment RMSE per trial and DoF [N m]: before\tafter\n";
  for (std::size_t t = 0; t < problem.trials.size(); ++t)
    for (std::size_t k = 0; k < problem.dofs.size(); ++k)
      text += fmt::format("{}\t{}\t{:.4f}\t{:.4f}\n", problem.trials[t].name, problem.dofs[k], r.before.rmse[t][static_cast<Eigen::Index>(k)],
                          r.after.rmse[t][static_cast<Eigen::Index>(k)]);
  text += "# parameter\tbefore\tafter\n";
  for (std::size_t i = 0; i < problem.parameters.size(); ++i) {
    const auto& q = problem.parameters[i];
    const auto& j = static_cast<std::size_t>(q.muscles.front());
    text += fmt::format("{}\t{:.6g}\t{:.6g}\n", q.label, calibrate::getMtuParameter(problem.start[j], q.kind),
                        calibrate::getMtuParameter(r.calibrated[j], q.kind));
  }
  text += fmt::format("# {} coordinates end within 0.1 % of a bound\n", r.atBounds.size());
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
  c.app = app.add_subcommand("calibrate", "Muscle–tendon calibration from a CEINMS calibration setup XML (CEINMScalibrate's)");
  auto* cmd = c.app;
  cmd->add_option("--setup", args->setup, "CEINMS calibration setup (.xml: subjectFile, excitationGeneratorFile, calibrationFile, outputSubjectFile)")->required();
  cmd->add_option("--out", args->out, "calibrated subject XML (default: the setup's outputSubjectFile)");
  cmd->add_option("--report", args->report, "calibration report (default: <out>.report.txt)");
  cmd->add_option("--max-evaluations", args->maxEvaluations, "evaluation budget (default: the calibration XML's maxNoEval)");
  cmd->add_option("--seed", args->seed, "random seed of the simulated annealing (default 1)");
  cmd->add_flag("--overwrite", args->overwrite, "replace existing output files");
  c.run = [args] { return runCalibrate(*args); };
  return c;
}

}  // namespace myoknee::cli
