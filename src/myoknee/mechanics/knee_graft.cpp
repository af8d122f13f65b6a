// The knee graft (knee_graft.h): finding the knees, removing the target's, and the stages in order.
#include "myoknee/mechanics/knee_graft.h"

#include "myoknee/model/knee_side.h"

#include "myoknee/error.h"
#include "myoknee/mechanics/knee_graft_detail.h"
#include "myoknee/model/joint_pose.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <sstream>

namespace myoknee::mechanics {

using model::ModelSpec;

std::string normaliseSide(const std::string& side) { return model::sideSuffix(model::parseKneeSide(side)); }

std::string sideName(const std::string& name, const std::string& from, const std::string& to) {
  if (from == to) return name;
  std::string out, token;
  std::istringstream in(name);
  bool first = true;
  while (std::getline(in, token, '_')) {
    out += (first ? "" : "_") + (token == from ? to : token);
    first = false;
  }
  if (!name.empty() && name.back() == '_') out += '_';
  return out;
}

namespace {

// The body a frame of `spec` sits on.
std::string bodyOfFrame(const model::FrameResolver& frames, const std::string& frame, const std::string& context) {
  return frames.resolve(frame, context).body;
}

bool hasBody(const ModelSpec& spec, const std::string& name) {
  return std::any_of(spec.bodies.begin(), spec.bodies.end(), [&](const model::BodySpec& b) { return b.name == name; });
}

// The contact pair between meshes on bodies a and b, −1 when none.
int contactBetween(const ModelSpec& spec, const model::FrameResolver& frames, const std::string& a, const std::string& b) {
  for (size_t k = 0; k < spec.contacts.size(); ++k) {
    std::string bodies[2];
    for (int m = 0; m < 2; ++m) {
      const std::string& mesh = m == 0 ? spec.contacts[k].targetMesh : spec.contacts[k].castingMesh;
      for (const auto& cm : spec.contactMeshes)
        if (cm.name == mesh) bodies[m] = bodyOfFrame(frames, cm.frame, "contact mesh " + cm.name);
    }
    if ((bodies[0] == a && bodies[1] == b) || (bodies[0] == b && bodies[1] == a)) return static_cast<int>(k);
  }
  return -1;
}

// The knee of one side, or nothing.
bool findKnee(const ModelSpec& spec, const model::FrameResolver& frames, const std::string& side, TwelveDofKnee& knee) {
  knee = {};
  knee.side = side;
  knee.femur = "femur_" + side;
  knee.tibia = "tibia_" + side;
  if (!hasBody(spec, knee.femur) || !hasBody(spec, knee.tibia)) return false;
  for (size_t j = 0; j < spec.joints.size(); ++j) {
    const auto& joint = spec.joints[j];
    if (!model::isLinearSixDofJoint(joint)) continue;
    const std::string parent = bodyOfFrame(frames, joint.parentFrame, "joint " + joint.name);
    const std::string child = bodyOfFrame(frames, joint.childFrame, "joint " + joint.name);
    if (parent != knee.femur) continue;
    if (child == knee.tibia) knee.tibiofemoralJoint = static_cast<int>(j);
    else if (child != knee.femur) {
      knee.patellofemoralJoint = static_cast<int>(j);
      knee.patella = child;
    }
  }
  if (knee.tibiofemoralJoint < 0 || knee.patellofemoralJoint < 0) return false;
  knee.tibiofemoralContact = contactBetween(spec, frames, knee.femur, knee.tibia);
  knee.patellofemoralContact = contactBetween(spec, frames, knee.femur, knee.patella);
  // Flexion: the coordinate of the rotation axis nearest z (the knee's flexion axis in OpenSim).
  const auto& tf = spec.joints[static_cast<size_t>(knee.tibiofemoralJoint)];
  double best = -1;
  for (int i = 0; i < 3; ++i) {
    const double c = std::abs(tf.axes[static_cast<size_t>(i)].axis.normalized()[2]);
    if (c > best) best = c, knee.flexion = tf.axes[static_cast<size_t>(i)].coordinates.front();
  }
  return true;
}

}  // namespace

TwelveDofKnee findTwelveDofKnee(const ModelSpec& spec, const std::string& side) {
  const model::FrameResolver frames(spec);
  TwelveDofKnee knee;
  if (!side.empty()) {
    const std::string s = normaliseSide(side);
    if (findKnee(spec, frames, s, knee)) return knee;
    throw InputError(inputMessage(spec.file, "", fmt::format("a 12-DoF knee on side '{}': bodies femur_{}, tibia_{} and a patella, "
                                                             "with 6-DoF CustomJoints (six coordinates on linear functions) "
                                                             "femur→tibia and femur→patella", s, s, s)));
  }
  std::vector<TwelveDofKnee> found;
  for (const char* s : {"r", "l"})
    if (findKnee(spec, frames, s, knee)) found.push_back(knee);
  if (found.size() == 1) return found.front();
  throw InputError(inputMessage(spec.file, "",
                                found.empty() ? "a 12-DoF knee (femur_r/tibia_r or femur_l/tibia_l with 6-DoF tibiofemoral and "
                                                "patellofemoral CustomJoints, six coordinates on linear functions each)"
                                              : "one 12-DoF knee (the model has both; name the side)"));
}

namespace {

// Moves the items of `items` for which `removed` holds out of it, their names appended to
// `removedNames` (in the items' order); the others stay, in their order.
template <class T, class Removed>
void removeWhere(std::vector<T>& items, std::vector<std::string>& removedNames, Removed removed) {
  std::vector<T> kept;
  for (auto& item : items) {
    if (removed(static_cast<const T&>(item))) removedNames.push_back(item.name);
    else kept.push_back(std::move(item));
  }
  items = std::move(kept);
}

// Everything of the target's knee that the template's replaces (knee_graft.h): its joints and
// their coordinates, couplers on those, the patella body and what hangs on it, the knee's own
// ligaments, springs and contacts.
void removeTargetKnee(detail::GraftContext& ctx, ModelSpec& model) {
  model::KneeGraftSpec& out = *ctx.out;
  const model::FrameResolver frames(ctx.target);
  std::set<std::string> joints, coords, kneeBodies{ctx.tibia};
  if (!ctx.targetPatella.empty()) kneeBodies.insert(ctx.targetPatella);
  for (int j : {ctx.targetKneeJoint, ctx.targetPatellaJoint})
    if (j >= 0) {
      joints.insert(ctx.target.joints[static_cast<size_t>(j)].name);
      for (const auto& c : ctx.target.joints[static_cast<size_t>(j)].coordinates) coords.insert(c);
    }
  out.removedJoints.assign(joints.begin(), joints.end());
  out.removedCoordinates.assign(coords.begin(), coords.end());
  // Couplers on the removed coordinates.
  removeWhere(model.couplers, out.removedCouplers, [&](const model::CouplerConstraintSpec& c) {
    bool touches = coords.count(c.dependentCoordinate) > 0;
    for (const auto& i : c.independentCoordinates) touches = touches || coords.count(i) > 0;
    return touches;
  });
  // Ligaments with a point on the tibia or patella, springs on removed coordinates, contacts with a
  // mesh on the knee's bodies (and those meshes).
  removeWhere(model.ligaments, out.removedLigaments, [&](const model::LigamentSpec& l) {
    bool knee = false;
    for (const auto& p : l.path.points) knee = knee || kneeBodies.count(bodyOfFrame(frames, p.frame, "ligament " + l.name)) > 0;
    return knee;
  });
  removeWhere(model.springs, out.removedSprings,
              [&](const model::SpringGeneralizedForceSpec& s) { return coords.count(s.coordinate) > 0; });
  std::set<std::string> meshes;
  for (const auto& m : model.contactMeshes) {
    const std::string body = bodyOfFrame(frames, m.frame, "contact mesh " + m.name);
    if (body == ctx.femur || kneeBodies.count(body)) meshes.insert(m.name);
  }
  removeWhere(model.contacts, out.removedContacts, [&](const model::ContactForceSpec& c) {
    return meshes.count(c.targetMesh) > 0 || meshes.count(c.castingMesh) > 0;
  });
  removeWhere(model.contactMeshes, out.removedContactMeshes,
              [&](const model::ContactMeshSpec& m) { return meshes.count(m.name) > 0; });
  // The removed joints' frames and the patella's frames, markers and wrap objects.
  removeWhere(model.frames, out.removedFrames, [&](const model::FrameSpec& f) {
    const std::string body = bodyOfFrame(frames, f.name, "frame " + f.name);
    bool gone = !ctx.targetPatella.empty() && body == ctx.targetPatella;
    for (const auto& j : joints) gone = gone || f.name.rfind("/jointset/" + j + "/", 0) == 0;
    return gone;
  });
  for (const auto& m : model.markers)
    if (!ctx.targetPatella.empty() && bodyOfFrame(frames, m.frame, "marker " + m.name) == ctx.targetPatella) out.movedMarkers.push_back(m.name);
  removeWhere(model.wrapObjects, out.removedWrapObjects, [&](const model::WrapObjectSpec& w) {
    return !ctx.targetPatella.empty() && bodyOfFrame(frames, w.frame, "wrap object " + w.name) == ctx.targetPatella;
  });
}

// The target's femur, tibia, knee joint and patella (and its joint) for the side asked.
void findTargetKnee(detail::GraftContext& ctx) {
  const ModelSpec& target = ctx.target;
  ctx.femur = "femur_" + ctx.to;
  ctx.tibia = "tibia_" + ctx.to;
  for (const auto& b : {ctx.femur, ctx.tibia})
    if (!hasBody(target, b))
      throw InputError(inputMessage(target.file, "BodySet", fmt::format("a body '{}' for the {} knee (--side)", b, ctx.to == "l" ? "left" : "right")));
  const model::FrameResolver frames(target);
  for (size_t j = 0; j < target.joints.size(); ++j) {
    const auto& joint = target.joints[j];
    const std::string parent = bodyOfFrame(frames, joint.parentFrame, "joint " + joint.name);
    const std::string child = bodyOfFrame(frames, joint.childFrame, "joint " + joint.name);
    if (parent == ctx.femur && child == ctx.tibia) ctx.targetKneeJoint = static_cast<int>(j);
    else if (parent == ctx.femur && child == "patella_" + ctx.to) {
      ctx.targetPatellaJoint = static_cast<int>(j);
      ctx.targetPatella = child;
    }
  }
  if (ctx.targetKneeJoint < 0)
    throw InputError(inputMessage(target.file, "JointSet", fmt::format("a joint from {} to {} (the knee to replace)", ctx.femur, ctx.tibia)));
  ctx.patella = "patella_" + ctx.to;
  // Nothing else may hang on the patella (it is replaced by the template's).
  for (const auto& joint : target.joints)
    if (!ctx.targetPatella.empty() && bodyOfFrame(frames, joint.parentFrame, "joint " + joint.name) == ctx.targetPatella)
      throw InputError(inputMessage(target.file, "joint " + joint.name, "no joint hanging on " + ctx.targetPatella + " (it is replaced)"));
}

}  // namespace

KneeGraft graftKnee(const ModelSpec& templ, const ModelSpec& target, const KneeGraftOptions& options) {
  KneeGraft graft;
  model::KneeGraftSpec& out = graft.spec;
  detail::GraftContext ctx(templ, target, options);
  ctx.out = &out;
  ctx.report = &graft.report;
  ctx.knee = findTwelveDofKnee(templ, "");
  ctx.from = ctx.knee.side;
  ctx.to = normaliseSide(options.side);
  ctx.mirror = ctx.from != ctx.to;
  if (!options.femoralComponent.given() || !options.tibialInsert.given())
    throw InputError(inputMessage(options.femoralComponent.given() ? options.tibialInsert.file : options.femoralComponent.file, "",
                                  "a femoral component and a tibial insert mesh with triangles"));
  findTargetKnee(ctx);
  out.templateFile = templ.file;
  out.targetFile = target.file;
  out.templateSide = ctx.from;
  out.targetSide = ctx.to;
  out.replacedBody = ctx.targetPatella;

  detail::registerBones(ctx);
  out.model = target;
  removeTargetKnee(ctx, out.model);
  detail::addTemplateKnee(ctx, out.model);
  detail::reattachMuscles(ctx, out.model);
  detail::addContact(ctx, out.model);
  detail::setDefaultPose(ctx, out.model);
  detail::setLigamentSlackLengths(ctx, out.model);
  detail::setMuscleLengthsAndMarkers(ctx, out.model);
  out.model.warnings.clear();
  return graft;
}

namespace detail {

Eigen::Matrix3d toEigen(const SimTK::Rotation& R) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = R[i][j];
  return m;
}

Eigen::Vector3d toEigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }

