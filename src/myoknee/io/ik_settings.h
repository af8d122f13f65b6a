// OpenSim InverseKinematicsTool setup files (.xml) and IK task sets, and the COMAK variant
// (COMAKInverseKinematicsTool), whose knee secondary coordinates follow the flexion coordinate
// through coupler functions written to a FunctionSet file.
#pragma once

#include "myoknee/ik_tasks.h"
#include "myoknee/model/spec.h"

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace myoknee::io {

// The task types live below the readers (myoknee/ik_tasks.h, issue 24 item 5); these names keep
// io::IKTaskSet and its tasks, as the readers, study/, the tool and the tests spell them.
using myoknee::IKCoordinateTask;
using myoknee::IKMarkerTask;
using myoknee::IKTaskSet;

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
  std::string resultsPrefix;                      ///< results_prefix: the marker errors file is <prefix>_ik_marker_errors.sto
  bool performInverseKinematics = true;
  std::vector<std::string> secondaryCoordinates;  ///< coordinate names (last path component)
  std::string secondaryCoupledCoordinate;         ///< coordinate name
  std::string secondaryConstraintFunctionFile, secondaryConstraintFunctionPath;

  /// Settings read but not applied, one line each naming the element (file, element path, line)
  /// and why (e.g. COMAK's secondary constraint simulation, which passive-flexion replaces).
  std::vector<std::string> notes;
};

/// Reads an InverseKinematicsTool or COMAKInverseKinematicsTool setup file. Every child of the
/// tool element is applied or named in `notes` as not applied; an element the reader does not
/// know is an error. The IKTaskSet may be inline or named by a file (<IKTaskSet file="...">,
/// resolved beside the setup). Throws InputError (file, element and line, what was expected)
/// for a missing file, malformed XML, no tool element, an unknown element, a time_range that is
/// not two increasing numbers, a non-numeric or negative weight, a non-positive accuracy, an
/// unknown value_type, or a task without a name.
IKSettings readIKSettings(const std::string& path);

/// Reads a task set file: an <IKTaskSet> element at the root, inside <OpenSimDocument>, or
/// anywhere below (so an IK setup file can also be given). Throws InputError as above.
IKTaskSet readIKTaskSet(const std::string& path);

/// Adds to `spec` one CoordinateCouplerConstraint per secondary coordinate, making it the
/// function of `independentCoordinate` (COMAK's secondary_coupled_coordinate; a name or a path)
/// that the FunctionSet file `functionFile` gives for it, as COMAK's IK does. Function names may
/// be coordinate paths (/jointset/knee_r/knee_add_r, as COMAK and `passive-flexion` write them)
/// or bare coordinate names. With `coordinates` empty every function of the file is used;
/// otherwise exactly the listed coordinates (names or paths), each of which needs a function.
/// Throws InputError for a missing or malformed file, an unknown coordinate, a path whose joint
/// is not the coordinate's, a listed coordinate without a function, or a coordinate coupled to
/// itself.
void addSecondaryCouplers(const std::string& functionFile, const std::string& independentCoordinate,
                          model::ModelSpec& spec, const std::vector<std::string>& coordinates = {});

}  // namespace myoknee::io
