// myoknee emg-assisted: CEINMS's EMG-assisted (or hybrid) neural solution of a trial, on an
// OpenSim model and trial, or (--setup) CEINMS's execution from CEINMS users' own files.
#include "commands.h"

#include "myoknee/io/ceinms.h"
#include "myoknee/io/ceinms_calibration.h"
#include "myoknee/solve/ceinms_execution.h"

#include "myoknee/error.h"
#include "myoknee/io/emg_map.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/output_set.h"
#include "myoknee/io/table.h"
#include "myoknee/solve/emg_assisted.h"
#include "myoknee/study/variant_solvers.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>

namespace myoknee::cli {

namespace {

struct EmgAssistedArgs {
  std::string setup, model, coordinates, externalLoads, grf, emg, map, out, mode = "assisted";
  std::vector<std::string> track, secondary;
  std::string driver, calibratedSubject, muscleModel = "default";
  double alpha = 1, beta = 5, gamma = 10, delay = 0.015, lowpass = kDefaultLowpass;
  std::optional<double> start, end;
  bool overwrite = false, gammaGiven = false, noActivationDynamics = false;
};

/// The per-frame report (status 0 converged, 1 iteration limit, 2 line search failed, 3 QP failed),
/// with each unconverged frame logged.
io::Table statusTable(const std::vector<solve::EmgAssistedFrameRecord>& frames) {
  io::Table status;
  status.name = "EMG-assisted status";
  status.labels = {"status", "iterations", "objective", "torque_rms", "max_torque_error", "unbracketed_muscles"};
  status.data.resize(static_cast<Eigen::Index>(frames.size()), 6);
  for (size_t i = 0; i < frames.size(); ++i) {
    const auto& f = frames[i];
    status.time.push_back(f.time);
    status.data.row(static_cast<Eigen::Index>(i)) << static_cast<double>(f.report.status), f.report.iterations, f.report.objective,
        f.report.torqueRms, f.report.maxTorqueError, f.report.unbracketed;
    if (f.report.status != solve::SolveStatus::Converged)
      spdlog::warn("t = {:.4f} s: {} after {} iterations (objective {:.4g}, max torque error {:.3g})", f.time,
                   solve::toString(f.report.status), f.report.iterations, f.report.objective, f.report.maxTorqueError);
  }
  status.comments.push_back(std::string("status: ") + solve::solveStatusCodes() + "; torque errors in N·m");
  return status;
}

/// CEINMS's execution from its setup XML, writing what CEINMS writes, under its names.
int runCeinmsSetup(const EmgAssistedArgs& a) {
  namespace fs = std::filesystem;
  const auto t0 = std::chrono::steady_clock::now();
  const io::CeinmsExecutionSetup setup = io::readCeinmsExecutionSetup(a.setup);
  for (const auto& [file, element] : {std::pair{&setup.subjectFile, "subjectFile"}, {&setup.inputDataFile, "inputDataFile"},
                                      {&setup.executionFile, "executionFile"}, {&setup.excitationGeneratorFile, "excitationGeneratorFile"}})
    if (!fs::is_regular_file(*file))
      throw InputError(inputMessage(*file, "", fmt::format("file not found (<{}> in {})", element, a.setup)));
  const std::string dir = a.out.empty() ? setup.outputDirectory : a.out;
  const io::CeinmsExecution execution = io::readCeinmsExecution(setup.executionFile);
  const bool hybrid = execution.type == io::CeinmsExecution::Type::hybrid;
  // CEINMS's names (FiberLenghts.sto as CEINMS spells it, so that its users' scripts find it); Status.sto is ours.
  std::vector<std::string> names = {"Activations", "FiberLenghts", "NormFiberLengths", "FiberVelocities", "NormFiberVelocities",
                                    "PennationAngles", "MuscleForces", "Torques"};
  if (hybrid) names.insert(names.end(), {"AdjustedEmgs", "Status"});
  io::OutputSet outputs(a.overwrite);
  outputs.folder(dir);
  std::vector<std::string> files;
  for (const auto& n : names) files.push_back((fs::path(dir) / (n + ".sto")).string());
  for (const auto& f : files) outputs.add(f);
  const io::CeinmsSubject subject = io::readCeinmsSubject(setup.subjectFile);
  const io::CeinmsExcitationMap map = io::readCeinmsExcitationMap(setup.excitationGeneratorFile);
  const io::CeinmsInputData input = io::readCeinmsInputData(setup.inputDataFile);
  if (execution.hasAnnealing)
    spdlog::info("{}: the per-frame <simulatedAnnealing> settings are read but not used: each frame is solved by SQP to its "
                 "first-order point (docs/cli.md)", setup.executionFile);
  spdlog::info("CEINMS {} execution of {} ({} MTUs, {} DoFs, {} tendon, {})", hybrid ? "hybrid" : "open-loop", setup.inputDataFile,
               subject.mtus.size(), subject.dofs.size(),
               execution.tendon == io::CeinmsExecution::Tendon::stiff ? "stiff" : "equilibrium-elastic", execution.online ? "online" : "offline");
  const solve::CeinmsExecutionResult r =
      solve::runCeinmsExecution(subject, map, execution, input, fs::path(setup.inputDataFile).stem().string());
  for (const auto& w : r.run.warnings) spdlog::warn("{}", w);
  const int unconverged = r.run.unconverged();
  const std::string how = fmt::format("myoknee emg-assisted --setup {}: {} execution{}{}", a.setup, hybrid ? "hybrid" : "open-loop",
                                      hybrid ? fmt::format(" (alpha {} beta {} gamma {})", execution.alpha, execution.beta, execution.gamma) : "",
                                      hybrid ? fmt::format("; {} of {} frames not converged", unconverged, r.run.frames.size()) : "");
  std::vector<io::Table> tables = {r.run.activation, r.run.fibreLength, r.normFibreLength, r.run.fibreVelocity, r.normFibreVelocity,
                                   r.pennation, r.run.force, r.run.torque};
  if (hybrid) tables.insert(tables.end(), {r.run.excitation, statusTable(r.run.frames)});
  for (size_t i = 0; i < files.size(); ++i) {
    tables[i].comments.push_back(how);
    io::writeSto(tables[i], outputs.stage(files[i]));
  }
  outputs.commit();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("wrote {} files in {} ({} frames × {} MTUs{}) in {:.2f} s", files.size(), dir, r.run.torque.rows(), r.run.muscles.size(),
               hybrid ? fmt::format(", {} not converged", unconverged) : "", secs);
  return unconverged == 0 ? 0 : 1;
}

int runEmgAssisted(const EmgAssistedArgs& a) {
  namespace fs = std::filesystem;
  if (!a.setup.empty()) {
    if (!a.model.empty() || !a.coordinates.empty() || !a.emg.empty() || !a.map.empty() || !a.externalLoads.empty())
      throw InputError("--setup runs CEINMS's own files (subject, excitation generator, execution, inputData): it takes no "
                       "--model, --coordinates, --emg, --map or --external-loads");
    return runCeinmsSetup(a);
  }
  for (const auto& [value, flag] : {std::pair{&a.model, "--model"}, {&a.coordinates, "--coordinates"}, {&a.emg, "--emg"}, {&a.out, "--out"}})
    if (value->empty()) throw InputError(fmt::format("{} is required (or --setup with CEINMS's execution setup XML)", flag));
  const fs::path dir(a.out);
  const std::string names[] = {"excitations", "activations", "forces", "fiber_lengths", "moments", "status"};
  std::vector<std::string> files;
  for (const auto& n : names) files.push_back((dir / ("emg_assisted_" + n + ".sto")).string());
  // The folder is made only once everything has been computed (no output on bad input).
  io::OutputSet outputs(a.overwrite);
  outputs.folder(a.out);
  for (const auto& f : files) outputs.add(f);
  if (a.mode != "assisted" && a.mode != "hybrid") throw InputError(fmt::format("--mode '{}': expected assisted or hybrid", a.mode));
  if (a.mode == "hybrid" && a.gammaGiven)
    throw InputError("--gamma weighs the EMG tracking of assisted mode; hybrid mode fixes the EMG muscles and has no such term");
  const auto t0 = std::chrono::steady_clock::now();

  const auto model = model::compile(io::readOsim(a.model), model::CompileOptions::withoutContact());
  for (const auto& w : model->warnings()) spdlog::warn("{}", w);
  const io::Table q = io::readSto(a.coordinates);
  const auto loads = readExternalLoadSet(*model, a.externalLoads, a.grf);
  const io::Table excitations = readMuscleExcitations(a.emg, a.map, *model);

  // The variant the flags describe, run through the study's adapter (study/variant_solvers.h).
  if (a.secondary.empty() != a.driver.empty()) throw InputError("--secondary-coordinates and --secondary-driver go together");
  study::VariantSpec v;
  v.name = "emg-assisted";
  v.solver = study::Solver::EmgAssisted;
  v.mode = a.mode;
  v.alpha = a.alpha;
  v.beta = a.beta;
  v.gamma = a.gamma;
  v.coordinates = a.track;
  v.secondaryCoordinates = a.secondary;
  v.secondaryDriver = a.driver;
  if (a.muscleModel != "default" && a.muscleModel != "seed") throw InputError(fmt::format("--muscle-model {}: expected default or seed", a.muscleModel));
  v.muscleModel = a.muscleModel;
  v.activationDynamics = !a.noActivationDynamics;
  v.lowpass = a.lowpass;
  v.electromechanicalDelay = a.delay;
  io::CeinmsSubject calibrated;
  if (!a.calibratedSubject.empty()) {
    v.calibrated = true;
    calibrated = io::readCeinmsSubject(a.calibratedSubject);
  }
  study::SolverInputs in;
  in.model = model.get();
  in.coordinates = &q;
  in.loads = loads.get();
  in.excitations = &excitations;
  in.start = a.start.value_or(q.time.front());
  in.end = a.end.value_or(q.time.back());
  in.calibrated = v.calibrated ? &calibrated : nullptr;
  spdlog::info("EMG-assisted ({}) solution of {} over {}–{} s", a.mode, model->name(), in.start, in.end);
  const study::SolverRun run = study::runEmgAssistedVariant(in, v);
  const solve::EmgAssistedResult& r = *run.emgAssisted;
  for (const auto& w : r.warnings) spdlog::warn("{}", w);

  const io::Table status = statusTable(r.frames);
  const std::string how = fmt::format(
      "myoknee emg-assisted: mode {}, model {}, coordinates {}, EMG {}, map {}; alpha {} beta {} gamma {}, delay {} s, "
      "{}; tracked {}; {} of {} frames not converged",
      a.mode, a.model, a.coordinates, a.emg, a.map.empty() ? std::string("none (per-muscle columns)") : a.map, a.alpha, a.beta, a.gamma, a.delay, lowpassText(a.lowpass), fmt::join(r.coordinates, " "),
      r.unconverged(), r.frames.size());
  io::Table moments = r.torque;
  for (const auto& l : r.inverseDynamics.labels) moments.labels.push_back(l + "_id");
  moments.data.conservativeResize(Eigen::NoChange, 2 * r.torque.data.cols());
  moments.data.rightCols(r.torque.data.cols()) = r.inverseDynamics.data;
  io::Table outs[] = {r.excitation, r.activation, r.force, r.fibreLength, moments, status};
  for (size_t i = 0; i < files.size(); ++i) {
    outs[i].comments.push_back(how);
    if (i == 2) outs[i].comments.push_back("muscle forces in N (tendon force of the CEINMS elastic-tendon muscle); muscles that span no tracked coordinate are not listed");
    io::writeSto(outs[i], outputs.stage(files[i]));
  }
  outputs.commit();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("wrote {} files in {} ({} frames × {} muscles, {} not converged) in {:.2f} s", files.size(), a.out, r.frames.size(),
               r.muscles.size(), r.unconverged(), secs);
  return r.unconverged() == 0 ? 0 : 1;
}

}  // namespace

Command addEmgAssisted(CLI::App& app) {
  auto args = std::make_shared<EmgAssistedArgs>();
  Command c;
  c.app = app.add_subcommand("emg-assisted",
                             "CEINMS EMG-assisted (or hybrid) neural solution: min α·Σ(τ_ID − τ)² + β·Σe² + γ·Σ|e − e_EMG| per frame, "
                             "elastic-tendon muscles with activation dynamics");
  auto* cmd = c.app;
  cmd->add_option("--setup", args->setup,
                  "CEINMS execution setup (.xml: subjectFile, inputDataFile, executionFile, excitationGeneratorFile, "
                  "outputDirectory): run CEINMS's open-loop or hybrid execution from its own files")
      ->check(CLI::ExistingFile);
  cmd->add_option("--model", args->model, "OpenSim model (.osim)")->check(CLI::ExistingFile);
  cmd->add_option("--coordinates", args->coordinates, "Coordinates (.mot/.sto)")->check(CLI::ExistingFile);
  cmd->add_option("--external-loads", args->externalLoads, "ExternalLoads .xml")->check(CLI::ExistingFile);
  cmd->add_option("--grf", args->grf, "Data file of the external loads, replacing the .xml's <datafile>")->check(CLI::ExistingFile);
  cmd->add_option("--emg", args->emg, "Normalised EMG envelopes (.sto/.mot: time + one column per channel, or per muscle without --map; 0..1)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--map", args->map,
                  "Channel → muscle map (.csv, emg_channel,muscle); without it --emg holds per-muscle excitations (myoknee emg's output)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--coordinates-to-track", args->track, "Coordinates whose inverse-dynamics moments are tracked (default: all free)");
  cmd->add_option("--secondary-coordinates", args->secondary,
                  "Prescribed coordinates that move with --secondary-driver (e.g. the 11 secondary knee coordinates): their "
                  "motion, fitted as a cubic of the driver, is folded into its moment arms and moment");
  cmd->add_option("--secondary-driver", args->driver, "The tracked coordinate the secondary ones follow (e.g. knee_flex_r)");
  cmd->add_option("--calibrated-subject", args->calibratedSubject,
                  "Calibrated muscles: a CEINMS subject XML (myoknee calibrate's calibrated_subject.xml, or CEINMS's); by muscle name")
      ->check(CLI::ExistingFile);
  cmd->add_option("--mode", args->mode, "assisted (EMG muscles adjusted, others synthesised) or hybrid (EMG muscles fixed)")
      ->capture_default_str();
  cmd->add_option("--alpha", args->alpha, "Weight of Σ(τ_ID − τ)² [1/(N·m)²]")->capture_default_str()->check(nonNegativeNumber());
  cmd->add_option("--beta", args->beta, "Weight of Σe²")->capture_default_str()->check(nonNegativeNumber());
  cmd->add_option("--gamma", args->gamma, "Weight of Σ|e − e_EMG| (assisted mode)")->capture_default_str()->check(nonNegativeNumber());
  cmd->add_option("--delay", args->delay, "Electromechanical delay in s")->capture_default_str()->check(nonNegativeNumber());
  cmd->add_option("--muscle-model", args->muscleModel,
                  "default (CEINMS's: elastic tendon, passive force) or seed (rigid tendon, Millard FLV, no passive force)")
      ->capture_default_str();
  cmd->add_flag("--no-activation-dynamics", args->noActivationDynamics, "a = e (no activation filter and shape)");
  cmd->add_option("--lowpass", args->lowpass, "Low-pass cut-off of the coordinates in Hz (negative: none)")->capture_default_str();
  cmd->add_option("--start", args->start, "First time (s)");
  cmd->add_option("--end", args->end, "Last time (s)");
  cmd->add_option("--out", args->out,
                  "Output folder: emg_assisted_{excitations,activations,forces,fiber_lengths,moments,status}.sto; with --setup "
                  "(default: the setup's outputDirectory) CEINMS's files: Activations, FiberLenghts, NormFiberLengths, "
                  "FiberVelocities, NormFiberVelocities, PennationAngles, MuscleForces, Torques (+ AdjustedEmgs, Status).sto");
  cmd->add_flag("--overwrite", args->overwrite, "Replace existing output files");
  c.run = [args, cmd] {
    args->gammaGiven = cmd->count("--gamma") > 0;
    return runEmgAssisted(*args);
  };
  return c;
}

}  // namespace myoknee::cli
