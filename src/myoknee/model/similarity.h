// Similarity transforms p ↦ s·R·p + t (uniform scale, rotation, translation) and their least-
// squares fit to corresponding point pairs (Umeyama 1991): the registration kernel of the knee
// graft (mechanics/knee_graft.h) and of the mesh ICP (model/mesh_icp.h).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace myoknee::model {

/// p ↦ scale·R·p + t. Identity by default.
struct Similarity {
  double scale = 1;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return scale * (R * p) + t; }
  /// b ∘ a: first `a`, then this.
  Similarity after(const Similarity& a) const { return {scale * a.scale, R * a.R, scale * (R * a.t) + t}; }
  Similarity inverse() const {
    const Eigen::Matrix3d Rt = R.transpose();
    return {1 / scale, Rt, -(Rt * t) / scale};
  }
  /// A rigid transform (scale 1) from a pose.
  static Similarity rigid(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) { return {1, R, t}; }
};

/// The similarity (withScale) or rigid transform (scale 1) minimising Σ w_i |T(a_i) − b_i|²
/// (Umeyama, IEEE PAMI 13(4):376–380, 1991: the SVD of the weighted cross-covariance, with the
/// reflection removed so that det R = +1). Weights default to 1. Needs at least three points
/// not on one line for a unique rotation; with fewer it returns the best translation.
Similarity fitSimilarity(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b, bool withScale,
                         const std::vector<double>* weights = nullptr);

/// The mirror across the sagittal plane of OpenSim's body frames (x anterior, y up, z to the
/// right): M = diag(1, 1, −1). A right limb's content expressed in M·(its frame) is a left limb's
/// in a right-handed frame of the same convention.
inline Eigen::Matrix3d sagittalMirror() { return Eigen::Vector3d(1, 1, -1).asDiagonal(); }

/// The rotation of a mirrored frame, M·R·M (a right-handed frame again: the mirror of its axes
/// with its own z flipped back). Points in that frame are M·p of the original's.
inline Eigen::Matrix3d mirrorRotation(const Eigen::Matrix3d& R) {
  const Eigen::Matrix3d M = sagittalMirror();
  return M * R * M;
}

/// OpenSim's orientation convention, body-fixed x-y-z angles [rad] ↔ rotation matrix.
Eigen::Matrix3d rotationFromBodyFixedXYZ(const Eigen::Vector3d& angles);
Eigen::Vector3d bodyFixedXYZFromRotation(const Eigen::Matrix3d& R);

/// The angle of a rotation matrix [rad] (0 … π).
double rotationAngle(const Eigen::Matrix3d& R);

}  // namespace myoknee::model
