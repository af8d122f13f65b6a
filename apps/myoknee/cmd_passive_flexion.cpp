// myoknee passive-flexion: knee flexion swept with the secondary knee coordinates in
// quasi-static equilibrium at every step (muscles at a small constant activation, no external
// load); secondary kinematics, ligament and contact forces, per-step status, and the secondary
// coordinates as SimmSplines of flexion (FunctionSet .xml).
#include "commands.h"

#include "myoknee/error.h"
#include "myoknee/bounds.h"
#include "myoknee/model/knee_side.h"
#include "myoknee/io/function_set.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/output_set.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/knee_graft.h"
#include "myoknee/mechanics/passive_flexion.h"
#include "myoknee/units.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <memory>

namespace myoknee::cli {

namespace {

struct PassiveFlexionArgs {
  std::string model, out, prefix, side;
  double start = 0, end = 90, step = 5, activation = 0.01;
  int maxIterations = 40;
  bool overwrite = false, noPassive = false, noSettle = false, timing = false;
};

int runPassiveFlexion(const PassiveFlexionArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto spec = io::readOsim(a.model);
  for (const auto& w : spec.warnings) spdlog::debug("{}", w);
  const auto model = model::compile(spec);
  for (const auto& w : model->warnings()) spdlog::warn("{}", w);
  if (!(a.activation >= 0 && a.activation <= 1))
    throw InputError(inputMessage("--activation", "value", fmt::format("an activation in [0, 1] (got {})", a.activation)));

  (void)boundedStepCount(a.start, a.end, a.step, "--step");  // --start … --end by --step: a sweep of bounded size
  mechanics::PassiveFlexionOptions o;
  o.side = model::resolveKneeSide(*model, a.side);
  o.equilibrium.secondary = mechanics::kneeSecondaryCoordinates(*model, *o.side);
  o.start = a.start;
  o.end = a.end;
  o.step = a.step;
  o.activation = a.activation;
  o.passiveMuscleForce = !a.noPassive;
  o.equilibrium.maxIterations = a.maxIterations;
  o.equilibrium.settleFallback = !a.noSettle;

  // Every output path, checked before anything is computed.
  const std::string prefix = outputPrefix(a.prefix, model->name(), a.model);
  const std::filesystem::path dir(a.out);
  const std::string kinFile = (dir / (prefix + "_passive_flexion_kinematics.sto")).string();
  const std::string ligFile = (dir / (prefix + "_passive_flexion_ligaments.sto")).string();
  const std::string conFile = (dir / (prefix + "_passive_flexion_contact.sto")).string();
  const std::string statusFile = (dir / (prefix + "_passive_flexion_status.sto")).string();
  const std::string fnFile = (dir / (prefix + "_secondary_coordinate_functions.xml")).string();
  io::OutputSet outputs(a.overwrite);
  outputs.folder(a.out);
  for (const auto& p : {kinFile, ligFile, conFile, statusFile, fnFile}) outputs.add(p);

  model::Data data(*model);
  const auto result = mechanics::runPassiveFlexion(
      *model, data, o, [](int i, int n, const mechanics::PassiveFlexionStep& s) {
        const auto& e = s.report;
        fmt::print(stderr, "step {}/{}: flexion {:.1f} deg: {} ({} Newton iterations, {} settle steps, residual {:.3g} N / {:.3g} N·m, {:.2f} s)\n",
                   i + 1, n, s.flexion * kRadToDeg, mechanics::toString(e.status), e.newtonIterations, e.settleSteps,
                   e.maxForceResidual, e.maxMomentResidual, s.seconds);
      });

  const std::string note = fmt::format("myoknee passive-flexion: model {}, knee_flex_{} {}..{} step {} deg, activation {}{}", a.model, model::sideSuffix(*o.side),
                                       a.start, a.end, a.step, a.activation, a.noPassive ? " (no passive muscle force)" : "");
  io::Table kin = mechanics::secondaryKinematicsTable(*model, result, o);
  io::Table lig = mechanics::ligamentForceTable(*model, result);
  io::Table con = mechanics::contactForceTable(*model, result);
  io::Table status = mechanics::passiveFlexionStatusTable(result, a.timing);
  for (io::Table* t : {&kin, &lig, &con, &status}) t->comments.insert(t->comments.begin(), note);
  io::writeSto(kin, outputs.stage(kinFile));
  io::writeSto(lig, outputs.stage(ligFile));
  io::writeSto(con, outputs.stage(conFile));
  io::writeSto(status, outputs.stage(statusFile));
  const auto functions = mechanics::fitSecondaryFunctions(*model, result);
  if (!functions.empty() && functions.front().function.x.size() >= 2)
    io::writeFunctionSet(outputs.stage(fnFile), prefix + "_secondary_coordinate_functions", functions);
  else
    outputs.skip(fnFile);
  outputs.commit();

  int failed = 0, iterations = 0;
  double seconds = 0;
  for (const auto& s : result.steps) {
    failed += s.report.converged() ? 0 : 1;
    iterations += s.report.newtonIterations;
    seconds += s.seconds;
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const size_t n = result.steps.size();
  fmt::print(stderr, "{} steps, {} converged, {} failed; {:.1f} Newton iterations and {:.3f} s per step; total {:.1f} s\n", n,
             n - failed, failed, n ? double(iterations) / n : 0.0, n ? seconds / n : 0.0, total);
  spdlog::info("wrote {}, {}, {}, {}{}", kinFile, ligFile, conFile, statusFile,
               failed == 0 ? ", " + fnFile : (functions.front().function.x.size() >= 2 ? ", " + fnFile + " (converged steps only)" : ""));
  return failed == 0 ? 0 : 1;
}

}  // namespace

Command addPassiveFlexion(CLI::App& app) {
  auto args = std::make_shared<PassiveFlexionArgs>();
  Command c;
  c.app = app.add_subcommand("passive-flexion",
                             "Sweep knee flexion with the secondary knee coordinates in equilibrium; kinematics, "
                             "ligament and contact forces (.sto), secondary coordinates as splines of flexion (.xml)");
  auto* cmd = c.app;
  cmd->add_option("--model", args->model, "OpenSim model (.osim) with a 12-DoF knee (knee_r, pf_r or knee_l, pf_l)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--side", args->side, "The knee to sweep: left or right; default: the model's 12-DoF knee (required when it has two)");
  cmd->add_option("--out", args->out, "Output directory")->required();
  cmd->add_option("--prefix", args->prefix, "File name prefix; default: the model name");
  cmd->add_option("--start", args->start, "First knee flexion [deg]")->capture_default_str();
  cmd->add_option("--end", args->end, "Last knee flexion [deg]")->capture_default_str();
  cmd->add_option("--step", args->step, "Flexion step [deg]")->capture_default_str();
  cmd->add_option("--activation", args->activation, "Constant activation of every muscle")->capture_default_str();
  cmd->add_flag("--no-passive-muscle-force", args->noPassive, "Leave out the muscles' passive fibre force");
  cmd->add_option("--max-iterations", args->maxIterations, "Newton iterations per solve")->capture_default_str()
      ->check(positiveNumber());
  cmd->add_flag("--no-settle", args->noSettle, "Do not fall back to the damped settle when Newton fails");
  cmd->add_flag("--timing", args->timing, "Also write each step's wall time (a `seconds` column) in the status file; "
                                          "without it two runs give identical files");
  cmd->add_flag("--overwrite", args->overwrite, "Replace existing output files");
  c.run = [args] { return runPassiveFlexion(*args); };
  return c;
}

}  // namespace myoknee::cli
