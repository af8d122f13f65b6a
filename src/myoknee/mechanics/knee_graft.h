// Grafting a template's 12-DoF knee (OpenSim JAM's knee_r + pf_r: 6-DoF tibiofemoral and 6-DoF
// patellofemoral joints, the patella, Blankevoort ligaments, SpringGeneralizedForces, Smith2018
// contact) onto a target model's femur and tibia, with the subject's own implant meshes as the
// contact surfaces (`myoknee graft-knee`, issue 26).
//
// Registration (everything in body-local coordinates; template content first mirrored across
// the sagittal plane, M = diag(1, 1, −1), when the sides differ — frames as M·R·M, points as M·p,
// triangles re-wound):
//  * femur and tibia: the template's tibiofemoral contact patch on that bone is registered onto
//    the subject's implant placed in the target bone (ICP with a uniform scale, model/mesh_icp.h),
//    giving S (p ↦ s·R·p + t) per bone. PS's femoral component is DM's design at 1.051×, its
//    insert DM's insert: S is what carries DM's knee onto PS's implant.
//  * bone lengths: S holds at the knee; along the shaft a point is moved by w·δ, where δ takes
//    the template's far joint centre (hip centre on the femur, ankle centre on the tibia) mapped
//    by S onto the target's, and w ∈ [0, 1] is the point's fraction of the way from the knee
//    joint centre to that far centre (projected on the line between them). So ligaments near the
//    knee follow the implant and the ITB's proximal femoral point follows the femur's length.
//  * patella: its own content is mirrored and scaled by `patellaScale` about its origin; where it
//    sits follows the femur (the patellofemoral joint frame is mapped by the femur's S).
//  * the pelvis (ITB_r's origin): relative to the hip joint centre, scaled by the ratio of the
//    femur lengths (hip centre to knee centre).
// Default pose: the tibia's pose in the femur that best puts the template insert's contact
// region (its vertices within 1 mm of the nearest to the femoral component at the template's
// default pose), mapped by the tibia's map, onto where the template's default pose puts it,
// mapped by the femur's map (least squares, fitSimilarity without scale): the subject's condyles
// rest on the insert where the template's do. The patella's pose in the femur is the template
// default's, mapped. Joint coordinates from those poses (model/joint_pose.h).
// Ligament slack lengths: the template's reference strains at the mapped geometry,
// l0' = l0 · l'(q0')/l(q0) (each ligament keeps its strain of the template's default pose, q0,
// at the grafted default pose, q0').
// Contact surfaces: a casting mesh (the insert, the patellar button) keeps the template's
// triangulation, mapped and projected onto the subject's implant surface (uniform triangles, as
// ray casting from it wants); a target mesh (the femoral component) is the subject's own faces
// lying within `patchDistance` of the mapped template patch with agreeing normals (its largest
// connected piece). Without a subject mesh (the patellar button), the template's mesh, mapped.
// Muscles: target muscles with points on the target's patella (Rajagopal's quadriceps, whose path
// runs on through the patella to the tibia) end on the grafted patella at the template muscle's
// patella points (the template's patellar tendon is ligaments), with the template muscle's wraps;
// their tendon slack length drops by the length their path lost at the reference pose (full
// extension: the grafted default flexion), so the fibre length there is kept.
#pragma once

#include "myoknee/model/knee_graft_spec.h"
#include "myoknee/model/mesh_icp.h"
#include "myoknee/model/similarity.h"
#include "myoknee/model/spec.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace myoknee::mechanics {

/// A subject's implant component: its mesh in its own (CAD) frame, in metres, and the pose of
/// that frame in the target body (a PhysicalOffsetFrame: translation [m], body-fixed x-y-z [rad]).
struct GraftImplant {
  model::TriangleMesh mesh;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero(), orientation = Eigen::Vector3d::Zero();
  std::string file;  ///< where it was read from (messages)
  bool given() const { return !mesh.triangles.empty(); }
};

