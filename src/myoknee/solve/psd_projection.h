// The nearest symmetric positive semidefinite matrix (in the Frobenius norm) of a symmetric
// matrix: V·max(Λ, 0)·Vᵀ from its eigen-decomposition A = V·Λ·Vᵀ. COMAK's QP takes the positive part
// of the contact energy's Hessian through it once an iteration, so it works in buffers sized once
// (Eigen's SelfAdjointEigenSolver allocates a Householder workspace on every compute): the
// eigen-decomposition by cyclic Jacobi rotations (Golub & Van Loan, Matrix Computations, §8.5),
// which is also accurate to a few ulps in every eigenvalue of these small (≤ 12 × 12) matrices.
#pragma once

#include <Eigen/Core>

namespace myoknee::solve {

class PsdProjection {
 public:
  explicit PsdProjection(Eigen::Index n = 0);
  /// A ← V·max(Λ, 0)·Vᵀ for symmetric A (n × n; only symmetric input is meaningful).
  void project(Eigen::Ref<Eigen::MatrixXd> A);
  /// Eigenvalues of the last projected matrix (before clamping), unordered.
  const Eigen::VectorXd& eigenvalues() const { return lambda_; }
  /// Jacobi sweeps of the last projection.
  int sweeps() const { return sweeps_; }

 private:
  Eigen::MatrixXd V_, scaled_;
  Eigen::VectorXd lambda_;
  int sweeps_ = 0;
};

}  // namespace myoknee::solve
