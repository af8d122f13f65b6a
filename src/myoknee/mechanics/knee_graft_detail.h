// Internal to the knee graft (knee_graft*.cpp): the per-bone maps and the state the graft's
// stages share. Not installed.
#pragma once

#include "myoknee/error.h"
#include "myoknee/mechanics/knee_graft.h"
#include "myoknee/model/frame_resolver.h"

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace myoknee::mechanics::detail {

/// Template body coordinates → target body coordinates: the mirror (when the sides differ), a
/// similarity S, and the bone-length shift w·δ along the shaft (knee_graft.h).
struct BoneMap {
  model::Similarity S;
  bool mirror = false;
  bool shaftCorrection = false;
  Eigen::Vector3d knee = Eigen::Vector3d::Zero(), far = Eigen::Vector3d::Zero();  ///< template (mirrored) [m]
  Eigen::Vector3d delta = Eigen::Vector3d::Zero();
  std::string targetBody;

  Eigen::Vector3d mirrored(const Eigen::Vector3d& p) const { return mirror ? Eigen::Vector3d(p[0], p[1], -p[2]) : p; }
  /// A point of the template body in the target body.
  Eigen::Vector3d point(const Eigen::Vector3d& p) const;
  /// A frame's orientation in the template body, in the target body (S.R · M·R·M).
  Eigen::Matrix3d rotation(const Eigen::Matrix3d& R) const;
  double scale() const { return S.scale; }
};

/// The shared state of one graft.
struct GraftContext {
  GraftContext(const model::ModelSpec& t, const model::ModelSpec& g, const KneeGraftOptions& o)
      : templ(t), target(g), options(o), templateFrames(t) {}
  const model::ModelSpec& templ;
  const model::ModelSpec& target;
  const KneeGraftOptions& options;
  model::FrameResolver templateFrames;
  TwelveDofKnee knee;               ///< the template's
  std::string from, to;             ///< template and target side ("r"/"l")
  bool mirror = false;
  std::string femur, tibia, patella;  ///< target body names (patella: the grafted one)
  int targetKneeJoint = -1, targetPatellaJoint = -1;  ///< indices into target.joints (−1: none)
  std::string targetPatella;          ///< the target body replaced ("" when it had none)
  std::map<std::string, BoneMap> maps;  ///< by template body name
  /// Template contact mesh name → where the graft put it (frame on the target body).
  model::KneeGraftSpec* out = nullptr;
  KneeGraftReport* report = nullptr;

  const BoneMap& mapOf(const std::string& templateBody, const std::string& what) const;
  /// Pose of a template frame in its body (R, p) and the body's name.
  std::string resolve(const std::string& frame, Eigen::Matrix3d& R, Eigen::Vector3d& p) const;
  std::string rename(const std::string& name) const { return sideName(name, from, to); }
  /// rename(name), or with "_<side>" appended when a different element of `list` already has that
  /// name (a name without a side, e.g. DM's MCLd1, grafted onto the other knee of a model that
  /// has one); throws InputError when that clashes too.
  template <class T>
  std::string uniqueName(const std::string& name, const std::vector<T>& list, const char* what) const {
    const auto taken = [&](const std::string& n) {
      for (const auto& x : list)
        if (x.name == n) return true;
      return false;
    };
    std::string n = rename(name);
    if (taken(n)) n += "_" + to;
    if (taken(n)) throw InputError(inputMessage(target.file, what + std::string(" ") + n, "a name the grafted knee can take (it is taken)"));
    return n;
  }
  std::map<std::string, std::string> meshNames;  ///< template contact mesh → grafted
};

Eigen::Matrix3d toEigen(const SimTK::Rotation& R);
Eigen::Vector3d toEigen(const SimTK::Vec3& v);

/// Stage: the femur and tibia registrations onto the subject's implants, the patella and pelvis
/// maps (knee_graft_register.cpp). Fills ctx.maps and report.femur/tibia.
void registerBones(GraftContext& ctx);

/// Stage: the template elements mapped onto the target (knee_graft_elements.cpp): the patella
/// body, frames, joints with their coordinates, wrap objects, ligaments, springs. Appends to
/// `model` (the target spec with its knee removed) and records them in ctx.out->added.
void addTemplateKnee(GraftContext& ctx, model::ModelSpec& model);

/// A template wrap object mapped onto the target (once; a target object of the same name is
/// replaced); returns its name in the graft.
std::string graftWrapObject(GraftContext& ctx, model::ModelSpec& model, const std::string& templateName);

/// A template path mapped onto the target (its wrap objects grafted).
model::PathSpec graftPath(GraftContext& ctx, model::ModelSpec& model, const model::PathSpec& path, const std::string& owner);

/// Stage: the contact meshes and forces (knee_graft_contact.cpp), with the subject's implant
/// meshes; writes the mesh files to ctx.out->meshFiles.
void addContact(GraftContext& ctx, model::ModelSpec& model);

/// Stage: the default pose of the grafted joints (knee_graft_pose.cpp).
void setDefaultPose(GraftContext& ctx, model::ModelSpec& model);

/// Stage: ligament slack lengths at the template's reference strains at the grafted default pose
/// (knee_graft_lengths.cpp; compiles the models).
void setLigamentSlackLengths(GraftContext& ctx, model::ModelSpec& model);

/// Stage: the re-attached muscles' tendon slack lengths and the patella markers at the reference
/// pose (knee_graft_lengths.cpp).
void setMuscleLengthsAndMarkers(GraftContext& ctx, model::ModelSpec& model);
void reattachMuscles(GraftContext& ctx, model::ModelSpec& model);

}  // namespace myoknee::mechanics::detail
