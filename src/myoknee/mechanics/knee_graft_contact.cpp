// The knee graft's contact stage (knee_graft.h, "Contact surfaces"): the subject's implants as
// contact meshes on the target's femur and tibia, the template's patellar button on the grafted
// patella, and the template's two contact pairs between them.
#include "myoknee/error.h"
#include "myoknee/mechanics/knee_graft_detail.h"
#include "myoknee/model/mesh_patch.h"

#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <set>

namespace myoknee::mechanics::detail {

namespace {

using model::GraftedElement;
using model::ModelSpec;
using model::TriangleMesh;

// The template mesh in its body, mapped by the bone's similarity (and mirror): implants are rigid
// bodies, so the shaft correction does not apply to them.
TriangleMesh templateMeshOnTarget(const GraftContext& ctx, const model::ContactMeshSpec& m, const BoneMap& map) {
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  ctx.resolve(m.frame, R, p);
  const Eigen::Matrix3d Rm = R * model::rotationFromBodyFixedXYZ(m.orientation);
  const Eigen::Vector3d pm = R * m.translation + p;
  const Eigen::Matrix3d M = map.mirror ? model::sagittalMirror() : Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d A = map.S.scale * map.S.R * M;
  return model::mapMesh(*m.mesh, A * Rm, A * pm + map.S.t);
}

// A mesh given in the target body, expressed in the frame (R, p) of that body.
TriangleMesh inFrame(const TriangleMesh& body, const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  return model::mapMesh(body, R.transpose(), -(R.transpose() * p));
}

bool isCasting(const ModelSpec& spec, const std::string& mesh) {
  return std::any_of(spec.contacts.begin(), spec.contacts.end(), [&](const model::ContactForceSpec& c) { return c.castingMesh == mesh; });
}

// The frame the new contact mesh sits on: the subject implant's pose, or the template's mesh frame
// mapped (the patella). Replaces a target frame of the same name.
model::FrameSpec contactFrame(GraftContext& ctx, ModelSpec& model, const model::ContactMeshSpec& m, const GraftImplant* implant,
                              const BoneMap& map) {
  const std::string last = m.frame.find('/') == std::string::npos ? m.name + "_frame" : m.frame.substr(m.frame.rfind('/') + 1);
  model::FrameSpec f;
  if (implant) {
    f.name = "/bodyset/" + map.targetBody + "/" + last;
    f.parent = map.targetBody;
    f.translation = implant->translation;
    f.orientation = implant->orientation;
  } else {
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    ctx.resolve(m.frame, R, p);
    f.name = "/bodyset/" + map.targetBody + "/" + last;
    f.parent = map.targetBody;
    f.translation = map.point(R * m.translation + p);
    f.orientation = model::bodyFixedXYZFromRotation(map.rotation(R * model::rotationFromBodyFixedXYZ(m.orientation)));
  }
  const auto old = std::find_if(model.frames.begin(), model.frames.end(), [&](const model::FrameSpec& x) { return x.name == f.name; });
  if (old != model.frames.end()) {
    model.frames.erase(old);
    ctx.out->removedFrames.push_back(f.name);
  }
  return f;
}

std::shared_ptr<const TriangleMesh> share(TriangleMesh m) { return std::make_shared<const TriangleMesh>(std::move(m)); }

// One template contact mesh re-made on the target.
void graftContactMesh(GraftContext& ctx, ModelSpec& model, const model::ContactMeshSpec& m) {
  if (!m.mesh)
    throw InputError(inputMessage(ctx.templ.file, "contact mesh " + m.name,
                                  fmt::format("its mesh file '{}' (not found beside the template or in its Geometry folder)", m.meshFile)));
  if (m.useVariableThickness)
    throw InputError(inputMessage(ctx.templ.file, "contact mesh " + m.name, "a uniform thickness (variable thickness is not grafted)"));
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  const std::string body = ctx.resolve(m.frame, R, p);
  const BoneMap& map = ctx.mapOf(body, "contact mesh " + m.name);
  const GraftImplant* implant = body == ctx.knee.femur   ? &ctx.options.femoralComponent
                                : body == ctx.knee.tibia ? &ctx.options.tibialInsert
                                : ctx.options.patellarButton.given() ? &ctx.options.patellarButton
                                                                     : nullptr;
  const bool onBone = body == ctx.knee.femur || body == ctx.knee.tibia;
  model::FrameSpec frame = contactFrame(ctx, model, m, onBone ? implant : nullptr, map);
  const Eigen::Matrix3d Rf = model::rotationFromBodyFixedXYZ(frame.orientation);
  const Eigen::Vector3d pf = frame.translation;
  const std::string name = ctx.uniqueName(m.name, model.contactMeshes, "contact mesh");
  const std::string prefix = ctx.options.meshPrefix + "_" + name;
  GraftPatchReport report;
  report.mesh = name;
  TriangleMesh patch;
  if (onBone) {
    const TriangleMesh subject = model::mapMesh(implant->mesh, Rf, pf);
    TriangleMesh registered = templateMeshOnTarget(ctx, m, map);
    if (isCasting(ctx.templ, m.name)) {
      const model::MeshClosestPoint surface(subject);
      const model::ProjectionReport pr = model::projectOntoMesh(registered, surface);
      report.how = "template projected";
      report.projectionMean = pr.meanDistance;
      report.projectionMax = pr.maxDistance;
      patch = inFrame(registered, Rf, pf);
    } else {
      const model::MeshClosestPoint reference(registered);
      patch = inFrame(model::selectFacesNear(subject, reference, ctx.options.patchDistance, ctx.options.patchNormalCosine).patch, Rf, pf);
      report.how = "subject faces";
    }
    // The whole implant, for display.
    ctx.out->meshFiles.push_back({prefix + "_implant.stl", share(implant->mesh)});
    frame.meshFiles = {prefix + "_implant.stl"};
  } else if (implant) {
    patch = implant->mesh;
    report.how = "subject patch";
  } else {
    // The template's mesh in its own frame, mirrored and scaled like the patella.
    const Eigen::Matrix3d A = map.S.scale * (map.mirror ? model::sagittalMirror() : Eigen::Matrix3d::Identity());
    patch = model::mapMesh(*m.mesh, A, Eigen::Vector3d::Zero());
    report.how = "template";
  }
  if (patch.triangles.empty())
    throw InputError(inputMessage(implant ? implant->file : ctx.templ.file, "",
                                  "an implant surface near the template's " + m.name + " patch (none of its faces was kept)"));
  report.triangles = static_cast<int>(patch.triangles.size());
  report.boundaryEdges = model::countBoundaryEdges(patch);
  report.area = model::meshArea(patch);
  ctx.report->patches.push_back(report);
  if (!onBone) frame.meshFiles = {prefix + ".stl"};
  model.frames.push_back(frame);
  ctx.out->added.push_back({GraftedElement::Kind::Frame, m.frame, frame.name, frame.parent, ""});
  model::ContactMeshSpec cm = m;
  cm.name = name;
  ctx.meshNames[m.name] = cm.name;
  cm.frame = frame.name;
  cm.translation.setZero();
  cm.orientation.setZero();
  cm.meshFile = prefix + ".stl";
  cm.mesh = share(std::move(patch));
  cm.meshFound = true;
  cm.source = {};
  ctx.out->meshFiles.push_back({cm.meshFile, cm.mesh});
  model.contactMeshes.push_back(cm);
  ctx.out->added.push_back({GraftedElement::Kind::ContactMesh, m.name, cm.name, "", ""});
}

}  // namespace

void addContact(GraftContext& ctx, ModelSpec& model) {
  std::vector<int> pairs{ctx.knee.tibiofemoralContact};
  if (ctx.knee.patellofemoralContact >= 0) pairs.push_back(ctx.knee.patellofemoralContact);
  std::set<std::string> done;
  for (int k : pairs) {
    const auto& c = ctx.templ.contacts[static_cast<size_t>(k)];
    for (const std::string* name : {&c.targetMesh, &c.castingMesh}) {
      if (!done.insert(*name).second) continue;
      const auto m = std::find_if(ctx.templ.contactMeshes.begin(), ctx.templ.contactMeshes.end(),
                                  [&](const model::ContactMeshSpec& x) { return x.name == *name; });
      graftContactMesh(ctx, model, *m);
    }
    model::ContactForceSpec n = c;
    n.name = ctx.uniqueName(c.name, model.contacts, "contact");
    n.targetMesh = ctx.meshNames.at(c.targetMesh);
    n.castingMesh = ctx.meshNames.at(c.castingMesh);
    n.source = {};
    model.contacts.push_back(n);
    ctx.out->added.push_back({GraftedElement::Kind::ContactForce, c.name, n.name, "", ""});
  }
}

}  // namespace myoknee::mechanics::detail
