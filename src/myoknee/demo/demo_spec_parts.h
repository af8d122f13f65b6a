// Internal to demo/: small builders of spec parts shared by the demo leg and its 12-DoF knee.
#pragma once

#include "myoknee/model/spec.h"

#include <algorithm>
#include <array>
#include <string>

namespace myoknee::demo::detail {

using model::FunctionSpec;
using model::Vec3;

inline model::BodySpec body(const std::string& name, double mass, Vec3 com, std::array<double, 6> inertia) {
  model::BodySpec b;
  b.name = name;
  b.mass = mass;
  b.massCenter = com;
  b.inertia = inertia;
  return b;
}

inline model::CoordinateSpec coordinate(const std::string& name, const std::string& joint, model::MotionType type,
                                 double lo, double hi) {
  model::CoordinateSpec c;
  c.name = name;
  c.joint = joint;
  c.motionType = type;
  c.rangeMin = lo;
  c.rangeMax = hi;
  c.clamped = true;
  return c;
}

/// A CustomJoint whose axes are the unit axes given, each driven by one coordinate (or none).
inline model::JointSpec customJoint(const std::string& name, const std::string& parent, const std::string& child,
                             const std::array<std::string, 6>& coords, const std::array<Vec3, 6>& axes) {
  model::JointSpec j;
  j.name = name;
  j.type = model::JointType::Custom;
  j.parentFrame = parent;
  j.childFrame = child;
  for (int a = 0; a < 6; ++a) {
    j.axes[a].axis = axes[a];
    if (!coords[a].empty()) {
      j.axes[a].coordinates = {coords[a]};
      j.axes[a].function = FunctionSpec::linear(1.0, 0.0);
      if (std::find(j.coordinates.begin(), j.coordinates.end(), coords[a]) == j.coordinates.end())
        j.coordinates.push_back(coords[a]);
    }
  }
  return j;
}

inline model::FrameSpec frame(const std::string& name, const std::string& parent, Vec3 translation) {
  model::FrameSpec f;
  f.name = name;
  f.parent = parent;
  f.translation = translation;
  return f;
}

}  // namespace myoknee::demo::detail
