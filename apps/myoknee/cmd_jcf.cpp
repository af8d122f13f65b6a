// myoknee jcf: joint reaction loads (OpenSim JointReaction semantics) and the knee contact force,
// total, medial and lateral (Winby et al. 2009), from muscle and actuator forces.
#include "commands.h"

#include "myoknee/error.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/output_set.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/joint_reaction.h"
#include "myoknee/mechanics/knee_compartments.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <filesystem>
#include <memory>
#include <optional>

namespace myoknee::cli {

namespace {

struct JcfArgs {
  std::string model, coordinates, forces, externalLoads, grf, out, inFrame = "child";
  std::vector<std::string> joints;
  double lowpass = kDefaultLowpass, medialDistance = mechanics::KneeCompartmentGeometry{}.medialDistance,
         lateralDistance = mechanics::KneeCompartmentGeometry{}.lateralDistance;
  double start = -std::numeric_limits<double>::infinity(), end = std::numeric_limits<double>::infinity();
  std::optional<double> bodyWeight;
  bool bodyWeightFromModel = false, overwrite = false;
};


std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

int runJcf(const JcfArgs& a) {
  namespace fs = std::filesystem;
  const std::string loadsFile = (fs::path(a.out) / "JointReaction_ReactionLoads.sto").string();
  const std::string contactFile = (fs::path(a.out) / "knee_contact_forces.sto").string();
  // The folder may be new; it is created once the results are ready.
  io::OutputSet outputs(a.overwrite);
  outputs.folder(a.out);
  for (const auto& f : {loadsFile, contactFile}) outputs.add(f);
  if (a.bodyWeight && a.bodyWeightFromModel)
    throw InputError("give --body-weight N or --body-weight-from-model (the default), not both");
  if (a.bodyWeight && !(*a.bodyWeight > 0)) throw InputError(fmt::format("--body-weight {}: expected a positive force in N", *a.bodyWeight));
  if (!(a.medialDistance > 0) || !(a.lateralDistance > 0))
    throw InputError("--medial-distance and --lateral-distance: expected positive distances in m");
  const auto t0 = std::chrono::steady_clock::now();

  const auto model = model::compile(io::readOsim(a.model), model::CompileOptions::withoutContact());
  for (const auto& w : model->warnings()) spdlog::warn("{}", w);
  const io::Table q = io::readSto(a.coordinates);
  io::Table forces = io::readSto(a.forces);
  // Forces beyond any muscle's or actuator's (1.7e308 overflowed the reaction sums, and the error
  // then named the output): refused here, naming the input's cell.
  constexpr double kMaxForce = 1e9;
  for (Eigen::Index r = 0; r < forces.data.rows(); ++r)
    for (Eigen::Index c = 0; c < forces.data.cols(); ++c)
      if (std::abs(forces.data(r, c)) > kMaxForce)
        throw InputError(inputMessage(a.forces, fmt::format("time {} s, column '{}'", forces.time[static_cast<size_t>(r)], forces.labels[static_cast<size_t>(c)]),
                                      fmt::format("{:g}: expected a muscle or actuator force (at most {:g} N or N·m in magnitude)", forces.data(r, c), kMaxForce)));
  if (!(a.start < a.end)) throw InputError(fmt::format("--start {} --end {}: expected start < end", a.start, a.end));
  if (std::isfinite(a.start) || std::isfinite(a.end)) forces = rowsBetween(forces, a.start, a.end);
  const auto loads = readExternalLoadSet(*model, a.externalLoads, a.grf);
  const double bodyWeight = a.bodyWeight.value_or(model->totalMass() * model->gravity().norm());

  mechanics::JointReactionTrialSettings s;
  s.trial.lowpassCutoff = a.lowpass;
  s.joints = a.joints;
  s.frame = mechanics::parseReactionFrame(a.inFrame);
  s.missingMusclesAreZero = true;
  const auto r = mechanics::runJointReactionTrial(*model, q, loads.get(), forces, s);
  if (!r.actuatorsNotGiven.empty())
    spdlog::warn("{} actuators have no column in {}: taken as 0 ({})", r.actuatorsNotGiven.size(), a.forces, joinNames(r.actuatorsNotGiven));
  if (!r.musclesNotGiven.empty())
    spdlog::warn("{} muscles have no column in {} (not solved?): taken as 0 N ({})", r.musclesNotGiven.size(), a.forces,
                 joinNames(r.musclesNotGiven));

  // The knees, always in the child (tibia) frame.
  mechanics::JointReactionTrialSettings ks = s;
  ks.frame = mechanics::ReactionFrame::Child;
  ks.joints.clear();
  for (const auto& j : model->spec().joints) {
    std::string lower = j.name;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    const bool asked = a.joints.empty() || std::find(a.joints.begin(), a.joints.end(), j.name) != a.joints.end();
    if (lower.find("knee") != std::string::npos && asked) ks.joints.push_back(j.name);
  }
  // --joints without a knee: no contact file.
  const bool writeContact = !ks.joints.empty();
  if (!writeContact && a.joints.empty())
    throw InputError(inputMessage(a.model, "", "a joint whose name holds 'knee' for the contact forces"));
  const bool sameRun = s.frame == mechanics::ReactionFrame::Child && s.joints.empty();
  mechanics::JointReactionTrialResult kneeRun;
  if (!sameRun && writeContact) kneeRun = mechanics::runJointReactionTrial(*model, q, loads.get(), forces, ks);
  mechanics::JointReactionTrialResult kneesOnly = sameRun ? r : kneeRun;
  if (sameRun) {  // keep only the knee joints' columns
    mechanics::JointReactionTrialResult k;
    k.loads.time = r.loads.time;
    std::vector<Eigen::Index> cols;
    for (size_t j = 0; j < r.joints.size(); ++j)
      if (std::find(ks.joints.begin(), ks.joints.end(), r.joints[j].name) != ks.joints.end()) {
        k.joints.push_back(r.joints[j]);
        for (int c = 0; c < 9; ++c) cols.push_back(static_cast<Eigen::Index>(9 * j + c));
      }
    k.loads.data.resize(r.loads.rows(), static_cast<Eigen::Index>(cols.size()));
    for (size_t c = 0; c < cols.size(); ++c) k.loads.data.col(static_cast<Eigen::Index>(c)) = r.loads.data.col(cols[c]);
    kneesOnly = k;
  }
  mechanics::KneeCompartmentGeometry g;
  g.medialDistance = a.medialDistance;
  g.lateralDistance = a.lateralDistance;
  io::Table contact;
  if (writeContact) contact = mechanics::kneeContactTable(*model, kneesOnly, g, bodyWeight);

  // The largest unexplained generalized force, its coordinate and time.
  const auto worstAt = std::max_element(r.maxResidual.begin(), r.maxResidual.end()) - r.maxResidual.begin();
  const double worst = r.maxResidual[static_cast<size_t>(worstAt)];
  const int worstCoordinate = r.maxResidualCoordinate[static_cast<size_t>(worstAt)];
  std::string worstText = fmt::format("{:.4g}", worst);
  if (worstCoordinate >= 0) {
    const auto& c = model->coordinates()[static_cast<size_t>(worstCoordinate)];
    worstText = fmt::format("{:.4g} {} on {} at {:.4f} s", worst, c.motionType == model::MotionType::Translational ? "N" : "N·m", c.name,
                            r.loads.time[static_cast<size_t>(worstAt)]);
  }
  const std::string bodyWeightText =
      fmt::format("body weight {:.2f} N ({})", bodyWeight,
                  a.bodyWeight ? std::string("--body-weight") : fmt::format("model mass {:.2f} kg × |g| {:.4g} m/s², the default", model->totalMass(), model->gravity().norm()));
  io::Table reaction = r.loads;
  reaction.comments = {"This file contains the reaction forces and moments",
                       "applied to the specified body of a joint pair and expressed  in the specified reference frame.",
                       "Units are S.I. units (seconds, meters, Newtons, ...)",
                       fmt::format("myoknee jcf: model {}, coordinates {} ({}), forces {}; on child, in {}; kinematic "
                                   "accelerations, largest unexplained generalized force {}; {}",
                                   a.model, a.coordinates, lowpassText(a.lowpass), a.forces, a.inFrame, worstText, bodyWeightText)};
  contact.comments = {
      "Tibiofemoral contact force on the tibia, in the tibia frame, compressive positive; N, and body weights (_BW).",
      "F_total = |joint reaction force|; F_compressive = -fy; F_medial, F_lateral: moment balance in the frontal plane about two",
      "contact points on the tibia's mediolateral axis through the knee centre (Winby et al. 2009, J Biomech 42:2294):",
      "F_m + F_l = F_compressive, z_m F_m + z_l F_l = mx. A negative compartment force (lift-off) is written as computed, not clipped.",
      fmt::format("method=Winby2009 medial_distance={} m lateral_distance={} m body_weight={} N ({})", a.medialDistance,
                  a.lateralDistance, bodyWeight, a.bodyWeight ? "--body-weight" : "model mass x |g|, the default"),
      fmt::format("myoknee jcf: model {}, coordinates {} ({}), forces {}", a.model, a.coordinates, lowpassText(a.lowpass), a.forces)};
  io::writeSto(reaction, outputs.stage(loadsFile));
  if (writeContact) io::writeSto(contact, outputs.stage(contactFile));
  else outputs.skip(contactFile);
  outputs.commit();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("wrote {}{} ({} frames, {} joints) in {:.2f} s; largest unexplained generalized force {}; {}", loadsFile,
               writeContact ? " and " + contactFile : std::string(" (no knee among --joints: no contact forces)"), r.loads.rows(),
               r.joints.size(), secs, worstText, bodyWeightText);
  return 0;
}

}  // namespace

Command addJointContactForce(CLI::App& app) {
  auto args = std::make_shared<JcfArgs>();
  Command c;
  c.app = app.add_subcommand("jcf", "Joint reaction loads (OpenSim JointReaction) and knee contact forces, total, medial, lateral");
  auto* cmd = c.app;
  cmd->add_option("--model", args->model, "OpenSim model (.osim)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--coordinates", args->coordinates, "Coordinates (.mot/.sto)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--forces", args->forces, "Muscle and actuator forces with OpenSim column names (e.g. a StaticOptimization force file)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--external-loads", args->externalLoads, "ExternalLoads .xml")->check(CLI::ExistingFile);
  cmd->add_option("--grf", args->grf, "Data file of the external loads, replacing the .xml's <datafile>")->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "Output folder: JointReaction_ReactionLoads.sto, knee_contact_forces.sto")->required();
  cmd->add_option("--joints", args->joints, "Joints to report (default: all)");
  cmd->add_option("--in-frame", args->inFrame, "Frame of the reported loads: child, parent or ground")->capture_default_str();
  cmd->add_option("--lowpass", args->lowpass, "Low-pass cut-off of the coordinates in Hz (negative: none)")->capture_default_str();
  cmd->add_option("--medial-distance", args->medialDistance, "Medial contact point from the knee centre (m)")->capture_default_str();
  cmd->add_option("--lateral-distance", args->lateralDistance, "Lateral contact point from the knee centre (m)")->capture_default_str();
  cmd->add_option("--body-weight", args->bodyWeight, "Body weight in N for the _BW columns (default: model mass × |gravity|)");
  cmd->add_flag("--body-weight-from-model", args->bodyWeightFromModel, "Body weight = model mass × |gravity| (the default)");
  cmd->add_option("--start", args->start, "First time of the forces to use (s)");
  cmd->add_option("--end", args->end, "Last time of the forces to use (s)");
  cmd->add_flag("--overwrite", args->overwrite, "Replace existing output files");
  c.run = [args] { return runJcf(*args); };
  return c;
}

}  // namespace myoknee::cli
