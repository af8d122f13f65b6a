// myoknee so: static optimisation of a trial (OpenSim StaticOptimization semantics).
#include "commands.h"

#include "myoknee/error.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/output_set.h"
#include "myoknee/io/table.h"
#include "myoknee/solve/static_optimization.h"
#include "myoknee/study/variant_solvers.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>
#include <optional>

namespace myoknee::cli {

namespace {

struct SoArgs {
  std::string model, coordinates, externalLoads, grf, reserves, out, convention = "opensim33";
  double lowpass = kDefaultLowpass;
  std::optional<double> start, end;
  bool overwrite = false, volumeWeighted = false, coldStart = false;
};

/// "N" or "N·m": the unit of an actuator's force, by its coordinate; "" for another column.
std::string reserveUnit(const model::Model& model, const std::string& actuator) {
  for (const auto& act : model.actuators())
    if (act.name == actuator) return model.coordinate(act.coordinate).motionType == model::MotionType::Translational ? "N" : "N·m";
  return "";
}

int runSo(const SoArgs& a) {
  const std::string activationFile = a.out + "_StaticOptimization_activation.sto";
  const std::string forceFile = a.out + "_StaticOptimization_force.sto";
  const std::string statusFile = a.out + "_StaticOptimization_status.sto";
  io::OutputSet outputs(a.overwrite);
  for (const auto& f : {activationFile, forceFile, statusFile}) outputs.add(f);
  const auto t0 = std::chrono::steady_clock::now();

  auto spec = io::readOsim(a.model);
  if (!a.reserves.empty()) io::readActuatorForceSet(a.reserves, spec);
  const auto model = model::compile(spec, model::CompileOptions::withoutContact());
  for (const auto& w : model->warnings()) spdlog::warn("{}", w);
  // Issue 15.11: free secondary knee coordinates make static optimisation meaningless.
  if (const auto secondary = solve::freeSecondaryKneeCoordinates(*model); !secondary.empty())
    spdlog::warn("static optimisation with {} free secondary knee coordinates ({}) is not meaningful: the muscles alone must carry "
                 "their generalized forces, which ligaments and contact carry in the knee (expect reserves there and implausible "
                 "activations). Fold them onto flexion (emg-assisted --secondary-coordinates/--secondary-driver), lock or prescribe "
                 "them in the model, or use `myoknee comak`",
                 secondary.size(), fmt::format("{}", fmt::join(secondary, " ")));
  const io::Table q = io::readSto(a.coordinates);
  const auto loads = readExternalLoadSet(*model, a.externalLoads, a.grf);

  // The variant the flags describe, run through the study's adapter (study/variant_solvers.h).
  study::VariantSpec v;
  v.name = "so";
  v.solver = study::Solver::StaticOptimization;
  v.lowpass = a.lowpass;
  if (a.convention != "opensim33" && a.convention != "tendon")
    throw InputError(fmt::format("--convention '{}': expected opensim33 or tendon", a.convention));
  v.convention = a.convention;
  v.volumeWeighted = a.volumeWeighted;
  v.warmStart = !a.coldStart;
  study::SolverInputs in;
  in.model = model.get();
  in.coordinates = &q;
  in.loads = loads.get();
  in.start = a.start.value_or(q.time.front());
  in.end = a.end.value_or(q.time.back());
  spdlog::info("static optimisation of {} ({} muscles) over {}–{} s", model->name(), model->muscles().size(), in.start, in.end);
  const study::SolverRun run = study::runStaticOptimizationVariant(in, v);
  const solve::StaticOptimizationResult& r = *run.staticOptimization;

  // Per-frame solver report: status (solve/solve_status.h: 0 converged, 1 iteration limit, 3 QP
  // failed), iterations, KKT residual, the largest moment error and the largest reserve
  // (coordinate actuator) force.
  io::Table status;
  status.name = "Static Optimization status";
  status.labels = {"status", "iterations", "kkt_residual", "max_moment_error", "max_reserve"};
  status.data.resize(static_cast<Eigen::Index>(r.frames.size()), 5);
  int bad = 0;
  for (size_t i = 0; i < r.frames.size(); ++i) {
    const auto& f = r.frames[i];
    status.time.push_back(f.time);
    status.data.row(static_cast<Eigen::Index>(i)) << static_cast<double>(solve::solveStatus(f.status)), f.iterations, f.kktResidual,
        f.maxMomentError, f.maxReserve;
    if (f.status != solve::QPStatus::Optimal) {
      ++bad;
      spdlog::warn("t = {:.4f} s: {} ({}) after {} iterations (KKT residual {:.3g}, moment error {:.3g})", f.time,
                   solve::toString(solve::solveStatus(f.status)), solve::toString(f.status), f.iterations, f.kktResidual, f.maxMomentError);
    }
  }
  status.comments.push_back(std::string("status: ") + solve::solveStatusCodes() + " (QP failed: infeasible or Hessian not positive definite)");
  status.comments.push_back("max_reserve: largest |optimal_force x control| of the coordinate actuators (N m or N)");
  double worstReserve = 0;
  std::string worstReserveName;
  for (const auto& f : r.frames)
    if (f.maxReserveColumn >= 0 && f.maxReserve > worstReserve)
      worstReserve = f.maxReserve, worstReserveName = r.force.labels[static_cast<size_t>(f.maxReserveColumn)];
  if (!worstReserveName.empty()) {
    const std::string unit = reserveUnit(*model, worstReserveName);
    spdlog::info("largest reserve force {:.3g} {} ({})", worstReserve, unit, worstReserveName);
  }
  io::Table activation = r.activation, force = r.force;
  const std::string how = fmt::format("myoknee so: model {}, coordinates {}, {}, muscle force convention {}, objective {}; {} of {} frames not optimal",
                                      a.model, a.coordinates, lowpassText(a.lowpass), a.convention,
                                      a.volumeWeighted ? "sum (Fmax l0 / mean) a^2 + sum c^2" : "sum a^2 + sum c^2", bad, r.frames.size());
  activation.comments.push_back(how);
  force.comments.push_back(how);
  status.comments.push_back(how);
  io::writeSto(activation, outputs.stage(activationFile));
  io::writeSto(force, outputs.stage(forceFile));
  io::writeSto(status, outputs.stage(statusFile));
  outputs.commit();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("wrote {}, {} and {} ({} frames, {} not optimal) in {:.2f} s", activationFile, forceFile, statusFile,
               r.frames.size(), bad, secs);
  return bad == 0 ? 0 : 1;
}

}  // namespace

Command addStaticOptimization(CLI::App& app) {
  auto args = std::make_shared<SoArgs>();
  Command c;
  c.app = app.add_subcommand("so", "Static optimisation of a trial (min Σa² + Σc² subject to the inverse-dynamics moments)");
  auto* cmd = c.app;
  cmd->add_option("--model", args->model, "OpenSim model (.osim)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--coordinates", args->coordinates, "Coordinates (.mot/.sto)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--external-loads", args->externalLoads, "ExternalLoads .xml")->check(CLI::ExistingFile);
  cmd->add_option("--grf", args->grf, "Data file of the external loads, replacing the .xml's <datafile>")->check(CLI::ExistingFile);
  cmd->add_option("--reserves", args->reserves, "Reserve actuators (ForceSet .xml of CoordinateActuators) added to the model")
      ->check(CLI::ExistingFile);
  cmd->add_option("--lowpass", args->lowpass, "Low-pass cut-off of the coordinates in Hz (negative: none)")->capture_default_str();
  cmd->add_option("--start", args->start, "First time (s)");
  cmd->add_option("--end", args->end, "Last time (s)");
  cmd->add_option("--convention", args->convention,
                  "Muscle force per activation: opensim33 (fibre force a·Fmax·fL·fV, as OpenSim 3.3) or tendon (·cos α)")
      ->capture_default_str();
  cmd->add_flag("--volume-weighted", args->volumeWeighted,
                "Weight each a² by the muscle's volume Fmax·l0 over the mean volume (the seed paper's Σ V·a²)");
  cmd->add_flag("--cold-start", args->coldStart, "Start every frame's QP from scratch (default: from the previous frame's active set)");
  cmd->add_option("--out", args->out, "Output prefix: <prefix>_StaticOptimization_{activation,force,status}.sto")->required();
  cmd->add_flag("--overwrite", args->overwrite, "Replace existing output files");
  c.run = [args] { return runSo(*args); };
  return c;
}

}  // namespace myoknee::cli
