// Which coordinates an inDegrees=yes coordinates file holds in degrees: OpenSim 4 and OpenSim 3.x
// answer differently for a coordinate a 3.x model declares rotational while its joint makes it
// Coupled (GC5's knee_angle_r_beta drives rotations and translations through splines).
#pragma once

#include "myoknee/io/table.h"
#include "myoknee/model/spec.h"

namespace myoknee::io {

enum class DegreesRule {
  OpenSim4,  ///< Rotational coordinates of OpenSim 4's derived type; Coupled ones unconverted
  OpenSim3,  ///< coordinates declared rotational (motion_type, default rotational)
};

/// The header key myoknee writes (`coordinateDegreesRule=OpenSim4` or `OpenSim3`).
inline constexpr const char* kDegreesRuleKey = "coordinateDegreesRule";

/// The rule a table follows: its coordinateDegreesRule key; without one, OpenSim 3.x's when
/// the header holds 3.x's "Angles are in degrees." line (ps/ik, earlier myoknee files), else
/// OpenSim 4's. Throws InputError naming the file for an unknown key value.
DegreesRule degreesRule(const Table& table);

/// Marks a table as following OpenSim 4's rule: the key and a comment saying what it means.
void markOpenSim4DegreesRule(Table& table);

/// Whether a coordinate's column is in degrees in an inDegrees=yes file under `rule`.
inline bool inDegreesUnder(DegreesRule rule, model::MotionType declared, model::MotionType opensim4) {
  return (rule == DegreesRule::OpenSim4 ? opensim4 : declared) == model::MotionType::Rotational;
}

}  // namespace myoknee::io
