// The knee graft's element stage (knee_graft.h): the template's patella, joints, coordinates,
// wrap objects, ligaments and springs mapped onto the target's bodies.
#include "myoknee/error.h"
#include "myoknee/mechanics/knee_graft_detail.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>

namespace myoknee::mechanics::detail {

namespace {

using model::GraftedElement;
using model::ModelSpec;

// The patella body: the template's, mirrored (products of inertia with z change sign) and scaled.
model::BodySpec graftPatella(const GraftContext& ctx) {
  const auto it = std::find_if(ctx.templ.bodies.begin(), ctx.templ.bodies.end(),
                               [&](const model::BodySpec& b) { return b.name == ctx.knee.patella; });
  model::BodySpec b = *it;
  const BoneMap& map = ctx.mapOf(ctx.knee.patella, "body " + b.name);
  b.name = ctx.patella;
  b.massCenter = map.point(b.massCenter);
  const double s2 = map.scale() * map.scale();
  for (double& v : b.inertia) v *= s2;
  if (ctx.mirror) b.inertia[4] = -b.inertia[4], b.inertia[5] = -b.inertia[5];  // Ixz, Iyz
  b.meshFiles.clear();
  b.source = {};
  return b;
}

// A template frame re-made on the target body its body maps to, named `name`.
model::FrameSpec graftFrame(const GraftContext& ctx, const std::string& templateFrame, const std::string& name) {
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  const std::string body = ctx.resolve(templateFrame, R, p);
  const BoneMap& map = ctx.mapOf(body, "frame " + templateFrame);
  model::FrameSpec f;
  f.name = name;
  f.parent = map.targetBody;
  f.translation = map.point(p);
  f.orientation = model::bodyFixedXYZFromRotation(map.rotation(R));
  return f;
}

std::string lastPart(const std::string& path) { return path.substr(path.rfind('/') + 1); }

// A template joint with its two frames and coordinates, renamed and with mirrored axes
// (rotation axes a → −M·a, translation axes b → M·b keep each coordinate's value for the
// mirrored pose: knee_flex about z unchanged, add/rot and tz change the axis sign).
model::JointSpec graftJoint(GraftContext& ctx, ModelSpec& model, const model::JointSpec& tj,
                            std::map<std::string, model::CoordinateSpec>& coords, const std::string& replaces) {
  model::JointSpec j = tj;
  j.name = ctx.rename(tj.name);
  j.source = {};
  const std::string base = "/jointset/" + j.name + "/";
  for (std::string* frame : {&j.parentFrame, &j.childFrame}) {
    const std::string name = base + ctx.rename(lastPart(*frame));
    model.frames.push_back(graftFrame(ctx, *frame, name));
    ctx.out->added.push_back({GraftedElement::Kind::Frame, *frame, name, model.frames.back().parent, ""});
    *frame = name;
  }
  for (auto& c : j.coordinates) c = ctx.rename(c);
  for (int i = 0; i < 6; ++i) {
    auto& a = j.axes[static_cast<size_t>(i)];
    for (auto& c : a.coordinates) c = ctx.rename(c);
    if (ctx.mirror) a.axis = i < 3 ? Eigen::Vector3d(-a.axis[0], -a.axis[1], a.axis[2]) : Eigen::Vector3d(a.axis[0], a.axis[1], -a.axis[2]);
  }
  for (const auto& c : ctx.templ.coordinates)
    if (c.joint == tj.name) {
      model::CoordinateSpec n = c;
      n.name = ctx.rename(c.name);
      n.joint = j.name;
      coords[n.name] = n;
    }
  ctx.out->added.push_back({GraftedElement::Kind::Joint, tj.name, j.name, "", replaces});
  return j;
}

// The coordinates in joint order: the target's kept, the grafted joints' new ones.
void rebuildCoordinates(ModelSpec& model, const std::map<std::string, model::CoordinateSpec>& added) {
  std::map<std::string, model::CoordinateSpec> existing;
  for (const auto& c : model.coordinates) existing[c.name] = c;
  model.coordinates.clear();
  for (const auto& j : model.joints)
    for (const auto& name : j.coordinates) {
      const auto a = added.find(name);
      model.coordinates.push_back(a != added.end() ? a->second : existing.at(name));
    }
}

// A mapped point of a template path.
model::PathPointSpec graftPoint(const GraftContext& ctx, const model::PathPointSpec& p, const std::string& owner) {
  if (p.kind == model::PathPointSpec::Kind::Moving)
    throw InputError(inputMessage(ctx.templ.file, owner + " point " + p.name, "a fixed or conditional path point (moving points are not grafted)"));
  model::PathPointSpec out = p;
  Eigen::Matrix3d R;
  Eigen::Vector3d o;
  const std::string body = ctx.resolve(p.frame, R, o);
  const BoneMap& map = ctx.mapOf(body, owner + " point " + p.name);
  out.name = ctx.rename(p.name);
  out.frame = map.targetBody;
  out.location = map.point(R * p.location + o);
  if (!out.coordinate.empty()) out.coordinate = ctx.rename(out.coordinate);
  return out;
}

}  // namespace

std::string graftWrapObject(GraftContext& ctx, ModelSpec& model, const std::string& templateName) {
  const std::string name = ctx.rename(templateName);
  for (const auto& a : ctx.out->added)
    if (a.kind == GraftedElement::Kind::WrapObject && a.name == name) return name;
  const auto it = std::find_if(ctx.templ.wrapObjects.begin(), ctx.templ.wrapObjects.end(),
                               [&](const model::WrapObjectSpec& w) { return w.name == templateName; });
  if (it == ctx.templ.wrapObjects.end()) throw InputError(inputMessage(ctx.templ.file, "", "a wrap object '" + templateName + "'"));
  Eigen::Matrix3d R;
  Eigen::Vector3d o;
  const std::string body = ctx.resolve(it->frame, R, o);
  const BoneMap& map = ctx.mapOf(body, "wrap object " + templateName);
  model::WrapObjectSpec w = *it;
  w.name = name;
  w.frame = map.targetBody;
  w.translation = map.point(R * it->translation + o);
  w.xyzBodyRotation = model::bodyFixedXYZFromRotation(map.rotation(R * model::rotationFromBodyFixedXYZ(it->xyzBodyRotation)));
  const double s = map.scale();
  w.dimensions *= s;
  w.radius *= s;
  w.length *= s;
  w.innerRadius *= s;
  w.outerRadius *= s;
  // The new local frame is the mirror of the old with z flipped back: ±z quadrants swap.
  if (ctx.mirror && (w.quadrant == "+z" || w.quadrant == "-z")) w.quadrant = w.quadrant == "+z" ? "-z" : "+z";
  // A target object of the same name (the knee's own, as in DM onto DM) is replaced.
  const auto old = std::find_if(model.wrapObjects.begin(), model.wrapObjects.end(), [&](const model::WrapObjectSpec& x) { return x.name == name; });
  if (old != model.wrapObjects.end()) {
    model.wrapObjects.erase(old);
    ctx.out->removedWrapObjects.push_back(name);
  }
  model.wrapObjects.push_back(w);
  ctx.out->added.push_back({GraftedElement::Kind::WrapObject, templateName, name, w.frame, ""});
  return name;
}

model::PathSpec graftPath(GraftContext& ctx, ModelSpec& model, const model::PathSpec& path, const std::string& owner) {
  model::PathSpec out;
  for (const auto& p : path.points) out.points.push_back(graftPoint(ctx, p, owner));
  for (const auto& w : path.wraps) {
    model::PathWrapSpec pw = w;
    pw.wrapObject = graftWrapObject(ctx, model, w.wrapObject);
    out.wraps.push_back(pw);
  }
  return out;
}

void addTemplateKnee(GraftContext& ctx, ModelSpec& model) {
  auto& added = ctx.out->added;
  // The patella, in place of the target's (or after the tibia).
  const model::BodySpec patella = graftPatella(ctx);
  auto at = std::find_if(model.bodies.begin(), model.bodies.end(), [&](const model::BodySpec& b) {
    return b.name == (ctx.targetPatella.empty() ? ctx.tibia : ctx.targetPatella);
  });
  if (ctx.targetPatella.empty()) model.bodies.insert(at + 1, patella);
  else *at = patella;
  added.push_back({GraftedElement::Kind::Body, ctx.knee.patella, ctx.patella, "", ctx.targetPatella});
  // The joints, in place of the target's knee and patella joints.
  std::map<std::string, model::CoordinateSpec> coords;
  const auto& tf = ctx.templ.joints[static_cast<size_t>(ctx.knee.tibiofemoralJoint)];
  const auto& pf = ctx.templ.joints[static_cast<size_t>(ctx.knee.patellofemoralJoint)];
  const std::string kneeName = ctx.target.joints[static_cast<size_t>(ctx.targetKneeJoint)].name;
  const std::string patellaJoint = ctx.targetPatellaJoint >= 0 ? ctx.target.joints[static_cast<size_t>(ctx.targetPatellaJoint)].name : "";
  const model::JointSpec tfNew = graftJoint(ctx, model, tf, coords, kneeName);
  const model::JointSpec pfNew = graftJoint(ctx, model, pf, coords, patellaJoint);
  std::vector<model::JointSpec> joints;
  for (const auto& j : model.joints) {
    if (j.name == kneeName) {
      joints.push_back(tfNew);
      if (patellaJoint.empty()) joints.push_back(pfNew);
    } else if (j.name == patellaJoint) joints.push_back(pfNew);
    else joints.push_back(j);
  }
  model.joints = joints;
  rebuildCoordinates(model, coords);
  // Ligaments (with their wrap objects) and springs.
  for (const auto& l : ctx.templ.ligaments) {
    model::LigamentSpec n = l;
    n.name = ctx.uniqueName(l.name, model.ligaments, "ligament");
    n.source = {};
    n.path = graftPath(ctx, model, l.path, "ligament " + l.name);
    model.ligaments.push_back(n);
    added.push_back({GraftedElement::Kind::Ligament, l.name, n.name, "", ""});
  }
  for (const auto& s : ctx.templ.springs) {
    if (!coords.count(ctx.rename(s.coordinate))) continue;
    model::SpringGeneralizedForceSpec n = s;
    n.name = ctx.uniqueName(s.name, model.springs, "spring");
    n.coordinate = ctx.rename(s.coordinate);
    model.springs.push_back(n);
    added.push_back({GraftedElement::Kind::Spring, s.name, n.name, "", ""});
  }
  // Reserves on the target's knee flexion now drive the grafted flexion.
  const auto& targetKnee = ctx.target.joints[static_cast<size_t>(ctx.targetKneeJoint)];
  for (auto& a : model.actuators) {
    if (std::find(targetKnee.coordinates.begin(), targetKnee.coordinates.end(), a.coordinate) == targetKnee.coordinates.end()) continue;
    const std::string flexion = ctx.rename(ctx.knee.flexion);
    ctx.out->renamedCoordinates.push_back({a.coordinate, flexion});
    a.coordinate = flexion;
  }
}

}  // namespace myoknee::mechanics::detail
