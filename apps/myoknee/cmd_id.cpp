// myoknee id: inverse dynamics of a trial, as OpenSim's InverseDynamicsTool.
#include "commands.h"

#include "myoknee/error.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/inverse_dynamics_trial.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>
#include <optional>

namespace myoknee::cli {

namespace {

struct IdArgs {
  std::string model, coordinates, externalLoads, grf, out;
  double lowpass = kDefaultLowpass;
  std::optional<double> start, end;
  std::vector<std::string> exclude;
  bool overwrite = false;
};

int runId(const IdArgs& a) {
  checkOutputPath(a.out, a.overwrite);
  const auto t0 = std::chrono::steady_clock::now();
  const auto spec = io::readOsim(a.model);
  for (const auto& w : spec.warnings) spdlog::debug("{}", w);
  const io::Table q = io::readSto(a.coordinates);

  mechanics::TrialSettings s;
  s.lowpassCutoff = a.lowpass;
  s.startTime = a.start.value_or(q.time.front());
  s.endTime = a.end.value_or(q.time.back());
  if (s.startTime > s.endTime)
    throw InputError(fmt::format("--start {} is after --end {}", s.startTime, s.endTime));
  bool excludeMuscles = false, excludeLoads = false;
  for (const auto& e : a.exclude) {
    if (e == "Muscles" || e == "muscles") excludeMuscles = true;
    else if (e == "Ligaments" || e == "Blankevoort1991Ligament") s.forces.ligaments = false;
    else if (e == "Springs" || e == "SpringGeneralizedForce") s.forces.springs = false;
    else if (e == "Contacts" || e == "Smith2018ArticularContactForce") s.forces.contacts = false;
    else if (e == "Actuators" || e == "actuators") {
      // Actuators carry no control in inverse dynamics.
    } else if (e == "All") {
      excludeMuscles = excludeLoads = true;
      s.forces.ligaments = s.forces.springs = s.forces.contacts = false;
    } else {
      throw InputError(fmt::format("--exclude '{}': expected Muscles, Ligaments, Springs, Actuators, Contacts or All", e));
    }
  }
  // Articular contact needs the contact meshes; a missing one stops the run unless contact is excluded.
  const bool withContact = s.forces.contacts && !spec.contacts.empty();
  std::unique_ptr<const model::Model> model;
  try {
    model = model::compile(spec, withContact ? model::CompileOptions{} : model::CompileOptions::withoutContact());
  } catch (const InputError& e) {
    if (!withContact) throw;
    throw InputError(std::string(e.what()) + " (inverse dynamics includes articular contact; --exclude Contacts runs without it)");
  }
  for (const auto& w : model->warnings()) spdlog::warn("{}", w);
  if (!excludeMuscles && !spec.muscles.empty())
    spdlog::warn("muscle forces are not part of inverse dynamics yet: the result equals OpenSim's with forces_to_exclude = Muscles");

  const auto loads = excludeLoads ? nullptr : readExternalLoadSet(*model, a.externalLoads, a.grf);

  spdlog::info("inverse dynamics of {} ({} coordinates) from {} over {}–{} s, {}", model->name(),
               model->numCoordinates(), a.coordinates, s.startTime, s.endTime, lowpassText(a.lowpass));
  io::Table out = mechanics::runInverseDynamicsTrial(*model, q, loads.get(), s);
  out.comments.push_back(fmt::format("myoknee id: model {}, coordinates {}, external loads {}, {}",
                                     a.model, a.coordinates, a.externalLoads.empty() ? "none" : a.externalLoads, lowpassText(a.lowpass)));
  out.comments.push_back(fmt::format("forces: gravity, external loads{}{}{}; not included: muscles",
                                     s.forces.springs ? ", SpringGeneralizedForce" : "",
                                     s.forces.ligaments ? ", Blankevoort1991Ligament (paths with their wraps)" : "",
                                     withContact ? ", Smith2018ArticularContactForce" : ""));
  io::writeSto(out, a.out);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("wrote {} ({} frames × {} generalized forces) in {:.2f} s", a.out, out.rows(), out.labels.size(), secs);
  return 0;
}

}  // namespace

Command addInverseDynamics(CLI::App& app) {
  auto args = std::make_shared<IdArgs>();
  Command c;
  c.app = app.add_subcommand("id", "Inverse dynamics of a trial (OpenSim InverseDynamicsTool): generalized forces .sto");
  auto* cmd = c.app;
  cmd->add_option("--model", args->model, "OpenSim model (.osim)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--coordinates", args->coordinates, "Coordinates (.mot/.sto; degrees if the header says inDegrees=yes)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--external-loads", args->externalLoads, "ExternalLoads .xml (OpenSim 3 or 4 format)")->check(CLI::ExistingFile);
  cmd->add_option("--grf", args->grf, "Data file of the external loads, replacing the .xml's <datafile>")->check(CLI::ExistingFile);
  cmd->add_option("--lowpass", args->lowpass, "Low-pass cut-off of the coordinates in Hz (OpenSim's filter); negative: none")
      ->capture_default_str();
  cmd->add_option("--start", args->start, "First time (s); default: start of the coordinates");
  cmd->add_option("--end", args->end, "Last time (s); default: end of the coordinates");
  cmd->add_option("--exclude", args->exclude, "Forces to exclude: Muscles, Ligaments, Springs, Actuators, Contacts, All");
  cmd->add_option("--out", args->out, "Output generalized forces (.sto)")->required();
  cmd->add_flag("--overwrite", args->overwrite, "Replace an existing output file");
  c.run = [args] { return runId(*args); };
  return c;
}

}  // namespace myoknee::cli
