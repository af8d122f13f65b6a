// Poses of the model's frames (model/frame_table.h) at the realized state: in ground, one in
// another, and as translations + body-fixed x-y-z angles (OpenSim's orientation convention).
#pragma once

#include "myoknee/model/data.h"
#include "myoknee/model/frame_table.h"

#include <Eigen/Core>

namespace myoknee::mechanics {

/// X_GF = X_GB·X_BF.
SimTK::Transform getFrameTransform(const model::Model& model, const model::Data& data, const model::Frame& frame);

/// Pose of frame `child` (C) in frame `parent` (P): X_PC = X_GP⁻¹·X_GC.
SimTK::Transform calcFramePose(const model::Model& model, const model::Data& data, const model::Frame& child,
                               const model::Frame& parent);

/// X_PC as six numbers: C's origin in P (expressed in P), then the body-fixed x-y-z angles [rad]
/// of C's axes in P's (R_PC = Rx(a)·Ry(b)·Rz(c), as OpenSim's <orientation>).
Eigen::Matrix<double, 6, 1> poseTranslationAndXyzAngles(const SimTK::Transform& X_PC);

}  // namespace myoknee::mechanics
