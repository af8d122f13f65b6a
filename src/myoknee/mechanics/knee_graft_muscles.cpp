// The knee graft's muscle stage (knee_graft.h, "Muscles"): target muscles inserted on the target's
// patella are re-attached to the grafted patella where the template's muscles of the same name
// insert, with the template's wraps.
#include "myoknee/error.h"
#include "myoknee/mechanics/knee_graft_detail.h"

#include <fmt/format.h>

#include <algorithm>
#include <set>

namespace myoknee::mechanics::detail {

namespace {

// Index of the first point of `path` on `body` (frames resolved in `frames`), −1 when none.
int firstPointOn(const model::FrameResolver& frames, const model::PathSpec& path, const std::string& body, const std::string& owner) {
  for (size_t i = 0; i < path.points.size(); ++i)
    if (frames.resolve(path.points[i].frame, owner).body == body) return static_cast<int>(i);
  return -1;
}

}  // namespace

void reattachMuscles(GraftContext& ctx, model::ModelSpec& model) {
  if (ctx.targetPatella.empty()) return;
  const model::FrameResolver targetFrames(ctx.target);
  std::set<std::string> reattached;
  for (auto& m : model.muscles) {
    const std::string owner = "muscle " + m.name;
    const int first = firstPointOn(targetFrames, m.path, ctx.targetPatella, owner);
    if (first < 0) continue;
    const std::string templateName = sideName(m.name, ctx.to, ctx.from);
    const auto t = std::find_if(ctx.templ.muscles.begin(), ctx.templ.muscles.end(),
                                [&](const model::MuscleSpec& x) { return x.name == templateName; });
    const int templateFirst = t == ctx.templ.muscles.end() ? -1 : firstPointOn(ctx.templateFrames, t->path, ctx.knee.patella, owner);
    if (templateFirst < 0)
      throw InputError(inputMessage(ctx.target.file, owner,
                                    fmt::format("a muscle of the template named '{}' inserting on its patella {} (the target's inserts on "
                                                "{}, which the graft replaces)", templateName, ctx.knee.patella, ctx.targetPatella)));
    // The target's points up to the patella, then the template's from its patella on.
    model::PathSpec tail;
    tail.points.assign(t->path.points.begin() + templateFirst, t->path.points.end());
    tail.wraps = t->path.wraps;
    const model::PathSpec mapped = graftPath(ctx, model, tail, "muscle " + t->name);
    model::PathSpec path;
    path.points.assign(m.path.points.begin(), m.path.points.begin() + first);
    path.points.insert(path.points.end(), mapped.points.begin(), mapped.points.end());
    // Wrap ranges count the template's points: shift them onto the new path.
    const int shift = first - templateFirst;
    for (auto w : mapped.wraps) {
      if (w.rangeBegin > 0) w.rangeBegin = std::max(1, w.rangeBegin + shift);
      if (w.rangeEnd > 0) w.rangeEnd = std::max(1, w.rangeEnd + shift);
      path.wraps.push_back(w);
    }
    m.path = path;
    model::ReattachedMuscle r;
    r.name = m.name;
    r.templateMuscle = t->name;
    r.oldTendonSlackLength = m.parameters.tendonSlackLength;
    ctx.out->reattachedMuscles.push_back(r);
    reattached.insert(m.name);
  }
  // A wrap object the graft replaced or removed must not be left to another target path.
  std::set<std::string> gone(ctx.out->removedWrapObjects.begin(), ctx.out->removedWrapObjects.end());
  const auto check = [&](const model::PathSpec& path, const std::string& owner) {
    for (const auto& w : path.wraps)
      if (gone.count(w.wrapObject))
        throw InputError(inputMessage(ctx.target.file, owner,
                                      fmt::format("no wrap over '{}', which the graft replaces with the template's knee", w.wrapObject)));
  };
  for (const auto& m : model.muscles)
    if (!reattached.count(m.name)) check(m.path, "muscle " + m.name);
  for (const auto& l : model.ligaments)
    if (std::none_of(ctx.out->added.begin(), ctx.out->added.end(), [&](const model::GraftedElement& a) { return a.name == l.name; }))
      check(l.path, "ligament " + l.name);
}

}  // namespace myoknee::mechanics::detail
