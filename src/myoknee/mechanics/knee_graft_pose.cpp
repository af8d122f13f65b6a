// The knee graft's default pose (knee_graft.h, "Default pose"): the grafted joints' default
// coordinates reproduce the template's default pose, mapped.
#include "myoknee/error.h"
#include "myoknee/mechanics/knee_graft_detail.h"
#include "myoknee/model/joint_pose.h"
#include "myoknee/model/mesh_closest_point.h"
#include "myoknee/model/mesh_patch.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace myoknee::mechanics::detail {

namespace {

using model::ModelSpec;

struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Pose operator*(const Pose& o) const { return {R * o.R, R * o.p + p}; }
  Pose inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return R * x + p; }
};

std::vector<double> defaults(const ModelSpec& spec, const model::JointSpec& j) {
  std::vector<double> q;
  for (const auto& name : j.coordinates)
    for (const auto& c : spec.coordinates)
      if (c.name == name) q.push_back(c.defaultValue);
  return q;
}

// The pose of the child body in the parent body of a template joint at its default coordinates.
Pose templateChildInParent(const GraftContext& ctx, const model::JointSpec& j) {
  Pose F, M, J;
  ctx.resolve(j.parentFrame, F.R, F.p);
  ctx.resolve(j.childFrame, M.R, M.p);
  model::calcLinearJointPose(j, defaults(ctx.templ, j), J.R, J.p);
  return F * J * M.inverse();
}

Pose framePose(const ModelSpec& model, const std::string& name) {
  const auto f = std::find_if(model.frames.begin(), model.frames.end(), [&](const model::FrameSpec& x) { return x.name == name; });
  return {model::rotationFromBodyFixedXYZ(f->orientation), f->translation};
}

model::JointSpec& jointNamed(ModelSpec& model, const std::string& name) {
  return *std::find_if(model.joints.begin(), model.joints.end(), [&](const model::JointSpec& j) { return j.name == name; });
}

// Writes the joint's default coordinates for the child-in-parent body pose X.
void setJointDefaults(ModelSpec& model, const model::JointSpec& j, const Pose& X, const std::string& file) {
  const Pose J = framePose(model, j.parentFrame).inverse() * X * framePose(model, j.childFrame);
  const std::vector<double> q = model::solveJointCoordinates(j, J.R, J.p, file);
  for (size_t i = 0; i < q.size(); ++i)
    for (auto& c : model.coordinates)
      if (c.name == j.coordinates[i]) c.defaultValue = q[i];
}

// The template's tibiofemoral contact mesh on `body`, in that body's coordinates (unmirrored).
model::TriangleMesh tibiofemoralMeshOn(const GraftContext& ctx, const std::string& body) {
  const auto& contact = ctx.templ.contacts[static_cast<size_t>(ctx.knee.tibiofemoralContact)];
  for (const auto& m : ctx.templ.contactMeshes) {
    if ((m.name != contact.castingMesh && m.name != contact.targetMesh) || !m.mesh) continue;
    Pose F;
    if (ctx.resolve(m.frame, F.R, F.p) != body) continue;
    const Pose X = F * Pose{model::rotationFromBodyFixedXYZ(m.orientation), m.translation};
    return model::mapMesh(*m.mesh, X.R, X.p);
  }
  throw InputError(inputMessage(ctx.templ.file, "contact " + contact.name, "a mesh on " + body));
}

// Insert points this far (beyond the nearest) from the femoral component count as its contact region.
constexpr double kContactBand = 0.001;

}  // namespace

void setDefaultPose(GraftContext& ctx, ModelSpec& model) {
  const auto& tf = ctx.templ.joints[static_cast<size_t>(ctx.knee.tibiofemoralJoint)];
  const auto& pf = ctx.templ.joints[static_cast<size_t>(ctx.knee.patellofemoralJoint)];
  const BoneMap& femur = ctx.mapOf(ctx.knee.femur, "femur");
  const BoneMap& tibia = ctx.mapOf(ctx.knee.tibia, "tibia");
  // Tibia in femur: the template insert's contact region (its points within contactBand of the
  // femoral component at the template's default pose) where the template's default puts it.
  const Pose Xft = templateChildInParent(ctx, tf);
  const model::TriangleMesh femoral = tibiofemoralMeshOn(ctx, ctx.knee.femur), insert = tibiofemoralMeshOn(ctx, ctx.knee.tibia);
  const model::MeshClosestPoint closest(femoral);
  std::vector<double> gap(insert.vertices.size());
  double nearest = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < insert.vertices.size(); ++i) {
    const Eigen::Vector3d x = Xft.apply(insert.vertices[i]);
    const model::ClosestPoint c = closest.find(x);
    // Signed: negative where the insert point is inside the femoral component (penetration).
    gap[i] = c.distance * ((x - c.point).dot(closest.normal(c.triangle)) < 0 ? -1 : 1);
    nearest = std::min(nearest, gap[i]);
  }
  std::vector<Eigen::Vector3d> a, b;
  for (size_t i = 0; i < insert.vertices.size(); ++i) {
    if (gap[i] > nearest + kContactBand) continue;
    a.push_back(tibia.point(insert.vertices[i]));
    b.push_back(femur.point(Xft.apply(insert.vertices[i])));
  }
  ctx.report->poseFitPoints = static_cast<int>(a.size());
  const model::Similarity fit = model::fitSimilarity(a, b, false);
  double sum2 = 0, mx = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double d = (fit.apply(a[i]) - b[i]).norm();
    sum2 += d * d;
    mx = std::max(mx, d);
  }
  ctx.report->poseFitRms = a.empty() ? 0 : std::sqrt(sum2 / static_cast<double>(a.size()));
  ctx.report->poseFitMax = mx;
  setJointDefaults(model, jointNamed(model, ctx.rename(tf.name)), {fit.R, fit.t}, ctx.templ.file);
  // Patella in femur: the template's default, mapped by the femur (its own frame mirrored).
  const Pose Xfp = templateChildInParent(ctx, pf);
  setJointDefaults(model, jointNamed(model, ctx.rename(pf.name)), {femur.rotation(Xfp.R), femur.point(Xfp.p)}, ctx.templ.file);
  // A default outside the coordinate's range (the template's) is an error.
  for (auto& c : model.coordinates) {
    if (c.joint != ctx.rename(tf.name) && c.joint != ctx.rename(pf.name)) continue;
    if (c.defaultValue < c.rangeMin || c.defaultValue > c.rangeMax)
      throw InputError(inputMessage(ctx.templ.file, "coordinate " + c.name,
                                    fmt::format("a grafted default pose within the coordinate's range [{}, {}] (got {})", c.rangeMin, c.rangeMax,
                                                c.defaultValue)));
  }
}

}  // namespace myoknee::mechanics::detail