Eigen::Vector3d BoneMap::point(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d m = mirrored(p);
  Eigen::Vector3d out = S.apply(m);
  if (shaftCorrection) {
    const Eigen::Vector3d axis = far - knee;
    const double w = std::clamp((m - knee).dot(axis) / axis.squaredNorm(), 0.0, 1.0);
    out += w * delta;
  }
  return out;
}

Eigen::Matrix3d BoneMap::rotation(const Eigen::Matrix3d& R) const { return S.R * (mirror ? model::mirrorRotation(R) : R); }

const BoneMap& GraftContext::mapOf(const std::string& templateBody, const std::string& what) const {
  const auto it = maps.find(templateBody);
  if (it == maps.end())
    throw InputError(inputMessage(templ.file, what,
                                  fmt::format("a point on the femur, tibia, patella or the femur's parent body (not on '{}'): "
                                              "the graft maps only those", templateBody)));
  return it->second;
}

std::string GraftContext::resolve(const std::string& frame, Eigen::Matrix3d& R, Eigen::Vector3d& p) const {
  const model::ResolvedFrame r = templateFrames.resolve(frame, "frame " + frame);
  R = toEigen(r.X_BF.R());
  p = toEigen(r.X_BF.p());
  return r.body;
}

}  // namespace detail

}  // namespace myoknee::mechanics