struct KneeGraftOptions {
  std::string side;  ///< the target knee: "l" or "r" (also "left", "right")
  GraftImplant femoralComponent, tibialInsert;
  /// Optional: a patellar button patch, in the template button's frame (after the mirror); else
  /// the template's button.
  GraftImplant patellarButton;
  double patellaScale = 1;  ///< the template patella's size on the target
  bool boneLengthCorrection = true;
  model::IcpOptions icp;  ///< maxDistance etc.; withScale is set per bone
  double patchDistance = 0.003;       ///< [m] subject faces kept within this of the template patch
  double patchNormalCosine = 0.5;     ///< and with normals agreeing at least this much
  std::string meshPrefix = "graft";   ///< written meshes: <prefix>_<mesh name>.stl
};

/// The registration of one bone (template, mirrored → target).
struct BoneRegistration {
  std::string templateBody, targetBody;
  model::Similarity transform;
  model::IcpResult icp;
  Eigen::Vector3d farShift = Eigen::Vector3d::Zero();  ///< δ at the far joint centre [m]
  double templateLength = 0, targetLength = 0;         ///< knee centre to far centre [m]
};

/// One contact surface as made.
struct GraftPatchReport {
  std::string mesh, how;   ///< how: "subject faces", "template projected", "template"
  int triangles = 0, boundaryEdges = 0;
  double area = 0;                              ///< [m²]
  double projectionMean = 0, projectionMax = 0; ///< [m] (projected casting meshes)
};

struct KneeGraftReport {
  BoneRegistration femur, tibia;
  std::vector<GraftPatchReport> patches;
  /// The template default pose fit: its points (the insert's contact region) and their residual [m].
  int poseFitPoints = 0;
  double poseFitRms = 0, poseFitMax = 0;
  /// Ligament lengths at the default poses (template, graft) and slack lengths [m], per ligament.
  std::vector<std::string> ligaments;
  std::vector<double> templateLength, graftLength, templateSlack, graftSlack;
};

struct KneeGraft {
  model::KneeGraftSpec spec;
  KneeGraftReport report;
};

/// The template's 12-DoF knee: its tibiofemoral and patellofemoral joints (linear 6-DoF
/// CustomJoints, model/joint_pose.h) and the bodies and contacts around them.
struct TwelveDofKnee {
  std::string side;  ///< "r" or "l"
  int tibiofemoralJoint = -1, patellofemoralJoint = -1;  ///< indices into spec.joints
  std::string femur, tibia, patella;                      ///< body names
  int tibiofemoralContact = -1, patellofemoralContact = -1;  ///< indices into spec.contacts (−1: none)
  std::string flexion;  ///< the tibiofemoral coordinate on the rotation axis nearest the joint frame's z
};

/// Finds the 12-DoF knee of `side` ("r"/"l"; "" = the only one) in a spec: bodies femur_<s>,
/// tibia_<s>, a linear 6-DoF joint between them and one between the femur and a third body (the
/// patella). Throws InputError naming the file when there is none (or, for "", more than one).
TwelveDofKnee findTwelveDofKnee(const model::ModelSpec& spec, const std::string& side);

/// Grafts the template's knee onto the target (see the top of this file). Throws InputError for
/// a template without a 12-DoF knee, a target without femur_<side>/tibia_<side>, a missing
/// implant mesh, a template contact mesh whose file was not found, or template ligaments on
/// bodies the registration does not map.
KneeGraft graftKnee(const model::ModelSpec& templ, const model::ModelSpec& target, const KneeGraftOptions& options);

/// "l" or "r" from "l", "left", "r", "right" (case-insensitive); throws InputError otherwise.
std::string normaliseSide(const std::string& side);

/// `name` with every '_'-separated token equal to `from` replaced by `to` (knee_flex_r → knee_flex_l,
/// femur_r_offset → femur_l_offset; MCLd1 unchanged).
std::string sideName(const std::string& name, const std::string& from, const std::string& to);

}  // namespace myoknee::mechanics
