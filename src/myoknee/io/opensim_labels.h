// The column names OpenSim gives the quantities myoknee writes and reads back, in one place: the
// stages work by CoordinateId and muscle index, and only the file edges name columns.
#pragma once

#include "myoknee/model/spec.h"

#include <string>

namespace myoknee::io {

/// The inverse-dynamics column of a coordinate, as OpenSim's InverseDynamicsTool names it:
/// `<coordinate>_moment` for a Rotational coordinate, `<coordinate>_force` for Translational and
/// Coupled ones (OpenSim 4's rule: a coordinate that drives an axis through anything but a
/// LinearFunction of slope ±1 is Coupled, e.g. lenhart2015's knee_flex_l).
inline std::string generalizedForceLabel(const std::string& coordinate, model::MotionType motion) {
  return coordinate + (motion == model::MotionType::Rotational ? "_moment" : "_force");
}

}  // namespace myoknee::io
