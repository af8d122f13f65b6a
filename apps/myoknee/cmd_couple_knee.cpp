// myoknee couple-knee: the 1-DoF knee of a model with a 12-DoF one. Every secondary knee
// coordinate becomes a function of knee flexion (the FunctionSet `passive-flexion` writes) inside
// the knee's and the patella's CustomJoint; ligaments and contact across the knee are removed and
// the muscles that end on the patella continue along the patellar tendon to the tibia
// (mechanics/knee_coupling.h). Writes the .osim (and, with --reserves, the reserve actuators
// without those on removed coordinates) together or not at all.
#include "commands.h"

#include "myoknee/error.h"
#include "myoknee/io/function_set.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/osim_knee_coupling.h"
#include "myoknee/io/output_set.h"
#include "myoknee/mechanics/knee_coupling.h"
#include "myoknee/model/model.h"
#include "myoknee/units.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>
#include <stdexcept>

namespace myoknee::cli {

namespace {

struct CoupleKneeArgs {
  std::string model, functions, out, flexion, patellaJoint, patellaCoordinate, reserves, reservesOut;
  std::vector<std::string> lock;
  bool overwrite = false, noPatellarTendon = false;
};

/// The counts of the removed forces by kind, e.g. "149 ligaments, 2 contacts, 11 springs".
std::string removedSummary(const model::ModelSpec& spec, const io::OsimKneeCoupling& k) {
  int ligaments = 0, contacts = 0, springs = 0, actuators = 0;
  const auto named = [&](const auto& v, const std::string& n) {
    for (const auto& x : v)
      if (x.name == n) return true;
    return false;
  };
  for (const std::string& f : k.removedForces) {
    ligaments += named(spec.ligaments, f);
    contacts += named(spec.contacts, f);
    springs += named(spec.springs, f);
    actuators += named(spec.actuators, f);
  }
  return fmt::format("{} ligaments, {} articular contacts, {} springs, {} actuators; {} contact meshes", ligaments, contacts, springs,
                     actuators, k.removedContactMeshes.size());
}

/// The flexion range the functions were fitted over (their knots), in degrees.
std::pair<double, double> functionRange(const std::vector<io::NamedFunction>& functions) {
  double lo = 1e300, hi = -1e300;
  for (const auto& f : functions)
    if (!f.function.x.empty()) lo = std::min(lo, f.function.x.front()), hi = std::max(hi, f.function.x.back());
  return {lo * kRadToDeg, hi * kRadToDeg};
}

int runCoupleKnee(const CoupleKneeArgs& a) {
  if (a.reserves.empty() != a.reservesOut.empty())
    throw InputError(a.reserves.empty() ? "--reserves-out: writes the reserves of --reserves, which was not given"
                                        : "--reserves: needs --reserves-out (the file to write them to)");
  const auto same = [](const std::string& x, const std::string& y) {
    return !x.empty() && !y.empty() && std::filesystem::weakly_canonical(x) == std::filesystem::weakly_canonical(y);
  };
  if (same(a.out, a.model)) throw InputError(inputMessage(a.out, "--out", "a file other than --model"));
  for (const auto& [input, flag] : {std::pair{&a.model, "--model"}, {&a.functions, "--functions"}, {&a.reserves, "--reserves"}, {&a.out, "--out"}})
    if (same(a.reservesOut, *input)) throw InputError(inputMessage(a.reservesOut, "--reserves-out", std::string("a file other than ") + flag));
  io::OutputSet outputs(a.overwrite);
  outputs.add(a.out);
  if (!a.reservesOut.empty()) outputs.add(a.reservesOut);

  // Read and plan.
  const model::ModelSpec spec = io::readOsim(a.model);
  for (const auto& w : spec.warnings) spdlog::debug("{}", w);
  const std::vector<io::NamedFunction> functions = io::readFunctionSet(a.functions);
  mechanics::KneeCouplingOptions o;
  o.flexion = a.flexion;
  o.patellaJoint = a.patellaJoint;
  o.patellaCoordinate = a.patellaCoordinate;
  o.patellarTendon = !a.noPatellarTendon;
  o.lock = a.lock;
  const io::OsimKneeCoupling k = mechanics::planKneeCoupling(spec, functions, a.functions, o);

  // Write, then read the written model back as every other subcommand will.
  const auto [lo, hi] = functionRange(functions);
  const std::string note = fmt::format("myoknee couple-knee: model {}, functions {}: the {} secondary coordinates of {}{} made functions of {} "
                                       "(fitted over {:.1f}..{:.1f} deg)",
                                       a.model, a.functions, k.removedCoordinates.size(), k.kneeJoint,
                                       k.patellaJoint.empty() ? "" : " and " + k.patellaJoint, k.flexion, lo, hi);
  const std::string staged = outputs.stage(a.out);
  io::writeCoupledKneeOsim(a.model, k, note, staged);
  try {
    const auto back = model::compile(io::readOsim(staged), model::CompileOptions::withoutContact());
    for (const auto& w : back->warnings()) spdlog::warn("{}", w);
  } catch (const InputError& e) {
    throw std::runtime_error(std::string("the written model does not read back: ") + e.what());
  }
  std::vector<std::string> reservesRemoved;
  if (!a.reserves.empty())
    reservesRemoved = io::writeForceSetWithoutCoordinates(a.reserves, k.removedCoordinates, note, outputs.stage(a.reservesOut));
  outputs.commit();

  // Say what the model now is.
  fmt::print("knee {}: 1 coordinate ({}); removed {}\n", k.kneeJoint, k.flexion, fmt::join(k.removedCoordinates, " "));
  if (k.coupler)
    fmt::print("patella {}: 1 coordinate ({} = {}, CoordinateCouplerConstraint {})\n", k.patellaJoint, k.coupler->dependentCoordinate,
               k.flexion, k.coupler->name);
  fmt::print("{} transform axes made functions of flexion (fitted over {:.1f}..{:.1f} deg; extrapolated linearly beyond)\n", k.axes.size(),
             lo, hi);
  fmt::print("removed: {}\n", removedSummary(spec, k));
  if (!k.lockedCoordinates.empty()) fmt::print("locked at their default values: {}\n", fmt::join(k.lockedCoordinates, " "));
  for (const auto& x : k.extensions) {
    double lts = 0;
    for (const auto& m : spec.muscles)
      if (m.name == x.muscle) lts = m.parameters.tendonSlackLength;
    fmt::print("muscle {}: continued along the patellar tendon to the tibia; tendon slack length {:.4f} -> {:.4f} m\n", x.muscle, lts,
               x.tendonSlackLength);
  }
  if (!a.reserves.empty())
    fmt::print("reserves {}: {} actuators on removed coordinates left out ({})\n", a.reservesOut, reservesRemoved.size(),
               fmt::join(reservesRemoved, " "));
  spdlog::info("wrote {}{}", a.out, a.reservesOut.empty() ? "" : ", " + a.reservesOut);
  return 0;
}

}  // namespace

Command addCoupleKnee(CLI::App& app) {
  auto args = std::make_shared<CoupleKneeArgs>();
  Command c;
  c.app = app.add_subcommand("couple-knee",
                             "Make a 12-DoF knee 1-DoF: its secondary coordinates as functions of flexion (passive-flexion's "
                             "FunctionSet) in the knee's and patella's joints; writes the .osim");
  auto* cmd = c.app;
  cmd->add_option("--model", args->model, "OpenSim 4 model (.osim) with a knee with secondary coordinates")->required()->check(CLI::ExistingFile);
  cmd->add_option("--functions", args->functions, "FunctionSet (.xml): one function of flexion per secondary coordinate "
                                                  "(passive-flexion's <prefix>_secondary_coordinate_functions.xml)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "The 1-DoF model (.osim) to write")->required();
  cmd->add_option("--flexion", args->flexion, "The knee flexion coordinate; default: the first coordinate of the model's knee joint "
                                              "with secondary coordinates");
  cmd->add_option("--patella-joint", args->patellaJoint, "The patellofemoral joint, or 'none'; default: the joint named *pf* or "
                                                         "*patell* on the knee's parent body");
  cmd->add_option("--patella-coordinate", args->patellaCoordinate, "Name of the patella joint's coordinate (= flexion); default <flexion>_beta");
  cmd->add_flag("--no-patellar-tendon", args->noPatellarTendon,
                "Leave the muscles that end on the patella as they are (their pull then does not reach the tibia)");
  cmd->add_option("--lock", args->lock, "Other coordinates to lock at their default value (e.g. DM's left patella pf_l_r3 pf_l_tx "
                                        "pf_l_ty, which only the L_Patella marker moves and nothing holds in static optimisation)");
  cmd->add_option("--reserves", args->reserves, "Reserve actuators (ForceSet .xml) to write without those on removed coordinates")
      ->check(CLI::ExistingFile);
  cmd->add_option("--reserves-out", args->reservesOut, "Where to write them");
  cmd->add_flag("--overwrite", args->overwrite, "Replace existing output files");
  c.run = [args] { return runCoupleKnee(*args); };
  return c;
}

}  // namespace myoknee::cli
