// The model's named frames, resolved once: ground, every body's own frame and every
// PhysicalOffsetFrame of the spec, each with its body and X_BF, its pose in the body frame. Built
// from a compiled Model before any per-frame loop; outputs that name frames (frame poses, the
// frame pressure maps are posed in) look names up here once and keep the Frame.
#pragma once

#include "myoknee/model/model.h"

#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace myoknee::model {

struct Frame {
  std::string name;  ///< ground, a body name or a FrameSpec name (an OpenSim component path)
  BodyId body;
  SimTK::Transform X_BF;
};

class FrameTable {
 public:
  /// Ground, the bodies in order (also under /bodyset/<body>; ground also as /ground), then the
  /// spec's frames. A frame the spec hangs on nothing is left out and named in warnings().
  explicit FrameTable(const Model& model);

  const std::vector<Frame>& frames() const { return frames_; }
  std::optional<Frame> find(const std::string& name) const;
  /// As find, but throws InputError naming `context` and the frames with the same last path element.
  const Frame& require(const std::string& name, const std::string& context) const;
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  std::string modelName_;
  std::vector<Frame> frames_;
  std::unordered_map<std::string, size_t> index_;
  std::vector<std::string> warnings_;
};

}  // namespace myoknee::model
