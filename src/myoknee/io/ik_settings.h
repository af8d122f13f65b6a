// OpenSim InverseKinematicsTool setup files (.xml) and IK task sets, and the COMAK variant
// (COMAKInverseKinematicsTool), whose knee secondary coordinates follow the flexion coordinate
// through coupler functions written to a FunctionSet file.
#pragma once

#include "myoknee/model/spec.h"

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace myoknee::io {

/// IKMarkerTask: a marker to track with a weight.
struct IKMarkerTask {
  std::string name;
  bool apply = true;
  double weight = 1.0;
};

/// IKCoordinateTask: a coordinate to hold near a value with a weight. `value` is as written
/// (degrees for rotational coordinates, as OpenSim writes manual_value).
struct IKCoordinateTask {
  enum class ValueType { DefaultValue, ManualValue, FromFile };
  std::string name;
  bool apply = true;
  double weight = 1.0;
  ValueType valueType = ValueType::DefaultValue;
  double value = 0.0;
  std::string source, where;  ///< the file and the element (with its line) it was read from, for messages
};

struct IKTaskSet {
  std::vector<IKMarkerTask> markers;
  std::vector<IKCoordinateTask> coordinates;
};

/// An InverseKinematicsTool (or COMAKInverseKinematicsTool) setup. File names are kept as
/// written (`*File`, "" when absent or "Unassigned") and resolved relative to the folder of
/// the setup file (`*Path`; absolute names stay as they are). OpenSim resolves
/// output_motion_file the same way for InverseKinematicsTool; COMAK writes it in
/// results_directory, so `outputMotionPath` is there for COMAK setups.
struct IKSettings {
  std::string file;        ///< the setup file read
  std::string tool;        ///< element name: InverseKinematicsTool or COMAKInverseKinematicsTool
  std::string name;        ///< the tool's name attribute
  std::string modelFile, markerFile, coordinateFile, outputMotionFile, resultsDirectory;
  std::string modelPath, markerPath, coordinatePath, outputMotionPath, resultsDirectoryPath;
  std::optional<std::array<double, 2>> timeRange;  ///< start and end time, s
  double accuracy = 1e-5;
  double constraintWeight = std::numeric_limits<double>::infinity();
  bool reportErrors = true;
  IKTaskSet tasks;

  // COMAKInverseKinematicsTool only.
  std::vector<std::string> secondaryCoordinates;  ///< coordinate names (last path component)
  std::string secondaryCoupledCoordinate;         ///< coordinate name
  std::string secondaryConstraintFunctionFile, secondaryConstraintFunctionPath;
};

/// Reads an InverseKinematicsTool or COMAKInverseKinematicsTool setup file. The IKTaskSet may
/// be inline or named by a file (<IKTaskSet file="...">, resolved beside the setup), and may sit
/// anywhere under the tool element. Throws InputError (file, element and line, what was
/// expected) for a missing file, malformed XML, no tool element, a time_range that is not two
/// increasing numbers, a non-numeric or negative weight, a non-positive accuracy, an unknown
/// value_type, or a task without a name.
IKSettings readIKSettings(const std::string& path);

/// Reads a task set file: an <IKTaskSet> element at the root, inside <OpenSimDocument>, or
/// anywhere below (so an IK setup file can also be given). Throws InputError as above.
IKTaskSet readIKTaskSet(const std::string& path);

/// Adds to `spec` one CoordinateCouplerConstraint per function of the COMAK secondary
/// constraint FunctionSet file (`functionFile`; function names are coordinate paths, e.g.
/// /jointset/knee_r/knee_add_r), each making that coordinate a function of
/// `independentCoordinate` (COMAK's secondary_coupled_coordinate), as COMAK's IK does. Throws
/// InputError for a missing or malformed file or an unknown coordinate.
void addSecondaryCouplers(const std::string& functionFile, const std::string& independentCoordinate,
                          model::ModelSpec& spec);

}  // namespace myoknee::io
