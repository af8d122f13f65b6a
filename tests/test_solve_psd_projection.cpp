// The PSD projection COMAK's QP takes of the contact energy's Hessian (solve/psd_projection.h):
// cyclic Jacobi against Eigen's SelfAdjointEigenSolver on random symmetric matrices of COMAK's
// sizes (11 secondary coordinates, and others), indefinite, definite and rank-deficient.
#include "myoknee/solve/psd_projection.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

using namespace myoknee;

TEST(PsdProjection, EqualsTheEigenSolversProjection) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  double worstMatrix = 0, worstEigenvalue = 0;
  int maxSweeps = 0;
  solve::PsdProjection psd;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Index n = 1 + trial % 12;
    Eigen::MatrixXd B(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) B(i, j) = normal(rng);
    Eigen::MatrixXd A = 0.5 * (B + B.transpose());
    if (trial % 3 == 1) A = B * B.transpose();                             // definite
    if (trial % 3 == 2) A = B.leftCols((n + 1) / 2) * B.leftCols((n + 1) / 2).transpose();  // rank-deficient
    A *= std::pow(10.0, trial % 7 - 3);                                    // scales 1e-3 … 1e3
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A);
    const Eigen::MatrixXd expected = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).asDiagonal() * eig.eigenvectors().transpose();
    Eigen::MatrixXd ours = A;
    psd.project(ours);
    const double scale = std::max(eig.eigenvalues().cwiseAbs().maxCoeff(), 1e-300);
    worstMatrix = std::max(worstMatrix, (ours - expected).cwiseAbs().maxCoeff() / scale);
    Eigen::VectorXd lambda = psd.eigenvalues();
    std::sort(lambda.data(), lambda.data() + n);
    worstEigenvalue = std::max(worstEigenvalue, (lambda - eig.eigenvalues()).cwiseAbs().maxCoeff() / scale);
    maxSweeps = std::max(maxSweeps, psd.sweeps());
    EXPECT_LE((ours - ours.transpose()).cwiseAbs().maxCoeff(), 1e-15 * scale);
  }
  std::printf("200 symmetric matrices 1x1-12x12: projection vs Eigen %.2e, eigenvalues %.2e (relative to the largest |lambda|), "
              "at most %d sweeps\n", worstMatrix, worstEigenvalue, maxSweeps);
  EXPECT_LT(worstMatrix, 1e-14);
  EXPECT_LT(worstEigenvalue, 1e-14);
  EXPECT_LE(maxSweeps, 8);
}
