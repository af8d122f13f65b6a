#include "myoknee/solve/psd_projection.h"

#include <cassert>
#include <cmath>

namespace myoknee::solve {

PsdProjection::PsdProjection(Eigen::Index n)
    : V_(Eigen::MatrixXd::Identity(n, n)), scaled_(Eigen::MatrixXd::Zero(n, n)), lambda_(Eigen::VectorXd::Zero(n)) {}

void PsdProjection::project(Eigen::Ref<Eigen::MatrixXd> A) {
  const Eigen::Index n = A.rows();
  assert(A.cols() == n);
  if (V_.rows() != n) *this = PsdProjection(n);  // sized once; only a new size reallocates
  V_.setIdentity();
  const double total = A.squaredNorm();
  sweeps_ = 0;
  // Cyclic sweeps over the off-diagonal pairs until the off-diagonal part is round-off.
  for (; sweeps_ < 60; ++sweeps_) {
    double off = 0;
    for (Eigen::Index q = 1; q < n; ++q)
      for (Eigen::Index p = 0; p < q; ++p) off += A(p, q) * A(p, q);
    if (off <= 1e-32 * total) break;
    for (Eigen::Index q = 1; q < n; ++q)
      for (Eigen::Index p = 0; p < q; ++p) {
        const double apq = A(p, q);
        if (apq == 0) continue;
        // The rotation J (c at pp and qq, s at pq, −s at qp) with (JᵀAJ)_pq = 0, the smaller angle.
        const double theta = (A(q, q) - A(p, p)) / (2 * apq);
        const double t = std::abs(theta) > 1e150 ? 0.5 / theta
                                                 : (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (Eigen::Index k = 0; k < n; ++k) {  // A ← A·J
          const double akp = A(k, p), akq = A(k, q);
          A(k, p) = c * akp - s * akq;
          A(k, q) = s * akp + c * akq;
        }
        for (Eigen::Index k = 0; k < n; ++k) {  // A ← Jᵀ·A
          const double apk = A(p, k), aqk = A(q, k);
          A(p, k) = c * apk - s * aqk;
          A(q, k) = s * apk + c * aqk;
        }
        A(p, q) = A(q, p) = 0;
        for (Eigen::Index k = 0; k < n; ++k) {  // V ← V·J
          const double vkp = V_(k, p), vkq = V_(k, q);
          V_(k, p) = c * vkp - s * vkq;
          V_(k, q) = s * vkp + c * vkq;
        }
      }
  }
  lambda_ = A.diagonal();
  for (Eigen::Index j = 0; j < n; ++j) scaled_.col(j) = V_.col(j) * std::max(lambda_[j], 0.0);
  A.noalias() = scaled_ * V_.transpose();
}

}  // namespace myoknee::solve
