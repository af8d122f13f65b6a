// myoknee comak: concurrent optimisation of muscle activity and secondary knee kinematics (COMAK),
// plain or EMG-assisted, with OpenSim JAM's COMAKTool settings files and output names.
#include "commands.h"
#include "joint_mechanics_outputs.h"

#include "myoknee/bounds.h"
#include "myoknee/error.h"
#include "myoknee/io/degrees_rule.h"
#include "myoknee/io/comak_settings.h"
#include "myoknee/io/joint_mechanics_settings.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/output_set.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/joint_mechanics.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/solve/comak.h"
#include "myoknee/solve/comak_tables.h"
#include "myoknee/solve/comak_tool_settings.h"
#include "myoknee/study/variant_solvers.h"
#include "myoknee/units.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>

namespace myoknee::cli {

namespace {

struct ComakArgs {
  std::string settings, model, coordinates, externalLoads, grf, reserves, out, prefix;
  std::string emg, map, muscleForce, jointMechanicsSettings;
  std::vector<std::string> primary, secondary;
  JointMechanicsOutputOptions outputs;  ///< --frame-pose, --vtp, --vtp-frame, --vtp-uncompressed
  std::string side;
  std::optional<double> start, end, step, lowpass, contactEnergyWeight, reserveWeight, udotTolerance, emgWeight;
  std::optional<double> c1, c2, shapeFactor;
  bool activationDynamics = false;
  std::optional<int> maxIterations;
  double delay = 0;
  bool noSettle = false, noLineSearch = false, passive = false, overwrite = false;
};

constexpr double kNotGiven = std::numeric_limits<double>::quiet_NaN();

/// The files, window and output names of the run (a settings file's, the flags over them), and the
/// variant the flags describe over the settings file's solver settings (study/variant_solvers.h).
struct Resolved {
  std::string model, coordinates, externalLoads, reserves, out, prefix;
  double start = kNotGiven, end = kNotGiven;  // any time (a trial may start before 0)
  study::VariantSpec variant;
  std::optional<solve::ComakToolRun> tool;
};

Resolved resolve(const ComakArgs& a) {
  Resolved r;
  study::VariantSpec& v = r.variant;
  v.name = "comak";
  v.solver = study::Solver::Comak;
  v.volumeWeighted = solve::ComakSettings{}.volumeWeighted;
  if (!a.settings.empty()) {
    const auto s = std::make_shared<const io::ComakToolSettings>(io::readComakSettings(a.settings));
    for (const auto& n : s->notes) spdlog::info("{}", n);
    // Files named in the settings are used unless a flag names another; the solver's settings,
    // frames, filter and reserves by the library's mapping (solve/comak_tool_settings.h).
    r.tool = solve::mapComakToolSettings(*s);
    r.model = s->modelPath;
    r.coordinates = s->coordinatesPath;
    r.externalLoads = s->externalLoadsPath;
    r.reserves = r.tool->reserves;
    r.out = s->resultsDirectoryPath;
    r.prefix = s->resultsPrefix;
    if (s->startTime >= 0) r.start = s->startTime;  // JAM's -1: the coordinates' own
    if (s->stopTime >= 0) r.end = s->stopTime;
    v.comakSettings = a.settings;
    v.comakTool = s;
    v.emgWeight = r.tool->solver.emgWeight;
    v.volumeWeighted = r.tool->solver.volumeWeighted;
    v.activationDynamics = r.tool->solver.activationDynamics.enabled;
    if (s->isEmgAssisted && a.emg.empty())
      throw InputError(inputMessage(a.settings, "is_emg_assisted", "--emg and --map with the EMG envelopes (the settings file names none)"));
  }
  const auto over = [](std::string& value, const std::string& flag) { if (!flag.empty()) value = flag; };
  over(r.model, a.model);
  over(r.coordinates, a.coordinates);
  over(r.externalLoads, a.externalLoads);
  over(r.reserves, a.reserves);
  over(r.out, a.out);
  over(r.prefix, a.prefix);
  if (r.prefix.empty()) r.prefix = "comak";
  if (a.start) r.start = *a.start;
  if (a.end) r.end = *a.end;
  // Each flag given is an attribute written on the variant, over the settings file's value.
  const auto written = [&](const char* attribute) { v.settings[attribute] = "flag"; };
  if (a.step) v.comakStep = *a.step, written("step");
  if (a.lowpass) v.lowpass = *a.lowpass, written("lowpass");
  if (!a.side.empty()) v.side = a.side;
  if (!a.primary.empty()) v.coordinates = a.primary, written("coordinates");
  if (!a.secondary.empty()) v.secondaryCoordinates = a.secondary, written("secondary_coordinates");
  if (!a.muscleForce.empty()) {
    if (a.muscleForce == "max-isometric") v.muscleForce = "max_isometric";
    else if (a.muscleForce == "rigid-tendon") v.muscleForce = "rigid_tendon";
    else throw InputError(fmt::format("--muscle-force '{}': expected max-isometric or rigid-tendon", a.muscleForce));
    written("muscle_force");
  }
  v.passiveMuscleForce = a.passive;
  v.contactEnergyWeight = a.contactEnergyWeight;
  v.reserveWeight = a.reserveWeight;
  v.udotTolerance = a.udotTolerance;
  if (a.maxIterations) v.maxIterations = *a.maxIterations;
  if (a.noSettle) v.settle = false;
  if (a.noLineSearch) v.lineSearch = false;
  if (!a.emg.empty()) v.emgWeight = a.emgWeight.value_or(1.0);
  if (a.emg.empty() != a.map.empty()) throw InputError("--emg and --map go together");
  v.electromechanicalDelay = a.delay;
  v.activationDynamics = v.activationDynamics || a.activationDynamics;
  if (!v.activationDynamics && (a.c1 || a.c2 || a.shapeFactor))
    throw InputError("--c1, --c2 and --shape-factor need --activation-dynamics (or use_activation_dynamics in --settings)");
  if (a.c1) v.c1 = *a.c1, written("c1");
  if (a.c2) v.c2 = *a.c2, written("c2");
  if (a.shapeFactor) v.shapeFactor = *a.shapeFactor, written("shape_factor");
  const auto& ad = r.tool ? r.tool->solver.activationDynamics : solve::ComakActivationDynamics{};
  const double c1 = a.c1 ? *a.c1 : ad.c1, c2 = a.c2 ? *a.c2 : ad.c2;
  if (v.activationDynamics && (!(c1 > -1 && c1 < 1) || !(c2 > -1 && c2 < 1)))
    throw InputError(fmt::format("--c1 {} / --c2 {}: the activation filter needs -1 < C1, C2 < 1", c1, c2));
  for (const auto& [value, what] : {std::pair{&r.model, "--model (or model_file in --settings)"},
                                    {&r.coordinates, "--coordinates (or coordinates_file in --settings)"},
                                    {&r.out, "--out (or results_directory in --settings)"}})
    if (value->empty()) throw InputError(fmt::format("no {}", what));
  for (const std::string* f : {&r.model, &r.coordinates, &r.externalLoads, &r.reserves})
    if (!f->empty() && !std::filesystem::exists(*f))
      throw InputError(inputMessage(*f, "", "file not found" + (a.settings.empty() ? std::string() : " (named in " + a.settings + "; a flag can name another)")));
  return r;
}

using io::makeTable;

/// The columns of `t` whose label starts with one of `names` followed by '.' (the component's outputs).
io::Table selectComponents(const io::Table& t, const std::vector<std::string>& names) {
  io::Table out = t;
  out.labels.clear();
  std::vector<Eigen::Index> keep;
  for (size_t c = 0; c < t.labels.size(); ++c)
    for (const auto& n : names)
      if (t.labels[c].rfind(n + ".", 0) == 0) {
        keep.push_back(static_cast<Eigen::Index>(c));
        out.labels.push_back(t.labels[c]);
        break;
      }
  out.data.resize(t.rows(), static_cast<Eigen::Index>(keep.size()));
  for (size_t k = 0; k < keep.size(); ++k) out.data.col(static_cast<Eigen::Index>(k)) = t.data.col(keep[k]);
  return out;
}

/// Each selected name must be a component of the model (`what`: contact pairs or ligaments).
void requireComponents(const io::ComponentSelection& sel, const std::vector<std::string>& model, const std::string& file,
                       const char* element, const char* what) {
  for (const auto& n : sel.names)
    if (std::find(model.begin(), model.end(), n) == model.end())
      throw InputError(inputMessage(file, element, fmt::format("the name of one of the model's {} (found '{}')", what, n)));
}

/// The muscles' excitations (activation dynamics on): the unknowns, before the filter and shape.
io::Table excitationTable(const model::Model& model, const solve::ComakResult& r) {
  std::vector<std::string> labels;
  for (model::MuscleId j : r.muscles) labels.push_back("/forceset/" + model.muscle(j).name);
  io::Table t = makeTable("COMAK Muscle Excitations", labels, r.time);
  t.data = r.excitation;
  t.comments = {"excitations u; the activations file holds a = shape(alpha*u - beta1*n(t-1) - beta2*n(t-2)) "
                "(Lloyd-Besier filter one step a frame, exponential shape)"};
  return t;
}

/// COMAK's _states.sto: /jointset/<joint>/<coordinate>/value and /speed (radians), then activations.
io::Table statesTable(const model::Model& model, const solve::ComakResult& r) {
  std::vector<std::string> labels;
  for (const auto& c : model.coordinates()) {
    labels.push_back("/jointset/" + c.joint + "/" + c.name + "/value");
    labels.push_back("/jointset/" + c.joint + "/" + c.name + "/speed");
  }
  for (model::MuscleId j : r.muscles) labels.push_back("/forceset/" + model.muscle(j).name + "/activation");
  io::Table t = makeTable("COMAK Model States", labels, r.time);
  const int nc = model.numCoordinates();
  for (int c = 0; c < nc; ++c) {
    t.data.col(2 * c) = r.q.col(c);
    t.data.col(2 * c + 1) = r.qdot.col(c);
  }
  for (size_t j = 0; j < r.muscles.size(); ++j) t.data.col(2 * nc + static_cast<Eigen::Index>(j)) = r.activation.col(static_cast<Eigen::Index>(j));
  return t;
}

int runComak(const ComakArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const Resolved r = resolve(a);
  namespace fs = std::filesystem;
  const fs::path dir(r.out);
  // JointMechanicsTool settings: which pairs and ligaments are written, the maps and their frame.
  std::optional<io::JointMechanicsToolSettings> jms;
  if (!a.jointMechanicsSettings.empty()) {
    jms = io::readJointMechanicsSettings(a.jointMechanicsSettings);
    for (const auto& n : jms->notes) spdlog::info("{}", n);
  }
  const bool writeContact = !jms || !jms->contacts.none(), writeLigaments = !jms || !jms->ligaments.none();
  const bool vtp = a.outputs.vtp || (jms && jms->writeVtpFiles);
  const std::string vtpFrame = !a.outputs.vtpFrame.empty() ? a.outputs.vtpFrame : jms ? jms->outputFrame : std::string("ground");
  std::vector<std::string> kinds{"convergence", "activations", "force", "values", "states"};
  if (writeContact) kinds.push_back("contact");
  if (writeLigaments) kinds.push_back("ligaments");
  std::vector<std::string> files;
  for (const auto& k : kinds) files.push_back((dir / (r.prefix + "_" + k + ".sto")).string());
  io::OutputSet outputs(a.overwrite);
  outputs.folder(r.out);
  for (const auto& f : files) outputs.add(f);

  // Model (with the reserves), trial (frames, OpenSim's filtering), EMG.
  model::ModelSpec spec = io::readOsim(r.model);
  if (!r.reserves.empty()) io::readActuatorForceSet(r.reserves, spec);
  const auto model = model::compile(spec);
  for (const auto& w : model->warnings()) spdlog::warn("{}", w);
  if (jms) {
    std::vector<std::string> pairs, ligaments;
    for (const auto& c : model->contacts()) pairs.push_back(c.parameters.name);
    for (const auto& l : model->ligaments()) ligaments.push_back(l.name);
    requireComponents(jms->contacts, pairs, a.jointMechanicsSettings, "contacts", "articular contact forces");
    requireComponents(jms->ligaments, ligaments, a.jointMechanicsSettings, "ligaments", "ligaments");
  }
  mechanics::JointMechanicsSettings js;
  JointMechanicsOutputs jmOutputs(*model, a.outputs, vtp, vtpFrame, a.outputs.vtpFrame.empty() && jms ? "output_position_frame" : "--vtp-frame",
                                  r.out, r.prefix, outputs, js);
  if (!jmOutputs.framePoseFile().empty()) files.push_back(jmOutputs.framePoseFile());
  const bool dynamics = r.variant.activationDynamics;
  if (dynamics) {
    files.push_back((dir / (r.prefix + "_excitations.sto")).string());
    outputs.add(files.back());
  }
  const io::Table q = io::readSto(r.coordinates);
  const auto loads = readExternalLoadSet(*model, r.externalLoads, a.grf);
  std::optional<io::Table> emg;
  if (!a.emg.empty()) emg = readMuscleExcitations(a.emg, a.map, *model);
  const double start = std::isnan(r.start) ? q.time.front() : r.start, end = std::isnan(r.end) ? q.time.back() : r.end;
  if (start > end) throw InputError(fmt::format("start time {} is after the end time {}", start, end));
  const study::ComakRunSettings settings = study::comakRunSettings(r.variant, r.tool ? &*r.tool : nullptr, start, end, nullptr);
  const size_t frames = settings.trial.times.empty() ? q.time.size() : settings.trial.times.size();
  requireRunMemory(static_cast<double>(frames), runBytesPerFrame(*model), "comak");
  spdlog::info("COMAK{} on {} over {:.3f}–{:.3f} s; muscle force {}{}", emg ? " (EMG-assisted)" : "", model->name(), start, end,
               settings.solver.muscleForce == solve::ComakMuscleForce::RigidTendon ? "rigid-tendon fL·fV·cos α" : "a·Fmax",
               dynamics ? fmt::format("; activation dynamics C1 {}, C2 {}, shape factor {}", settings.solver.activationDynamics.c1,
                                      settings.solver.activationDynamics.c2, settings.solver.activationDynamics.shapeFactor)
                        : std::string());

  // The variant the flags describe, run through the study's adapter (study/variant_solvers.h).
  study::SolverInputs in;
  in.model = model.get();
  in.coordinates = &q;
  in.loads = loads.get();
  in.excitations = emg ? &*emg : nullptr;
  in.start = start;
  in.end = end;
  in.comakTool = r.tool ? &*r.tool : nullptr;
  in.comakProgress = [](const solve::ComakFrameReport& f, int i, int n) {
    const auto log = f.converged() ? spdlog::level::info : spdlog::level::warn;
    spdlog::log(log, "frame {}/{} t = {:.3f} s: {} in {} iterations (ü error primary {:.3g}, secondary {:.3g}; |R| {:.3g} N, {:.3g} N·m)",
                i + 1, n, f.time, solve::toString(f.status), f.iterations, f.maxPrimaryUdotError, f.maxSecondaryUdotError,
                f.maxResidualForce, f.maxResidualMoment);
  };
  const study::SolverRun run = study::runComakVariant(in, r.variant);
  const solve::ComakResult& res = *run.comak;
  for (const auto& w : run.warnings) spdlog::warn("{}", w);

  // Outputs: COMAK's files, then the joint mechanics at the solution.
  jmOutputs.addMapFiles(static_cast<int>(res.time.size()));
  mechanics::JointMechanicsTables jm = mechanics::calcJointMechanics(*model, res.time, res.q, res.qdot, js, [&](int f, const model::Data& data) {
    jmOutputs.writeFrame(f, res.time[static_cast<size_t>(f)], data);
  });
  std::vector<io::Table> outs{solve::comakConvergenceTable(res), solve::comakActuatorTable(*model, res, false), solve::comakActuatorTable(*model, res, true), solve::comakValuesTable(*model, res),
                              statesTable(*model, res)};
  if (writeContact) outs.push_back(jms && !jms->contacts.all ? selectComponents(jm.contact, jms->contacts.names) : jm.contact);
  if (writeLigaments) outs.push_back(jms && !jms->ligaments.all ? selectComponents(jm.ligaments, jms->ligaments.names) : jm.ligaments);
  if (!js.framePoses.empty()) outs.push_back(jm.framePoses);
  if (dynamics) outs.push_back(excitationTable(*model, res));
  const std::string how = fmt::format("myoknee comak: model {}, coordinates {}, external loads {}, {}; {} of {} frames not converged",
                                      r.model, r.coordinates, r.externalLoads.empty() ? "none" : r.externalLoads,
                                      a.settings.empty() ? "settings from flags" : "settings " + a.settings, res.unconverged(),
                                      res.frames.size());
  for (size_t i = 0; i < files.size(); ++i) {
    outs[i].comments.insert(outs[i].comments.begin(), how);
    io::writeSto(outs[i], outputs.stage(files[i]));
  }
  jmOutputs.finish();
  outputs.commit();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (res.unconverged() > 0)
    spdlog::warn("{} of {} frames did not converge (listed above and in {})", res.unconverged(), res.frames.size(), files[0]);
  spdlog::info("wrote {} files in {} ({} frames, {} not converged) in {:.1f} s", files.size(), r.out, res.frames.size(), res.unconverged(), secs);
  return res.unconverged() == 0 ? 0 : 1;
}

}  // namespace

Command addComak(CLI::App& app) {
  auto a = std::make_shared<ComakArgs>();
  Command c;
  c.app = app.add_subcommand("comak", "Concurrent optimisation of muscle activity and secondary knee kinematics (COMAK), plain or EMG-assisted");
  auto* cmd = c.app;
  cmd->add_option("--settings", a->settings, "OpenSim JAM COMAKTool settings .xml (flags override its values)")->check(CLI::ExistingFile);
  cmd->add_option("--model", a->model, "OpenSim model (.osim) with a 12-DoF knee");
  cmd->add_option("--coordinates", a->coordinates, "Coordinates (.mot/.sto; degrees if the header says inDegrees=yes)");
  cmd->add_option("--external-loads", a->externalLoads, "ExternalLoads .xml");
  cmd->add_option("--grf", a->grf, "Data file of the external loads, replacing the .xml's <datafile>");
  cmd->add_option("--reserves", a->reserves, "ForceSet .xml of CoordinateActuators added to the model (COMAK's force_set_file)");
  cmd->add_option("--out", a->out, "Output directory (COMAK's results_directory)");
  cmd->add_option("--prefix", a->prefix, "File name prefix (results_prefix; default comak)");
  cmd->add_option("--start", a->start, "First time (s)");
  cmd->add_option("--end", a->end, "Last time (s)");
  cmd->add_option("--step", a->step, "Time step between frames (s); default: the rows of the coordinates (or time_step)");
  cmd->add_option("--lowpass", a->lowpass, "Low-pass cut-off of the coordinates (Hz; default 6, or lowpass_filter_frequency; negative: none)");
  cmd->add_option("--side", a->side, "The knee (left or right) whose names the defaults take; default: the model's 12-DoF knee");
  cmd->add_option("--primary", a->primary, "Primary coordinates (default hip_flex_<s> hip_add_<s> hip_rot_<s> knee_flex_<s> ankle_flex_<s>)");
  cmd->add_option("--secondary", a->secondary, "Secondary coordinates as name or name:max_change (default: the 11 of knee_<s> and pf_<s>)");
  cmd->add_option("--muscle-force", a->muscleForce, "max-isometric (a·Fmax, JAM) or rigid-tendon (a·Fmax·fL·fV·cos α; use_muscle_physiology)");
  cmd->add_flag("--passive", a->passive, "rigid-tendon: add the fibres' passive force");
  cmd->add_option("--contact-energy-weight", a->contactEnergyWeight, "γ, weight of the articular contact energy (default 0)");
  cmd->add_option("--reserve-weight", a->reserveWeight, "ω, weight of the reserve actuators' controls squared (default 1000)");
  cmd->add_option("--emg", a->emg, "EMG envelopes .sto (normalised, 0..1) for EMG-assisted COMAK")->check(CLI::ExistingFile);
  cmd->add_option("--map", a->map, "EMG channel → muscle map .csv (emg_channel,muscle)")->check(CLI::ExistingFile);
  cmd->add_option("--emg-weight", a->emgWeight, "β, weight of (a − e_EMG)² (default 1 with --emg)");
  cmd->add_option("--delay", a->delay, "Electromechanical delay applied to the EMG (s; default 0)")->check(nonNegativeNumber());
  cmd->add_flag("--activation-dynamics", a->activationDynamics,
                "Optimise excitations; activations follow by the Lloyd–Besier filter (one step a frame) and the exponential "
                "shape; also writes <prefix>_excitations.sto");
  cmd->add_option("--c1", a->c1, "Activation filter C1 (default -0.5; -1 < C1 < 1)");
  cmd->add_option("--c2", a->c2, "Activation filter C2 (default -0.5; -1 < C2 < 1)");
  cmd->add_option("--shape-factor", a->shapeFactor, "Exponential activation shape A (default -1; 0: linear)");
  cmd->add_option("--max-iterations", a->maxIterations, "Iterations per frame (default 25)");
  cmd->add_option("--udot-tolerance", a->udotTolerance, "Converged when every ü error is below this (rad/s² or m/s²; default 1)");
  addJointMechanicsOutputOptions(cmd, a->outputs, "at the solution");
  cmd->add_option("--joint-mechanics-settings", a->jointMechanicsSettings,
                  "OpenSim JAM JointMechanicsTool settings .xml: its contacts and ligaments select the tables' components, "
                  "write_vtp_files and output_position_frame the maps (flags override); settings that do not apply are listed")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--no-settle", a->noSettle, "Do not settle the secondary coordinates at the first frame");
  cmd->add_flag("--no-line-search", a->noLineSearch, "Full steps, as COMAK takes them (no globalisation)");
  cmd->add_flag("--overwrite", a->overwrite, "Replace existing output files");
  c.run = [a] { return runComak(*a); };
  return c;
}

}  // namespace myoknee::cli
