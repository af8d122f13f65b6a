// myoknee ik: inverse kinematics of a marker trial, written as OpenSim writes it; with secondary
// functions (or a COMAKInverseKinematicsTool setup), COMAK's IK: each secondary knee coordinate
// coupled to knee flexion.
#include "commands.h"

#include "myoknee/error.h"
#include "myoknee/io/ik_settings.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/output_set.h"
#include "myoknee/io/table.h"
#include "myoknee/io/trc.h"
#include "myoknee/mechanics/inverse_kinematics.h"
#include "myoknee/model/knee_side.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

namespace myoknee::cli {
namespace {

struct IkOptions {
  std::string model, markers, markerSet, setup, tasks, out;
  std::string secondaryFunctions, secondaryCoupled;
  std::optional<double> start, end;
  bool overwrite = false, zeroIsGap = false;
};

void requireFile(const std::string& path, const char* what) {
  if (!std::filesystem::exists(path)) throw InputError(inputMessage(path, "", fmt::format("{} not found", what)));
}

/// OUT.mot → OUT_ik_marker_errors.sto beside it (OpenSim's suffix); a stem already ending in
/// "_ik" (trial_ik.mot) gives trial_ik_marker_errors.sto.
std::string markerErrorPath(const std::string& out) {
  std::filesystem::path p(out);
  std::string stem = p.stem().string();
  if (stem.size() >= 3 && stem.compare(stem.size() - 3, 3, "_ik") == 0) stem.resize(stem.size() - 3);
  return (p.parent_path() / (stem + "_ik_marker_errors.sto")).string();
}

int runIk(const IkOptions& o) {
  std::optional<io::IKSettings> setup;
  if (!o.setup.empty()) {
    requireFile(o.setup, "IK setup");
    setup = io::readIKSettings(o.setup);
    for (const auto& n : setup->notes) fmt::print(stderr, "myoknee ik: note: {}\n", n);  // settings read but not applied
    if (!setup->performInverseKinematics)
      throw InputError(inputMessage(o.setup, "perform_inverse_kinematics", "true (the setup asks for no inverse kinematics, "
                                                                           "which is all `myoknee ik` does)"));
  }
  // Flags override the setup's files.
  const std::string modelFile = !o.model.empty() ? o.model : setup ? setup->modelPath : "";
  const std::string markerFile = !o.markers.empty() ? o.markers : setup ? setup->markerPath : "";
  const std::string out = !o.out.empty() ? o.out : setup ? setup->outputMotionPath : "";
  if (modelFile.empty()) throw InputError(inputMessage("--model", "", "a model (.osim): give --model or a setup with model_file"));
  if (markerFile.empty()) throw InputError(inputMessage("--markers", "", "a marker file (.trc): give --markers or a setup with marker_file"));
  if (out.empty()) throw InputError(inputMessage("--out", "", "an output motion: give --out or a setup with output_motion_file"));
  requireFile(modelFile, "model");
  requireFile(markerFile, "marker file");
  // Secondary coordinates coupled to flexion (COMAK IK): the flags, else the COMAK setup's.
  std::string functionFile = o.secondaryFunctions, coupled = o.secondaryCoupled;
  std::vector<std::string> secondary;
  if (setup && setup->tool == "COMAKInverseKinematicsTool") {
    if (functionFile.empty()) functionFile = setup->secondaryConstraintFunctionPath;
    if (coupled.empty()) coupled = setup->secondaryCoupledCoordinate;
    secondary = setup->secondaryCoordinates;
  }
  if (!functionFile.empty()) {
    requireFile(functionFile, "secondary coordinate functions");
  } else if (!o.secondaryCoupled.empty()) {
    throw InputError(inputMessage("--secondary-coupled-coordinate", "", "--secondary-functions FILE (the functions of that coordinate)"));
  }
  std::optional<io::IKTaskSet> tasks;
  if (!o.tasks.empty()) {
    requireFile(o.tasks, "IK task set");
    tasks = io::readIKTaskSet(o.tasks);
  } else if (setup) {
    tasks = setup->tasks;
  }
  // COMAK names the marker errors <results_prefix>_ik_marker_errors.sto in its results directory.
  const bool reportErrors = !setup || setup->reportErrors;
  const std::string errorsOut =
      o.out.empty() && setup && !setup->resultsPrefix.empty()
          ? (std::filesystem::path(out).parent_path() / (setup->resultsPrefix + "_ik_marker_errors.sto")).string()
          : markerErrorPath(out);
  io::OutputSet outputs(o.overwrite);
  outputs.add(out);
  if (reportErrors) outputs.add(errorsOut);

  model::ModelSpec spec = io::readOsim(modelFile);
  if (!o.markerSet.empty()) {
    requireFile(o.markerSet, "marker set");
    io::readMarkerSet(o.markerSet, spec);
  }
  // The coordinate the functions follow: given, else the model's 12-DoF knee's flexion (model/knee_side.h).
  if (!functionFile.empty() && coupled.empty()) {
    const auto side = model::findTwelveDofKneeSide(spec);
    if (!side)
      throw InputError(inputMessage(functionFile, "", "the coordinate the secondary coordinates follow: give --secondary-coupled-coordinate "
                                                      "(e.g. knee_flex_r; model " + spec.name + " has no 12-DoF knee to take it from)"));
    coupled = model::onSide("knee_flex", *side);
  }
  const size_t couplersBefore = spec.couplers.size();
  if (!functionFile.empty()) io::addSecondaryCouplers(functionFile, coupled, spec, secondary);
  auto model = model::compile(spec, model::CompileOptions::withoutContact());
  for (const auto& w : model->warnings()) spdlog::warn("{}", w);
  if (spec.couplers.size() > couplersBefore)
    spdlog::info("{} secondary coordinates coupled to {} through the functions of {}", spec.couplers.size() - couplersBefore,
                 coupled, functionFile);
  io::MarkerTable markers = io::readTrc(markerFile);
  if (o.zeroIsGap) {
    spdlog::info("{} marker samples at exactly (0, 0, 0) treated as gaps (--zero-is-gap)", io::zeroSamplesToGaps(markers));
  } else {
    // A marker at exactly the lab origin is almost always a gap written as zeros: say so.
    std::string list;
    for (const auto& [name, n] : io::zeroSamples(markers))
      if (model->findMarker(name)) list += fmt::format("{}{} ({} frames)", list.empty() ? "" : ", ", name, n);
    if (!list.empty())
      spdlog::warn("{}: model markers at exactly (0, 0, 0), tracked as positions: {}; if the file writes gaps as zeros, give --zero-is-gap",
                   markerFile, list);
  }
  std::optional<io::Table> coordinateFile;
  if (setup && !setup->coordinatePath.empty()) coordinateFile = io::readSto(setup->coordinatePath);
  const mechanics::IKProblem problem =
      mechanics::makeIKProblem(*model, markers, tasks ? &*tasks : nullptr, coordinateFile ? &*coordinateFile : nullptr);

  double start = markers.time.front(), end = markers.time.back();
  if (setup && setup->timeRange) { start = (*setup->timeRange)[0]; end = (*setup->timeRange)[1]; }
  if (o.start) start = *o.start;
  if (o.end) end = *o.end;
  if (start > end) throw InputError(fmt::format("--start {} s is after --end {} s (or the setup's time_range)", start, end));
  spdlog::info("model {}: {} coordinates, {} markers; {} markers tracked from {}", model->name(), model->numCoordinates(),
               model->numMarkers(), problem.markers.size(), markerFile);
  spdlog::info("solving {:.4f}–{:.4f} s", start, end);

  const mechanics::IKResult res = mechanics::runInverseKinematics(*model, markers, problem, start, end);
  const Eigen::Index n = res.coordinates.rows();
  std::vector<double> badTimes;
  for (Eigen::Index r = 0; r < n; ++r) {
    const auto& st = res.status[r];
    spdlog::debug("t = {:.4f} s: {} in {} iterations, cost {:.4g}, RMS {:.2f} mm", res.coordinates.time[r],
                  st.converged ? "converged" : "NOT converged", st.iterations, st.cost, 1e3 * res.markerErrors.data(r, 1));
    if (!st.converged) badTimes.push_back(res.coordinates.time[r]);
    if (st.noMarkers)
      spdlog::warn("t = {:.4f} s: no tracked marker present in {}; the previous frame's coordinates are written, marker errors 0 with markers_present 0",
                   res.coordinates.time[r], markerFile);
  }
  io::writeSto(res.coordinates, outputs.stage(out));
  if (reportErrors) io::writeSto(res.markerErrors, outputs.stage(errorsOut));
  outputs.commit();

  spdlog::info("{} frames: marker RMS mean {:.2f} mm, max {:.2f} mm; largest marker error {:.2f} mm", n,
               1e3 * mechanics::meanMarkerRms(res.markerErrors), 1e3 * res.markerErrors.data.col(1).maxCoeff(),
               1e3 * res.markerErrors.data.col(2).maxCoeff());
  if (!badTimes.empty()) {
    std::string list;
    for (double t : badTimes) list += fmt::format("{}{:.4f}", list.empty() ? "" : ", ", t);
    spdlog::warn("{} frame(s) did not converge (values written as reached): t = {}", badTimes.size(), list);
  } else {
    spdlog::info("all frames converged");
  }
  if (reportErrors) spdlog::info("wrote {} and {}", out, errorsOut);
  else spdlog::info("wrote {} (report_errors is false: no marker errors file)", out);
  return badTimes.empty() ? 0 : 1;
}

}  // namespace

Command addInverseKinematics(CLI::App& app) {
  auto o = std::make_shared<IkOptions>();
  Command c;
  c.app = app.add_subcommand("ik", "Inverse kinematics of a .trc trial (OpenSim InverseKinematicsTool semantics)");
  c.app->add_option("--model", o->model, "OpenSim model (.osim); default: the setup's model_file");
  c.app->add_option("--markers", o->markers, "marker trajectories (.trc); default: the setup's marker_file");
  c.app->add_option("--marker-set", o->markerSet, "MarkerSet .xml replacing the model's markers");
  c.app->add_option("--setup", o->setup, "InverseKinematicsTool or COMAKInverseKinematicsTool setup .xml (files, tasks, time range, "
                                         "secondary functions; settings not applied are named on stderr)");
  c.app->add_option("--secondary-functions", o->secondaryFunctions,
                    "FunctionSet .xml of secondary coordinates as functions of --secondary-coupled-coordinate (passive-flexion's "
                    "or COMAK's secondary_coordinate_constraint_functions.xml; names as coordinate paths or names): COMAK IK");
  c.app->add_option("--secondary-coupled-coordinate", o->secondaryCoupled,
                    "the independent coordinate of those functions (e.g. knee_flex_r or /jointset/knee_r/knee_flex_r; default: knee_flex of the "
                    "model's 12-DoF knee)");
  c.app->add_option("--tasks", o->tasks, "IKTaskSet .xml (overrides the setup's tasks); default: all markers, weight 1");
  c.app->add_option("--start", o->start, "start time, s (default: setup or first frame)");
  c.app->add_option("--end", o->end, "end time, s (default: setup or last frame)");
  c.app->add_option("--out", o->out, "output motion (.mot); marker errors go to <stem>_ik_marker_errors.sto beside it (a trailing _ik of the stem is not repeated); "
                    "default: the setup's output_motion_file (COMAK: in results_directory, errors as <results_prefix>_ik_marker_errors.sto)");
  c.app->add_flag("--zero-is-gap", o->zeroIsGap, "a marker sample at exactly (0, 0, 0) is a gap (files that write gaps as zeros, "
                                                 "e.g. the Grand Challenge trials)");
  c.app->add_flag("--overwrite", o->overwrite, "replace existing outputs");
  c.run = [o] { return runIk(*o); };
  return c;
}

}  // namespace myoknee::cli
