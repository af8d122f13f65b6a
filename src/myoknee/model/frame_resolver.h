// Internal to model/: resolving a spec's frame names (bodies, ground, offset frames through their
// parents) to a body and the pose in it. Used by compile() and by FrameTable.
#pragma once

#include "myoknee/error.h"
#include "myoknee/model/spec.h"

#include <Simbody.h>
#include <fmt/format.h>

#include <map>
#include <set>
#include <string>

namespace myoknee::model {

/// OpenSim's orientation convention: body-fixed x-y-z rotation sequence.
inline SimTK::Rotation bodyFixedXYZ(const Vec3& a) {
  return SimTK::Rotation(SimTK::BodyRotationSequence, a[0], SimTK::XAxis, a[1], SimTK::YAxis, a[2], SimTK::ZAxis);
}

/// Where a named frame sits: on which body, and its pose in that body (X_BF).
struct ResolvedFrame {
  std::string body;
  SimTK::Transform X_BF;
};

class FrameResolver {
 public:
  explicit FrameResolver(const ModelSpec& spec) : spec_(spec) {
    bodies_.insert("ground");
    for (const auto& b : spec.bodies) bodies_.insert(b.name);
    for (const auto& f : spec.frames) frames_[f.name] = &f;
  }

  /// Throws InputError naming `context` for an unknown name or a cycle of frames.
  ResolvedFrame resolve(const std::string& name, const std::string& context, int depth = 0) const {
    if (bodies_.count(name)) return {name, SimTK::Transform()};
    auto it = frames_.find(name);
    if (it == frames_.end())
      throw InputError(inputMessage(spec_.file, context, fmt::format("unknown frame or body '{}'", name)));
    if (depth > 64)
      throw InputError(inputMessage(spec_.file, context, fmt::format("frame '{}' is part of a cycle of frames", name)));
    const FrameSpec& f = *it->second;
    ResolvedFrame parent = resolve(f.parent, context, depth + 1);
    const SimTK::Transform X_PF(bodyFixedXYZ(f.orientation), SimTK::Vec3(f.translation[0], f.translation[1], f.translation[2]));
    return {parent.body, parent.X_BF * X_PF};
  }

 private:
  const ModelSpec& spec_;
  std::set<std::string> bodies_;
  std::map<std::string, const FrameSpec*> frames_;
};

}  // namespace myoknee::model
