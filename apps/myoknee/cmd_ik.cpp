// myoknee ik: inverse kinematics of a marker trial, written as OpenSim writes it.
#include "commands.h"

#include "myoknee/error.h"
#include "myoknee/io/ik_settings.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/output_set.h"
#include "myoknee/io/table.h"
#include "myoknee/io/trc.h"
#include "myoknee/mechanics/inverse_kinematics.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <optional>

namespace myoknee::cli {
namespace {

struct IkOptions {
  std::string model, markers, markerSet, setup, tasks, out;
  std::optional<double> start, end;
  bool overwrite = false;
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
  requireFile(o.model, "model");
  requireFile(o.markers, "marker file");
  std::optional<io::IKSettings> setup;
  if (!o.setup.empty()) {
    requireFile(o.setup, "IK setup");
    setup = io::readIKSettings(o.setup);
  }
  std::optional<io::IKTaskSet> tasks;
  if (!o.tasks.empty()) {
    requireFile(o.tasks, "IK task set");
    tasks = io::readIKTaskSet(o.tasks);
  } else if (setup) {
    tasks = setup->tasks;
  }
  const std::string errorsOut = markerErrorPath(o.out);
  io::OutputSet outputs(o.overwrite);
  outputs.add(o.out);
  outputs.add(errorsOut);

  model::ModelSpec spec = io::readOsim(o.model);
  if (!o.markerSet.empty()) {
    requireFile(o.markerSet, "marker set");
    io::readMarkerSet(o.markerSet, spec);
  }
  auto model = model::compile(spec, model::CompileOptions::withoutContact());
  for (const auto& w : model->warnings()) spdlog::warn("{}", w);
  const io::MarkerTable markers = io::readTrc(o.markers);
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
               model->numMarkers(), problem.markers.size(), o.markers);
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
      spdlog::warn("t = {:.4f} s: no tracked marker present in {}; the previous frame's coordinates are written, marker errors NaN",
                   res.coordinates.time[r], o.markers);
  }
  io::writeSto(res.coordinates, outputs.stage(o.out));
  io::writeSto(res.markerErrors, outputs.stage(errorsOut));
  outputs.commit();

  spdlog::info("{} frames: marker RMS mean {:.2f} mm, max {:.2f} mm; largest marker error {:.2f} mm", n,
               1e3 * res.markerErrors.data.col(1).mean(), 1e3 * res.markerErrors.data.col(1).maxCoeff(),
               1e3 * res.markerErrors.data.col(2).maxCoeff());
  if (!badTimes.empty()) {
    std::string list;
    for (double t : badTimes) list += fmt::format("{}{:.4f}", list.empty() ? "" : ", ", t);
    spdlog::warn("{} frame(s) did not converge (values written as reached): t = {}", badTimes.size(), list);
  } else {
    spdlog::info("all frames converged");
  }
  spdlog::info("wrote {} and {}", o.out, errorsOut);
  return badTimes.empty() ? 0 : 1;
}

}  // namespace

Command addInverseKinematics(CLI::App& app) {
  auto o = std::make_shared<IkOptions>();
  Command c;
  c.app = app.add_subcommand("ik", "Inverse kinematics of a .trc trial (OpenSim InverseKinematicsTool semantics)");
  c.app->add_option("--model", o->model, "OpenSim model (.osim)")->required();
  c.app->add_option("--markers", o->markers, "marker trajectories (.trc)")->required();
  c.app->add_option("--marker-set", o->markerSet, "MarkerSet .xml replacing the model's markers");
  c.app->add_option("--setup", o->setup, "InverseKinematicsTool setup .xml (tasks, time range, coordinate file)");
  c.app->add_option("--tasks", o->tasks, "IKTaskSet .xml (overrides the setup's tasks); default: all markers, weight 1");
  c.app->add_option("--start", o->start, "start time, s (default: setup or first frame)");
  c.app->add_option("--end", o->end, "end time, s (default: setup or last frame)");
  c.app->add_option("--out", o->out, "output motion (.mot); marker errors go to <stem>_ik_marker_errors.sto beside it (a trailing _ik of the stem is not repeated)")->required();
  c.app->add_flag("--overwrite", o->overwrite, "replace existing outputs");
  c.run = [o] { return runIk(*o); };
  return c;
}

}  // namespace myoknee::cli
