#include "myoknee/mechanics/frame_pose.h"

#include "myoknee/mechanics/kinematics.h"

namespace myoknee::mechanics {

SimTK::Transform getFrameTransform(const model::Model& model, const model::Data& data, const model::Frame& frame) {
  return getBodyTransform(model, data, frame.body) * frame.X_BF;
}

SimTK::Transform calcFramePose(const model::Model& model, const model::Data& data, const model::Frame& child,
                               const model::Frame& parent) {
  return ~getFrameTransform(model, data, parent) * getFrameTransform(model, data, child);
}

Eigen::Matrix<double, 6, 1> poseTranslationAndXyzAngles(const SimTK::Transform& X_PC) {
  const SimTK::Vec3 a = X_PC.R().convertRotationToBodyFixedXYZ();
  const SimTK::Vec3& p = X_PC.p();
  Eigen::Matrix<double, 6, 1> out;
  out << p[0], p[1], p[2], a[0], a[1], a[2];
  return out;
}

}  // namespace myoknee::mechanics
