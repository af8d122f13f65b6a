// OpenSim ScaleTool setup files (.xml): GenericModelMaker, ModelScaler (measurements, manual
// scales, their order, mass), MarkerPlacer (static-pose IK tasks, marker file, time range,
// outputs).
#pragma once

#include "myoknee/io/ik_settings.h"
#include "myoknee/model/spec.h"

#include <array>
#include <string>
#include <vector>

namespace myoknee::io {

/// One Measurement: the mean ratio of experimental to model marker-pair distances, applied to
/// the listed bodies along the listed axes.
struct ScaleMeasurement {
  std::string name;
  bool apply = true;
  std::vector<std::array<std::string, 2>> markerPairs;
  struct BodyAxes {
    std::string body;
    std::array<bool, 3> axes{false, false, false};  ///< X Y Z
  };
  std::vector<BodyAxes> bodies;
  std::string where;  ///< file and element (with line), for messages
};

/// One manual Scale: the body's three factors as given.
/// What a scaled human model can be: each body's factor within [kMinScaleFactor, kMaxScaleFactor]
/// (a tenth to ten times the generic model; a marker file in mm read as m gives 1000), the subject's
/// mass at most kMaxSubjectMass kg. Past them the scaled inertias are not a body's (1e300 made
/// Simbody refuse a NaN inertia); the readers and the measurements refuse them, naming where.
inline constexpr double kMinScaleFactor = 0.1, kMaxScaleFactor = 10.0, kMaxSubjectMass = 1000.0;

struct ManualScale {
  std::string body;
  model::Vec3 factors = model::Vec3::Ones();
  bool apply = true;
  std::string where;
};

/// A ScaleTool setup. File names as written ("" when absent or "Unassigned"), `*Path` resolved
/// beside the setup file (OpenSim's rule).
struct ScaleSettings {
  std::string file, name;
  double mass = -1;  ///< subject mass, kg (≤ 0: none given)

  // GenericModelMaker
  std::string modelFile, modelPath, markerSetFile, markerSetPath;

  // ModelScaler
  bool scalerApply = true;
  enum class Step { Measurements, ManualScale };
  std::vector<Step> scalingOrder;
  std::vector<ScaleMeasurement> measurements;
  std::vector<ManualScale> manualScales;
  std::string scalerMarkerFile, scalerMarkerPath;
  std::array<double, 2> scalerTimeRange{-1e300, 1e300};
  bool preserveMassDistribution = false;
  std::string scaledModelFile, scaledModelPath, scaleFile, scalePath;

  // MarkerPlacer
  bool placerApply = true;
  IKTaskSet tasks;
  std::string placerMarkerFile, placerMarkerPath;
  std::array<double, 2> placerTimeRange{-1e300, 1e300};
  std::string motionFile, motionPath, placedModelFile, placedModelPath, markersFile, markersPath;
  double maxMarkerMovement = -1;  ///< m; ≤ 0: no limit (OpenSim checks only a positive one)

  /// Settings read but not applied (informational ones: height, age, notes), one line each with
  /// the element and line.
  std::vector<std::string> notes;
};

/// Reads a ScaleTool setup. Every element is applied, noted as informational, or an error:
/// unknown elements, a scaling_order word other than measurements/manualScale, a marker pair
/// that is not two names, axes other than X/Y/Z, scales that are not three positive numbers, a
/// time_range that is not two increasing numbers, and a setting myoknee does not support (a
/// MarkerPlacer coordinate_file) throw InputError naming the file, the element and its line.
ScaleSettings readScaleSettings(const std::string& path);

/// Reads a ScaleSet file (OpenSim's output_scale_file): its Scale elements, in order. Throws
/// InputError as readScaleSettings does for a malformed Scale.
std::vector<ManualScale> readScaleSet(const std::string& path);

/// Writes a ScaleSet file as OpenSim's ScaleTool does (ground first, factors 1 1 1; then each
/// body), atomically.
void writeScaleSet(const std::vector<std::string>& bodies, const std::vector<model::Vec3>& factors, const std::string& path);

}  // namespace myoknee::io
