// OpenSim model files (.osim, OpenSim 3.x and 4.x documents, Version 30000–40600).
#pragma once

#include "myoknee/model/spec.h"

#include <string>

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

}  // namespace myoknee::io
