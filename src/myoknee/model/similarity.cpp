// Umeyama's least-squares similarity and OpenSim's body-fixed x-y-z angles (similarity.h).
#include "myoknee/model/similarity.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <Simbody.h>

#include <algorithm>
#include <cassert>
#include <cmath>

namespace myoknee::model {

Similarity fitSimilarity(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b, bool withScale,
                         const std::vector<double>* weights) {
  assert(a.size() == b.size());
  assert(!weights || weights->size() == a.size());
  Similarity out;
  if (a.empty()) return out;
  // Weighted centroids.
  double wsum = 0;
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < a.size(); ++i) {
    const double w = weights ? (*weights)[i] : 1.0;
    wsum += w;
    ca += w * a[i];
    cb += w * b[i];
  }
  if (!(wsum > 0)) return out;
  ca /= wsum;
  cb /= wsum;
  // Cross-covariance Σ = Σ w (b − cb)(a − ca)ᵀ / W and the variance of a.
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  double varA = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double w = weights ? (*weights)[i] : 1.0;
    const Eigen::Vector3d da = a[i] - ca, db = b[i] - cb;
    sigma += w * db * da.transpose();
    varA += w * da.squaredNorm();
  }
  sigma /= wsum;
  varA /= wsum;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d sv = svd.singularValues();
  // Fewer than two independent directions: no rotation can be told; translation only.
  if (!(sv[1] > 1e-12 * std::max(sv[0], 1e-300))) {
    out.t = cb - ca;
    return out;
  }
  Eigen::Vector3d d(1, 1, 1);
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) d[2] = -1;
  out.R = svd.matrixU() * d.asDiagonal() * svd.matrixV().transpose();
  out.scale = withScale && varA > 0 ? sv.dot(d) / varA : 1.0;
  out.t = cb - out.scale * (out.R * ca);
  return out;
}

Eigen::Matrix3d rotationFromBodyFixedXYZ(const Eigen::Vector3d& angles) {
  const SimTK::Rotation R(SimTK::BodyRotationSequence, angles[0], SimTK::XAxis, angles[1], SimTK::YAxis, angles[2], SimTK::ZAxis);
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = R[i][j];
  return out;
}

Eigen::Vector3d bodyFixedXYZFromRotation(const Eigen::Matrix3d& m) {
  SimTK::Mat33 M;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) M[i][j] = m(i, j);
  const SimTK::Rotation R(M);  // re-orthogonalised by Simbody
  const SimTK::Vec3 a = R.convertRotationToBodyFixedXYZ();
  return {a[0], a[1], a[2]};
}

double rotationAngle(const Eigen::Matrix3d& R) {
  const double c = std::clamp((R.trace() - 1) / 2, -1.0, 1.0);
  // Near 0 the trace loses precision; the skew part keeps it.
  const Eigen::Vector3d s(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * s.norm(), c);
}

}  // namespace myoknee::model
