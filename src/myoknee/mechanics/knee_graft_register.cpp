// The knee graft's registration stage (knee_graft.h, "Registration"): the template's implant
// patches onto the subject's implants by ICP, the shaft correction, the patella and pelvis maps.
#include "myoknee/error.h"
#include "myoknee/mechanics/knee_graft_detail.h"
#include "myoknee/model/mesh_patch.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <fmt/format.h>

#include <algorithm>
#include <limits>

namespace myoknee::mechanics::detail {

namespace {

using model::ModelSpec;

// A template contact mesh's triangle centroids and outward normals in its body, mirrored.
struct SurfaceSample {
  std::vector<Eigen::Vector3d> points, normals;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;  ///< every vertex's box
};

SurfaceSample sampleTemplateMesh(const GraftContext& ctx, const model::ContactMeshSpec& m, size_t maxPoints) {
  if (!m.mesh)
    throw InputError(inputMessage(ctx.templ.file, "contact mesh " + m.name,
                                  fmt::format("its mesh file '{}' (not found beside the template or in its Geometry folder)", m.meshFile)));
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  ctx.resolve(m.frame, R, p);
  const Eigen::Matrix3d Rm = R * model::rotationFromBodyFixedXYZ(m.orientation);
  const Eigen::Vector3d pm = R * m.translation + p;
  const size_t n = m.mesh->triangles.size();
  const size_t stride = std::max<size_t>(1, (n + maxPoints - 1) / maxPoints);
  SurfaceSample s;
  const Eigen::Vector3d mirror = ctx.mirror ? Eigen::Vector3d(1, 1, -1) : Eigen::Vector3d(1, 1, 1);
  for (const auto& v : m.mesh->vertices) {
    const Eigen::Vector3d q = mirror.cwiseProduct(Rm * v + pm);
    s.lo = s.lo.cwiseMin(q);
    s.hi = s.hi.cwiseMax(q);
  }
  for (size_t i = 0; i < n; i += stride) {
    const auto& t = m.mesh->triangles[i];
    const Eigen::Vector3d& a = m.mesh->vertices[static_cast<size_t>(t[0])];
    const Eigen::Vector3d& b = m.mesh->vertices[static_cast<size_t>(t[1])];
    const Eigen::Vector3d& c = m.mesh->vertices[static_cast<size_t>(t[2])];
    const Eigen::Vector3d normal = (b - a).cross(c - a);
    if (!(normal.norm() > 0)) continue;
    s.points.push_back(mirror.cwiseProduct(Rm * ((a + b + c) / 3) + pm));
    s.normals.push_back(mirror.cwiseProduct(Rm * normal.normalized()));
  }
  return s;
}

// The subject's implant in its target body (metres).
model::TriangleMesh implantInBody(const GraftImplant& implant) {
  return model::mapMesh(implant.mesh, model::rotationFromBodyFixedXYZ(implant.orientation), implant.translation);
}

Eigen::Vector3d boxCentre(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (lo + hi) / 2;
}

// The mesh of the template's tibiofemoral contact pair that sits on `body`.
const model::ContactMeshSpec& kneeMeshOn(const GraftContext& ctx, const std::string& body) {
  const auto& c = ctx.templ.contacts[static_cast<size_t>(ctx.knee.tibiofemoralContact)];
  for (const auto& m : ctx.templ.contactMeshes) {
    if (m.name != c.targetMesh && m.name != c.castingMesh) continue;
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    if (ctx.resolve(m.frame, R, p) == body) return m;
  }
  throw InputError(inputMessage(ctx.templ.file, "contact " + c.name, "one mesh on " + body));
}

// ICP of the template's patch on `templateBody` onto the subject's implant.
void registerBone(GraftContext& ctx, const std::string& templateBody, const GraftImplant& implant, const std::string& targetBody,
                  BoneRegistration& report) {
  const SurfaceSample s = sampleTemplateMesh(ctx, kneeMeshOn(ctx, templateBody), 4000);
  const model::TriangleMesh subject = implantInBody(implant);
  const model::MeshClosestPoint closest(subject);
  model::Similarity initial;
  // Both in bone frames of one convention: start from the boxes' centres matched.
  initial.t = boxCentre(subject.vertices) - (s.lo + s.hi) / 2;
  model::IcpOptions icp = ctx.options.icp;
  icp.withScale = true;
  report.templateBody = templateBody;
  report.targetBody = targetBody;
  report.icp = model::registerPointsToMesh(s.points, s.normals, closest, initial, icp);
  report.transform = report.icp.transform;
  if (!report.icp.converged)
    throw InputError(inputMessage(implant.file, "",
                                  fmt::format("a mesh the template's {} patch registers onto (ICP did not converge in {} iterations; "
                                              "mean distance {:.2f} mm)", templateBody, report.icp.iterations, 1e3 * report.icp.meanDistance)));
  BoneMap map;
  map.S = report.transform;
  map.mirror = ctx.mirror;
  map.targetBody = targetBody;
  ctx.maps[templateBody] = map;
}

// The joint centre at the far end of a bone in its own coordinates: the child frame of the joint
// whose child is the bone (hip), or the parent frame of a joint hanging on it (ankle), skipping
// `skipJoint`. False when there is none.
bool farJointCentre(const ModelSpec& spec, const std::string& bone, bool proximal, const std::vector<std::string>& skip,
                    Eigen::Vector3d& centre, std::string* otherBody = nullptr, Eigen::Vector3d* otherCentre = nullptr) {
  const model::FrameResolver frames(spec);
  for (const auto& j : spec.joints) {
    if (std::find(skip.begin(), skip.end(), j.name) != skip.end()) continue;
    const model::ResolvedFrame parent = frames.resolve(j.parentFrame, "joint " + j.name);
    const model::ResolvedFrame child = frames.resolve(j.childFrame, "joint " + j.name);
    const model::ResolvedFrame& here = proximal ? child : parent;
    if (here.body != bone) continue;
    centre = toEigen(here.X_BF.p());
    if (otherBody) *otherBody = (proximal ? parent : child).body;
    if (otherCentre) *otherCentre = toEigen((proximal ? parent : child).X_BF.p());
    return true;
  }
  return false;
}

// The shaft correction of one bone (knee_graft.h: w·δ between the knee and the far joint centre).
void addShaftCorrection(GraftContext& ctx, const std::string& templateBone, const std::string& targetBone, bool proximal,
                        BoneRegistration& report) {
  BoneMap& map = ctx.maps[templateBone];
  const auto& tfT = ctx.templ.joints[static_cast<size_t>(ctx.knee.tibiofemoralJoint)];
  const auto& tfS = ctx.target.joints[static_cast<size_t>(ctx.targetKneeJoint)];
  const std::vector<std::string> skipT{tfT.name, ctx.templ.joints[static_cast<size_t>(ctx.knee.patellofemoralJoint)].name};
  std::vector<std::string> skipS{tfS.name};
  if (ctx.targetPatellaJoint >= 0) skipS.push_back(ctx.target.joints[static_cast<size_t>(ctx.targetPatellaJoint)].name);
  Eigen::Vector3d farT, farS;
  if (!farJointCentre(ctx.templ, templateBone, proximal, skipT, farT) || !farJointCentre(ctx.target, targetBone, proximal, skipS, farS)) return;
  Eigen::Matrix3d R;
  Eigen::Vector3d knee;
  ctx.resolve(proximal ? tfT.parentFrame : tfT.childFrame, R, knee);
  map.knee = map.mirrored(knee);
  map.far = map.mirrored(farT);
  if (!((map.far - map.knee).norm() > 1e-3)) return;
  map.delta = farS - map.S.apply(map.far);
  map.shaftCorrection = ctx.options.boneLengthCorrection;
  report.farShift = map.shaftCorrection ? map.delta : Eigen::Vector3d::Zero();
  report.templateLength = (map.far - map.knee).norm();
  report.targetLength = (farS - map.S.apply(map.knee)).norm();
}

}  // namespace

void registerBones(GraftContext& ctx) {
  if (ctx.knee.tibiofemoralContact < 0)
    throw InputError(inputMessage(ctx.templ.file, "ForceSet",
                                  "a Smith2018ArticularContactForce between meshes on " + ctx.knee.femur + " and " + ctx.knee.tibia));
  KneeGraftReport& report = *ctx.report;
  registerBone(ctx, ctx.knee.femur, ctx.options.femoralComponent, ctx.femur, report.femur);
  registerBone(ctx, ctx.knee.tibia, ctx.options.tibialInsert, ctx.tibia, report.tibia);
  addShaftCorrection(ctx, ctx.knee.femur, ctx.femur, true, report.femur);
  addShaftCorrection(ctx, ctx.knee.tibia, ctx.tibia, false, report.tibia);
  // Patella: mirrored, scaled about its origin; it sits where the femur's map puts its joint frame.
  BoneMap patella;
  patella.S.scale = ctx.options.patellaScale;
  patella.mirror = ctx.mirror;
  patella.targetBody = ctx.patella;
  ctx.maps[ctx.knee.patella] = patella;
  // The femur's parent (the pelvis): about the hip centre, scaled by the femur lengths.
  std::string parentT, parentS;
  Eigen::Vector3d hipT, hipS, unused;
  if (farJointCentre(ctx.templ, ctx.knee.femur, true, {}, unused, &parentT, &hipT) &&
      farJointCentre(ctx.target, ctx.femur, true, {}, unused, &parentS, &hipS) && parentT == parentS) {
    BoneMap pelvis;
    pelvis.mirror = ctx.mirror;
    const double k = report.femur.templateLength > 0 ? report.femur.targetLength / report.femur.templateLength : 1.0;
    pelvis.S.scale = k;
    pelvis.S.t = hipS - k * pelvis.mirrored(hipT);
    pelvis.targetBody = parentS;
    ctx.maps[parentT] = pelvis;
  }
}

}  // namespace myoknee::mechanics::detail
