// myoknee cycle-kinematics: the pose of one frame in another over a run's gait cycles
// (study/cycle_kinematics.h): every cycle of a foot from its plates (mechanics/gait_events.h)
// within the coordinates, normalised to 0–100 %, the mean and SD over the cycles, as a .sto; with
// --reference, the measured curve (e.g. fluoroscopy) beside it and the RMS differences.
#include "commands.h"

#include "myoknee/error.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/output_set.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/gait_events.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/study/cycle_kinematics.h"
#include "myoknee/units.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <memory>
#include <optional>

namespace myoknee::cli {

namespace {

constexpr const char* kFemurImplant = "/bodyset/femur_r/femur_implant";
constexpr const char* kTibiaImplant = "/bodyset/tibia_r/tibia_implant";

struct CycleKinematicsArgs {
  std::string model, coordinates, externalLoads, grf, convergence, reference, out, child, parent, foot = "right", footBody;
  double threshold = 15, minDuration = 0.02;
  bool reversed = false, keepUnconverged = false, overwrite = false;
};

/// The frames: --child/--parent, else the implant frames (femur_implant in tibia_implant), swapped by --reversed.
std::pair<model::Frame, model::Frame> poseFrames(const model::FrameTable& frames, const CycleKinematicsArgs& a) {
  std::string child = a.child, parent = a.parent;
  if (child.empty() != parent.empty()) throw InputError("--child and --parent: give both, or neither (the implant frames)");
  if (child.empty()) {
    if (!frames.find(kFemurImplant) || !frames.find(kTibiaImplant))
      throw InputError(inputMessage(a.model, "frames", fmt::format("{} and {} (or give --child and --parent)", kFemurImplant, kTibiaImplant)));
    child = kFemurImplant, parent = kTibiaImplant;
  }
  if (a.reversed) std::swap(child, parent);
  return {frames.require(child, "--child"), frames.require(parent, "--parent")};
}

/// Cycles holding a frame that COMAK's convergence file marks unconverged (converged = 0).
std::vector<int> unconvergedCycles(const std::string& file, const std::vector<mechanics::GaitWindow>& cycles, std::string& note) {
  const io::Table c = io::readSto(file);
  const int col = c.requireColumn("converged");
  std::vector<int> bad;
  int frames = 0;
  for (size_t i = 0; i < cycles.size(); ++i) {
    int n = 0;
    for (Eigen::Index r = 0; r < c.rows(); ++r) {
      const double t = c.time[static_cast<size_t>(r)];
      if (t < cycles[i].start - 1e-9 || t > cycles[i].end + 1e-9) continue;
      ++frames;
      if (c.data(r, col) < 0.5) ++n;
    }
    if (n > 0) bad.push_back(static_cast<int>(i)), note += fmt::format("{}cycle {} ({} unconverged)", note.empty() ? "" : ", ", i + 1, n);
  }
  spdlog::info("{}: {} frames within the cycles, {}", file, frames, bad.empty() ? "all converged" : note);
  return bad;
}

int runCycleKinematics(const CycleKinematicsArgs& a) {
  if (a.foot != "left" && a.foot != "right") throw InputError(fmt::format("--foot '{}': expected left or right", a.foot));
  io::OutputSet outputs(a.overwrite);
  outputs.add(a.out);
  const auto spec = io::readOsim(a.model);
  const auto model = model::compile(spec);
  for (const auto& w : model->warnings()) spdlog::debug("{}", w);
  const model::FrameTable frames(*model);
  const auto [child, parent] = poseFrames(frames, a);
  const io::Table qt = io::readSto(a.coordinates);
  const Eigen::MatrixXd q = mechanics::coordinatesFromTable(*model, qt);
  const io::ExternalLoads loads = io::readExternalLoads(a.externalLoads, a.grf.empty() ? std::nullopt : std::optional<std::string>(a.grf));
  const std::string body = a.footBody.empty() ? (a.foot == "right" ? "calcn_r" : "calcn_l") : a.footBody;
  const std::string who = fmt::format("{} foot ({})", a.foot, body);
  const auto events = mechanics::footEventsFromLoads(loads, body, {a.threshold, a.minDuration}, who);
  std::vector<mechanics::GaitWindow> cycles =
      study::cyclesWithin(mechanics::gaitWindows(events.strikes(), events.offs(), mechanics::GaitWindowKind::Cycle), qt.time.front(), qt.time.back());
  if (cycles.empty())
    throw InputError(inputMessage(a.coordinates, "time", fmt::format("a whole {} gait cycle within {:.4f}–{:.4f} s ({} strikes of {} in the loads)",
                                                                      a.foot, qt.time.front(), qt.time.back(), events.strikes().size(), body)));
  std::string leftOut;
  if (!a.convergence.empty()) {
    std::string note;
    const std::vector<int> bad = unconvergedCycles(a.convergence, cycles, note);
    if (!bad.empty() && !a.keepUnconverged) {
      for (auto it = bad.rbegin(); it != bad.rend(); ++it) cycles.erase(cycles.begin() + *it);
      leftOut = note;
      spdlog::warn("left out of the mean: {} (--keep-unconverged keeps them)", note);
      if (cycles.empty()) {
        spdlog::error("every cycle holds an unconverged frame: nothing written");
        return 1;
      }
    }
  }
  model::Data data(*model);
  const study::CycleCurves curves = study::normaliseCycles(qt.time, study::calcPoseSeries(*model, data, q, child, parent), cycles, a.coordinates);
  io::Table t = study::cycleKinematicsTable(curves);
  t.comments.insert(t.comments.begin(), fmt::format("myoknee cycle-kinematics: pose of {} in {}; model {}, coordinates {}, {} cycles from {} "
                                                    "(vertical force above {} N)", child.name, parent.name, a.model, a.coordinates,
                                                    a.foot, a.externalLoads, a.threshold));
  t.header["child_frame"] = child.name;
  t.header["parent_frame"] = parent.name;
  if (!leftOut.empty()) t.header["left_out"] = leftOut;
  const auto& names = study::cycleKinematicsComponents();
  if (!a.reference.empty()) {
    const study::CycleReference ref = study::readCycleReference(a.reference);
    const Eigen::VectorXd rms = study::cycleRmsDifference(curves, ref);
    for (int c = 0; c < 6; ++c) {
      const double u = c < 3 ? 1000.0 : kRadToDeg;
      t.labels.push_back(names[static_cast<size_t>(c)] + "_reference");
      t.data.conservativeResize(Eigen::NoChange, t.data.cols() + 1);
      t.data.col(t.data.cols() - 1) = ref.values.col(c) * u;
      t.header["rms_" + names[static_cast<size_t>(c)]] = fmt::format("{:.6g}", rms[c] * u);
      fmt::print("RMS {} {:.3f} {}\n", names[static_cast<size_t>(c)], rms[c] * u, c < 3 ? "mm" : "deg");
    }
    t.header["reference"] = a.reference;
  }
  io::writeSto(t, outputs.stage(a.out));
  outputs.commit();
  // Summary: the mean ± SD of each component at a few points of the cycle.
  fmt::print("{} cycles of the {} foot: {}\npercent", curves.cycles.size(), a.foot, t.header["cycle_times"]);
  for (const auto& n : names) fmt::print("\t{}", n);
  fmt::print("\n");
  for (int p : {0, 15, 30, 45, 60, 75, 90}) {
    fmt::print("{}", p);
    for (int c = 0; c < 6; ++c) fmt::print("\t{:.2f}±{:.2f}", t.data(p, 2 * c), t.data(p, 2 * c + 1));
    fmt::print("\n");
  }
  spdlog::info("wrote {} ({} cycles; mm and degrees)", a.out, curves.cycles.size());
  return 0;
}

}  // namespace

Command addCycleKinematics(CLI::App& app) {
  auto a = std::make_shared<CycleKinematicsArgs>();
  Command c;
  c.app = app.add_subcommand("cycle-kinematics",
                             "Pose of one frame in another over a run's gait cycles: 0–100 % per cycle, mean ± SD (.sto, mm and degrees)");
  auto* cmd = c.app;
  cmd->add_option("--model", a->model, "OpenSim model (.osim)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--coordinates", a->coordinates, "The run's coordinates (e.g. COMAK's _values.sto; degrees if inDegrees=yes)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--external-loads", a->externalLoads, "ExternalLoads .xml: the cycles from the foot's plates")->required()->check(CLI::ExistingFile);
  cmd->add_option("--grf", a->grf, "Data file of the external loads, replacing the .xml's <datafile>")->check(CLI::ExistingFile);
  cmd->add_option("--foot", a->foot, "left or right")->capture_default_str();
  cmd->add_option("--foot-body", a->footBody, "Body of the foot in the ExternalLoads (default calcn_r / calcn_l)");
  cmd->add_option("--threshold", a->threshold, "Vertical force of a loaded foot (N)")->capture_default_str()->check(finiteNumber());
  cmd->add_option("--min-duration", a->minDuration, "How long a threshold crossing must persist (s)")->capture_default_str()->check(nonNegativeNumber());
  cmd->add_option("--child", a->child, "Frame whose pose is written (default /bodyset/femur_r/femur_implant)");
  cmd->add_option("--parent", a->parent, "Frame it is expressed in (default /bodyset/tibia_r/tibia_implant)");
  cmd->add_flag("--reversed", a->reversed, "Swap child and parent (tibia_implant in femur_implant: upstream JAM's comparison)");
  cmd->add_option("--convergence", a->convergence, "COMAK's _convergence.sto: cycles with an unconverged frame are left out")->check(CLI::ExistingFile);
  cmd->add_flag("--keep-unconverged", a->keepUnconverged, "With --convergence: keep those cycles (named in the log)");
  cmd->add_option("--reference", a->reference, "Measured curve, e.g. fluoroscopy (.sto: percent or time, tx ty tz mm, rx ry rz deg)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "Output .sto")->required();
  cmd->add_flag("--overwrite", a->overwrite, "Replace an existing --out");
  c.run = [a] { return runCycleKinematics(*a); };
  return c;
}

}  // namespace myoknee::cli
