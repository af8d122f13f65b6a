#include "myoknee/model/frame_table.h"

#include "myoknee/error.h"
#include "myoknee/model/frame_resolver.h"

#include <fmt/format.h>

namespace myoknee::model {

namespace {
std::string leaf(const std::string& name) { return name.substr(name.find_last_of('/') + 1); }
}  // namespace

FrameTable::FrameTable(const Model& model) : modelName_(model.name()) {
  auto add = [&](const std::string& name, BodyId body, const SimTK::Transform& X_BF, const std::vector<std::string>& aliases) {
    for (const std::string& a : aliases) index_.emplace(a, frames_.size());
    frames_.push_back(Frame{name, body, X_BF});
  };
  add("ground", BodyId{0}, SimTK::Transform(), {"ground", "/ground"});
  for (int b = 1; b < model.numBodies(); ++b) {
    const std::string& name = model.bodies()[static_cast<size_t>(b)].name;
    add(name, BodyId{b}, SimTK::Transform(), {name, "/bodyset/" + name});
  }
  const FrameResolver resolver(model.spec());
  for (const auto& fs : model.spec().frames) {
    if (index_.count(fs.name)) continue;
    try {
      const ResolvedFrame r = resolver.resolve(fs.name, fmt::format("frame '{}'", fs.name));
      add(fs.name, *model.findBody(r.body), r.X_BF, {fs.name});
    } catch (const InputError& e) {
      warnings_.push_back(fmt::format("frame '{}' left out of the frame table: {}", fs.name, e.what()));
    }
  }
}

std::optional<Frame> FrameTable::find(const std::string& name) const {
  auto it = index_.find(name);
  if (it == index_.end()) return std::nullopt;
  return frames_[it->second];
}

const Frame& FrameTable::require(const std::string& name, const std::string& context) const {
  auto it = index_.find(name);
  if (it != index_.end()) return frames_[it->second];
  std::string like;
  for (const auto& f : frames_)
    if (leaf(f.name) == leaf(name)) like += (like.empty() ? "" : ", ") + f.name;
  throw InputError(inputMessage(context, "", fmt::format("frame '{}' does not exist in model '{}'{}", name, modelName_,
                                                         like.empty() ? " (frames are ground, body names and offset-frame paths such as "
                                                                        "/bodyset/femur_r/femur_implant)"
                                                                      : " (did you mean " + like + "?)")));
}

}  // namespace myoknee::model
