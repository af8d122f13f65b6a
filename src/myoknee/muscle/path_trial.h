// Batch form of the path stage: lengths, lengthening speeds and moment arms of every muscle at
// every frame of a trial, filled at once (frames × muscles), as OpenSim's MuscleAnalysis reports them.
#pragma once

#include "myoknee/model/data.h"

#include <Eigen/Core>

#include <vector>

namespace myoknee::muscle {

struct MusclePathTrial {
  Eigen::MatrixXd length;            ///< frames × muscles, m
  Eigen::MatrixXd lengtheningSpeed;  ///< frames × muscles, m/s (zero when no speeds were given)
  /// The coordinates spanned by at least one muscle (model order), and for each a frames × muscles
  /// matrix of moment arms (m, or dimensionless for translational coordinates).
  std::vector<model::CoordinateId> coordinates;
  std::vector<Eigen::MatrixXd> momentArm;
  std::vector<int> coordinateColumn;  ///< per model coordinate: its index in coordinates / momentArm, −1 if unspanned
  int framesWithWrap = 0;  ///< frames where at least one muscle wraps
};

/// Evaluates every muscle path at each row of Q (frames × coordinates, SI, model order; coupler-
/// dependent coordinates are recomputed from their independent ones) with speeds Qdot (same shape,
/// or empty for none). With `coupled`, the moment arm of an independent coordinate includes the
/// coupled motion of its dependents, r_i + Σ r_d ∂q_d/∂q_i, as OpenSim's MomentArmSolver computes
/// it with the CoordinateCouplerConstraints enforced. Allocates the result once; the frame loop does not.
MusclePathTrial calcMusclePathTrial(const model::Model& model, model::Data& data, const Eigen::MatrixXd& Q,
                                    const Eigen::MatrixXd& Qdot, bool coupled = true);

}  // namespace myoknee::muscle
