// The knee graft's lengths (knee_graft.h): ligament slack lengths at the template's reference
// strains, tendon slack lengths of the re-attached muscles.
#include "myoknee/error.h"
#include "myoknee/mechanics/knee_graft_detail.h"
#include "myoknee/model/data.h"
#include "myoknee/model/frame_resolver.h"
#include "myoknee/model/realize.h"
#include "myoknee/muscle/path.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <memory>

namespace myoknee::mechanics::detail {

namespace {

using model::ModelSpec;

// A model without contact at its default pose (couplers applied), with `set` overriding defaults.
struct PosedModel {
  std::unique_ptr<const model::Model> model;
  std::unique_ptr<model::Data> data;
  PosedModel(const ModelSpec& spec, const std::map<std::string, double>& set = {}) {
    model = model::compile(spec, model::CompileOptions::withoutContact());
    data = std::make_unique<model::Data>(*model);
    for (const auto& [name, value] : set) data->q[model->requireCoordinate(name, spec.file).value] = value;
    model::applyCouplers(*model, data->q);
    model::calcPositionKinematics(*model, *data);
  }
  double length(const model::GeometryPath& path) {
    muscle::calcPathState(*model, *data, path, false, data->pathState);
    return data->pathState.length;
  }
  double ligamentLength(const std::string& name) {
    for (const auto& l : model->ligaments())
      if (l.name == name) return length(l.path);
    return 0;
  }
  double muscleLength(const std::string& name) {
    for (const auto& m : model->muscles())
      if (m.name == name) return length(m.path);
    return 0;
  }
  /// Pose of body b in body a.
  SimTK::Transform pose(const std::string& a, const std::string& b) const {
    const auto& matter = model->matter();
    const SimTK::Transform X_GA = matter.getMobilizedBody(model->body(model->requireBody(a, "graft")).mobod).getBodyTransform(data->state);
    const SimTK::Transform X_GB = matter.getMobilizedBody(model->body(model->requireBody(b, "graft")).mobod).getBodyTransform(data->state);
    return ~X_GA * X_GB;
  }
};

}  // namespace

void setLigamentSlackLengths(GraftContext& ctx, ModelSpec& model) {
  PosedModel templ(ctx.templ);
  PosedModel graft(model);
  KneeGraftReport& report = *ctx.report;
  report.ligaments.clear();
  report.templateLength.clear();
  report.graftLength.clear();
  report.templateSlack.clear();
  report.graftSlack.clear();
  // l0' = l0 · l'(q0')/l(q0): the template's strain at its default pose kept at the graft's.
  for (auto& l : model.ligaments) {
    const auto t = std::find_if(ctx.templ.ligaments.begin(), ctx.templ.ligaments.end(),
                                [&](const model::LigamentSpec& x) { return ctx.rename(x.name) == l.name; });
    if (t == ctx.templ.ligaments.end()) continue;
    const double lt = templ.ligamentLength(t->name), lg = graft.ligamentLength(l.name);
    if (!(lt > 0 && lg > 0)) throw InputError(inputMessage(ctx.templ.file, "ligament " + t->name, "a path of positive length at the default pose"));
    l.slackLength = t->slackLength * (lg / lt);
    report.ligaments.push_back(l.name);
    report.templateLength.push_back(lt);
    report.graftLength.push_back(lg);
    report.templateSlack.push_back(t->slackLength);
    report.graftSlack.push_back(l.slackLength);
  }
}

void setMuscleLengthsAndMarkers(GraftContext& ctx, ModelSpec& model) {
  if (ctx.out->reattachedMuscles.empty() && ctx.out->movedMarkers.empty()) return;
  PosedModel graft(model);
  // The reference pose: the target with its knee at the grafted default flexion (the knee joint's
  // first coordinate; couplers applied), the graft at its default pose.
  const auto& knee = ctx.target.joints[static_cast<size_t>(ctx.targetKneeJoint)];
  const std::string flexion = ctx.rename(ctx.knee.flexion);
  double graftFlexion = 0;
  for (const auto& c : model.coordinates)
    if (c.name == flexion) graftFlexion = c.defaultValue;
  PosedModel target(ctx.target, {{knee.coordinates.front(), graftFlexion}});
  // Patella markers keep their place in the femur: X_pNew,pOld = X_f,pNew⁻¹ · X_f,pOld.
  if (!ctx.out->movedMarkers.empty()) {
    const SimTK::Transform X = ~graft.pose(ctx.femur, ctx.patella) * target.pose(ctx.femur, ctx.targetPatella);
    const model::FrameResolver frames(ctx.target);
    for (auto& m : model.markers) {
      if (std::find(ctx.out->movedMarkers.begin(), ctx.out->movedMarkers.end(), m.name) == ctx.out->movedMarkers.end()) continue;
      const model::ResolvedFrame f = frames.resolve(m.frame, "marker " + m.name);
      const SimTK::Vec3 p = X * (f.X_BF * SimTK::Vec3(m.location[0], m.location[1], m.location[2]));
      m.frame = ctx.patella;
      m.location = {p[0], p[1], p[2]};
    }
  }
  // Re-attached muscles: the length their path lost at the reference pose comes off the tendon.
  for (auto& r : ctx.out->reattachedMuscles) {
    r.oldLength = target.muscleLength(r.name);
    r.newLength = graft.muscleLength(r.name);
    r.newTendonSlackLength = r.oldTendonSlackLength - (r.oldLength - r.newLength);
    if (!(r.newTendonSlackLength > 0))
      throw InputError(inputMessage(ctx.target.file, "muscle " + r.name,
                                    fmt::format("a tendon longer than the path it loses on the grafted patella ({:.4f} m shorter; tendon "
                                                "slack length {:.4f} m)", r.oldLength - r.newLength, r.oldTendonSlackLength)));
    for (auto& m : model.muscles)
      if (m.name == r.name) m.parameters.tendonSlackLength = r.newTendonSlackLength;
  }
}

}  // namespace myoknee::mechanics::detail
