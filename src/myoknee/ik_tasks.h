// Inverse kinematics' tasks: the markers to track and the coordinates to hold, with their weights,
// as an IKTaskSet of an OpenSim setup file gives them. A core data type, below every layer: io/
// reads them (io/ik_settings.h: readIKSettings / readIKTaskSet), mechanics/ builds its IK problem
// from them (mechanics/inverse_kinematics.h) without including a reader.
#pragma once

#include <string>
#include <vector>

namespace myoknee {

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

}  // namespace myoknee
