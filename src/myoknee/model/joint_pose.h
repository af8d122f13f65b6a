// The coordinates of a 6-DoF CustomJoint that give a pose of its child frame in its parent frame:
// the inverse of the joint's kinematics (model/custom_joint_mobilizer.h) when each of its six
// axes is driven by its own coordinate through a linear function, as in OpenSim JAM's knee_r and
// pf_r. Used to set a grafted knee's default pose (mechanics/knee_graft.h).
#pragma once

#include "myoknee/model/spec.h"

#include <Eigen/Core>

#include <vector>

namespace myoknee::model {

/// True when `joint` is a CustomJoint whose six axes each carry a different coordinate through a
/// LinearFunction of non-zero slope, with mutually orthogonal unit rotation axes and independent
/// translation axes.
bool isLinearSixDofJoint(const JointSpec& joint);

/// The values of joint.coordinates (in that order) for which the joint's child frame M has pose
/// (R_FM, p_FM) in its parent frame F. The joint's kinematics are
///   R_FM = Rot(a₁, θ₁)·Rot(a₂, θ₂)·Rot(a₃, θ₃) (body-fixed),  p_FM = Σ τ_j b_j,
/// with θ_i, τ_j = slope·q + intercept; with B = [a₁ a₂ a₃] orthogonal (det σ = ±1),
/// Bᵀ R_FM B = Rot_x(σθ₁)·Rot_y(σθ₂)·Rot_z(σθ₃) gives the angles by the body-fixed x-y-z
/// decomposition (the middle angle within ±π/2). Throws InputError when !isLinearSixDofJoint.
std::vector<double> solveJointCoordinates(const JointSpec& joint, const Eigen::Matrix3d& R_FM, const Eigen::Vector3d& p_FM,
                                          const std::string& file);

/// The forward map of the same joint: (R_FM, p_FM) at coordinate values `q` (joint order).
void calcLinearJointPose(const JointSpec& joint, const std::vector<double>& q, Eigen::Matrix3d& R_FM, Eigen::Vector3d& p_FM);

}  // namespace myoknee::model
