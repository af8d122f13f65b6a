// myoknee scale: OpenSim's ScaleTool from its setup XML. Scale factors (measurements, manual
// scales), the scaled model (bodies, frames, markers, paths, wrap objects, muscle l0 and lts),
// marker placement on the static pose; writes the scaled .osim and, when the setup or the flags
// name them, the scale factors, the static pose and the marker set. Outputs are written together
// or not at all; nothing on bad input.
#include "commands.h"

#include "myoknee/error.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/output_set.h"
#include "myoknee/io/scale_settings.h"
#include "myoknee/io/table.h"
#include "myoknee/io/trc.h"
#include "myoknee/mechanics/scale.h"
#include "myoknee/units.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <memory>

namespace myoknee::cli {
namespace {

struct ScaleArgs {
  std::string setup, model, markers, out, scaleFactors, staticPose, markerSet;
  bool overwrite = false;
};

void requireFile(const std::string& path, const std::string& what) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(inputMessage(path, "", what + " not found"));
}

/// The static pose as a one-row .mot (rotational coordinates in degrees, as `ik` writes them).
io::Table staticPoseTable(const model::ModelSpec& spec, const Eigen::VectorXd& q, double time) {
  io::Table t;
  t.name = "static pose";
  t.time = {time};
  t.inDegrees = true;
  t.data.resize(1, static_cast<Eigen::Index>(spec.coordinates.size()));
  for (size_t i = 0; i < spec.coordinates.size(); ++i) {
    t.labels.push_back(spec.coordinates[i].name);
    const bool rot = spec.coordinates[i].motionType == model::MotionType::Rotational;
    t.data(0, static_cast<Eigen::Index>(i)) = q[static_cast<Eigen::Index>(i)] * (rot ? kRadToDeg : 1.0);
  }
  return t;
}

int runScale(const ScaleArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const io::ScaleSettings s = io::readScaleSettings(a.setup);
  for (const auto& n : s.notes) spdlog::info("{}", n);
  const std::string modelFile = a.model.empty() ? s.modelPath : a.model;
  if (modelFile.empty())
    throw InputError(inputMessage(a.setup, "GenericModelMaker/model_file", "a model: give --model or fill model_file"));
  requireFile(modelFile, "model");
  const std::string scalerMarkers = a.markers.empty() ? s.scalerMarkerPath : a.markers;
  const std::string placerMarkers = a.markers.empty() ? s.placerMarkerPath : a.markers;
  const std::string out = !a.out.empty() ? a.out : s.placerApply && !s.placedModelPath.empty() ? s.placedModelPath : s.scaledModelPath;
  if (out.empty())
    throw InputError(inputMessage(a.setup, "output_model_file", "an output model: give --out or fill MarkerPlacer (or ModelScaler) output_model_file"));
  const std::string scaleOut = a.scaleFactors.empty() ? s.scalePath : a.scaleFactors;
  const std::string poseOut = a.staticPose.empty() ? s.motionPath : a.staticPose;
  const std::string markerOut = a.markerSet.empty() ? s.markersPath : a.markerSet;
  if (!s.placerApply && (!poseOut.empty() || !markerOut.empty()))
    spdlog::warn("{}: MarkerPlacer apply is false: no static pose or marker set is written", a.setup);

  io::OutputSet outputs(a.overwrite);
  outputs.add(out);
  if (!scaleOut.empty()) outputs.add(scaleOut);
  const bool writePose = s.placerApply && !poseOut.empty(), writeMarkers = s.placerApply && !markerOut.empty();
  if (writePose) outputs.add(poseOut);
  if (writeMarkers) outputs.add(markerOut);

  model::ModelSpec generic = io::readOsim(modelFile);
  if (!s.markerSetPath.empty()) {
    requireFile(s.markerSetPath, "marker set (GenericModelMaker marker_set_file)");
    io::readMarkerSet(s.markerSetPath, generic);
  }
  for (const auto& w : generic.warnings) spdlog::debug("{}", w);
  std::optional<io::MarkerTable> scalerTable, placerTable;
  bool measuring = false;
  for (const auto st : s.scalingOrder) measuring = measuring || st == io::ScaleSettings::Step::Measurements;
  if (s.scalerApply && measuring) {
    requireFile(scalerMarkers, "ModelScaler marker file");
    scalerTable = io::readTrc(scalerMarkers);
  }
  if (s.placerApply) {
    requireFile(placerMarkers, "MarkerPlacer marker file");
    placerTable = placerMarkers == scalerMarkers && scalerTable ? scalerTable : io::readTrc(placerMarkers);
  }
  const mechanics::ScaleResult r = mechanics::runScaleTool(generic, s, scalerTable ? &*scalerTable : nullptr, placerTable ? &*placerTable : nullptr);

  for (const auto& m : r.scales.measurements) spdlog::info("measurement {}: scale factor {:.6f} ({} marker pairs)", m.name, m.factor, m.experimentalDistance.size());
  spdlog::info("mass {:.4f} kg -> {:.4f} kg{}", r.genericMass, r.scaledMass, s.preserveMassDistribution ? " (distribution preserved)" : " (by volume)");
  if (r.placement) {
    const auto& p = *r.placement;
    spdlog::info("static pose ({:.4f}–{:.4f} s averaged): IK {} in {} iterations, marker RMS {:.2f} mm, max {:.2f} mm over {} markers",
                 s.placerTimeRange[0], s.placerTimeRange[1], p.status.converged ? "converged" : "NOT converged", p.status.iterations,
                 1e3 * p.errors.rms, 1e3 * p.errors.max, p.errors.count);
    spdlog::info("{} markers moved to the static pose; {} removed (not in the marker file){}", p.moved.size(), p.removed.size(),
                 p.removed.empty() ? "" : ": " + fmt::format("{}", fmt::join(p.removed, ", ")));
    if (!p.status.converged) spdlog::warn("the static-pose IK did not converge: markers were placed at the pose reached");
  }
  const std::string note = fmt::format("scaled by myoknee scale from {} with {}", modelFile, a.setup);
  const std::string staged = outputs.stage(out);
  io::writeScaledOsim(modelFile, r.scaled, note, staged);
  if (!scaleOut.empty()) {
    std::vector<std::string> names;
    for (const auto& b : generic.bodies) names.push_back(b.name);
    io::writeScaleSet(names, r.scales.factors, outputs.stage(scaleOut));
  }
  if (writePose) io::writeSto(staticPoseTable(r.scaled, r.placement->q, s.placerTimeRange[0]), outputs.stage(poseOut));
  if (writeMarkers) io::writeOsimMarkerSet(staged, outputs.stage(markerOut));
  outputs.commit();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("wrote {} ({:.2f} s)", fmt::format("{}", fmt::join(outputs.files(), ", ")), seconds);
  return 0;
}

}  // namespace

Command addScale(CLI::App& app) {
  auto args = std::make_shared<ScaleArgs>();
  Command c;
  c.app = app.add_subcommand("scale", "OpenSim's ScaleTool from its setup XML: scale factors, scaled model, marker placement");
  auto* cmd = c.app;
  cmd->add_option("--setup", args->setup, "ScaleTool setup (.xml)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--model", args->model, "generic model (.osim; default: GenericModelMaker model_file)");
  cmd->add_option("--markers", args->markers, "marker file (.trc) for both measurements and placement (default: the setup's marker_file)");
  cmd->add_option("--out", args->out, "scaled model to write (default: MarkerPlacer output_model_file, else ModelScaler's)");
  cmd->add_option("--scale-factors", args->scaleFactors, "ScaleSet .xml of the factors (default: output_scale_file, if any)");
  cmd->add_option("--static-pose", args->staticPose, "static pose .mot (default: MarkerPlacer output_motion_file, if any)");
  cmd->add_option("--marker-set", args->markerSet, "placed MarkerSet .xml (default: MarkerPlacer output_marker_file, if any)");
  cmd->add_flag("--overwrite", args->overwrite, "replace existing output files");
  c.run = [args] { return runScale(*args); };
  return c;
}

}  // namespace myoknee::cli
