// OpenSim model files (.osim, OpenSim 3.x and 4.x documents, Version 30000–40600).
#pragma once

#include "myoknee/model/spec.h"

#include <string>
#include <vector>

namespace myoknee::io {

/// Reads an .osim into a ModelSpec. Meshes are looked up as OpenSim does: beside the model,
/// then in <model dir>/Geometry. A missing display mesh is a warning in spec.warnings; a
/// missing contact mesh is recorded (ContactMeshSpec::meshFound = false) and becomes an error
/// when contact is compiled. An element the reader does not know is reported with its type and
/// XML path: a warning when it is display-only, an InputError when it changes the mechanics
/// (an unknown Joint, Force, Constraint or Function type).
model::ModelSpec readOsim(const std::string& path);

/// Reads a separate MarkerSet .xml (e.g. DM_markers.xml) and replaces spec.markers with it.
void readMarkerSet(const std::string& path, model::ModelSpec& spec);

/// Reads a ForceSet .xml of CoordinateActuators (reserve actuators) and appends them.
void readActuatorForceSet(const std::string& path, model::ModelSpec& spec);

/// The Hill parameters of one muscle, written over the model's.
struct OsimMuscleValues {
  std::string name;
  double maxIsometricForce = 0, optimalFiberLength = 0, tendonSlackLength = 0;  ///< [N, m, m]
};

/// Writes `inputOsim` with each listed muscle's max_isometric_force, optimal_fiber_length and
/// tendon_slack_length replaced (every other element as it was; `note` as a comment at the top),
/// to `outputPath` atomically: e.g. a calibrated model for OpenSim. Throws InputError naming the
/// file when a muscle is not in the model or lacks one of the three elements.
void writeOsimWithMuscleValues(const std::string& inputOsim, const std::vector<OsimMuscleValues>& muscles,
                               const std::string& note, const std::string& outputPath);

/// Writes `inputOsim` with the values of `scaled` (a scaled copy of the spec read from it, as
/// mechanics::scaleModelSpec and placeMarkers make it) written over the model's own: body mass,
/// centre of mass and inertia; joint and offset frame translations (3.x location_in_parent and
/// location); CustomJoint translation functions (a MultiplierFunction is written around a function
/// that was not one); marker locations (markers not in `scaled` are removed); path point
/// locations; wrap object translations and sizes; muscle optimal fibre and tendon slack lengths,
/// ligament slack lengths. Every other element stays as it was; `note` is a comment at the top.
/// Written atomically. Throws InputError naming the file and the element when an element of
/// `scaled` is not found in the document.
void writeScaledOsim(const std::string& inputOsim, const model::ModelSpec& scaled, const std::string& note,
                     const std::string& outputPath);

/// Writes `inputOsim` as an OpenSim 4 document (Version 40000), atomically: an OpenSim 3.x model's
/// joints moved out of its bodies into a JointSet with PhysicalOffsetFrames, ground as <Ground>,
/// inertia as one <inertia>, display geometry as <attached_geometry>, Function properties, body and
/// coordinate references as OpenSim 4 writes them, isDisabled as isEnforced/appliesForce; every
/// value as it was (osim_convert.cpp lists the rules). A 4.x file is written unchanged. `note` is
/// a comment at the top.
void writeOsimAsOpenSim4(const std::string& inputOsim, const std::string& note, const std::string& outputPath);

/// Writes the <MarkerSet> of the .osim `osimPath` as a MarkerSet document (OpenSim's
/// output_marker_file of the ScaleTool), atomically. Throws InputError when it has none.
void writeOsimMarkerSet(const std::string& osimPath, const std::string& outputPath);

}  // namespace myoknee::io
