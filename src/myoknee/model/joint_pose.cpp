// Coordinates of a linear 6-DoF CustomJoint from a pose, and back (joint_pose.h).
#include "myoknee/model/joint_pose.h"

#include "myoknee/error.h"
#include "myoknee/model/similarity.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace myoknee::model {

namespace {

// Slope and intercept of an axis function (Linear only; checked by isLinearSixDofJoint).
double slopeOf(const TransformAxisSpec& a) { return a.function.coefficients[0]; }
double interceptOf(const TransformAxisSpec& a) { return a.function.coefficients[1]; }

int coordinateIndex(const JointSpec& j, const TransformAxisSpec& a) {
  const auto it = std::find(j.coordinates.begin(), j.coordinates.end(), a.coordinates.front());
  return static_cast<int>(it - j.coordinates.begin());
}

}  // namespace

bool isLinearSixDofJoint(const JointSpec& j) {
  if (j.type != JointType::Custom || j.coordinates.size() != 6) return false;
  std::vector<bool> used(6, false);
  for (const auto& a : j.axes) {
    if (a.coordinates.size() != 1 || a.function.kind != FunctionSpec::Kind::Linear || a.function.coefficients.size() != 2 ||
        slopeOf(a) == 0.0)
      return false;
    const int k = coordinateIndex(j, a);
    if (k >= 6 || used[static_cast<size_t>(k)]) return false;
    used[static_cast<size_t>(k)] = true;
  }
  Eigen::Matrix3d B, T;
  for (int i = 0; i < 3; ++i) {
    B.col(i) = j.axes[static_cast<size_t>(i)].axis.normalized();
    T.col(i) = j.axes[static_cast<size_t>(3 + i)].axis.normalized();
  }
  return (B.transpose() * B - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-12 && std::abs(T.determinant()) > 1e-6;
}

std::vector<double> solveJointCoordinates(const JointSpec& j, const Eigen::Matrix3d& R_FM, const Eigen::Vector3d& p_FM,
                                          const std::string& file) {
  if (!isLinearSixDofJoint(j))
    throw InputError(inputMessage(file, "joint " + j.name,
                                  "a CustomJoint with six coordinates, each on its own axis through a LinearFunction, "
                                  "orthogonal rotation axes"));
  Eigen::Matrix3d B, T;
  for (int i = 0; i < 3; ++i) {
    B.col(i) = j.axes[static_cast<size_t>(i)].axis.normalized();
    T.col(i) = j.axes[static_cast<size_t>(3 + i)].axis.normalized();
  }
  const double sigma = B.determinant() > 0 ? 1.0 : -1.0;
  const Eigen::Vector3d angles = sigma * bodyFixedXYZFromRotation(B.transpose() * R_FM * B);
  const Eigen::Vector3d tau = T.fullPivLu().solve(p_FM);
  std::vector<double> q(6, 0.0);
  for (int i = 0; i < 6; ++i) {
    const TransformAxisSpec& a = j.axes[static_cast<size_t>(i)];
    const double value = i < 3 ? angles[i] : tau[i - 3];
    q[static_cast<size_t>(coordinateIndex(j, a))] = (value - interceptOf(a)) / slopeOf(a);
  }
  return q;
}

void calcLinearJointPose(const JointSpec& j, const std::vector<double>& q, Eigen::Matrix3d& R_FM, Eigen::Vector3d& p_FM) {
  R_FM.setIdentity();
  p_FM.setZero();
  for (int i = 0; i < 6; ++i) {
    const TransformAxisSpec& a = j.axes[static_cast<size_t>(i)];
    const double value = slopeOf(a) * q[static_cast<size_t>(coordinateIndex(j, a))] + interceptOf(a);
    const Eigen::Vector3d axis = a.axis.normalized();
    if (i < 3) R_FM = R_FM * Eigen::AngleAxisd(value, axis).toRotationMatrix();
    else p_FM += value * axis;
  }
}

}  // namespace myoknee::model
