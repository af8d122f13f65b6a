// Umeyama's similarity fit recovers known transforms; OpenSim's XYZ angles round-trip.
#include "myoknee/model/similarity.h"

#include "figures.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>

using namespace myoknee::model;

namespace {

std::vector<Eigen::Vector3d> randomPoints(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) p.emplace_back(u(rng), u(rng), u(rng));
  return p;
}

Eigen::Matrix3d randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
}

}  // namespace

TEST(Similarity, FitRecoversAKnownSimilarityAndRigidTransform) {
  std::mt19937 rng(7);
  double worst = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const auto a = randomPoints(40, rng);
    const Similarity truth{0.9 + 0.2 * std::uniform_real_distribution<double>()(rng), randomRotation(rng), Eigen::Vector3d(0.01, -0.4, 0.02)};
    std::vector<Eigen::Vector3d> b;
    for (const auto& p : a) b.push_back(truth.apply(p));
    const Similarity fit = fitSimilarity(a, b, true);
    worst = std::max({worst, std::abs(fit.scale - truth.scale), (fit.R - truth.R).cwiseAbs().maxCoeff(), (fit.t - truth.t).cwiseAbs().maxCoeff()});
    // Rigid: scale stays 1 and a rigid truth is recovered exactly.
    const Similarity rigidTruth = Similarity::rigid(truth.R, truth.t);
    std::vector<Eigen::Vector3d> c;
    for (const auto& p : a) c.push_back(rigidTruth.apply(p));
    const Similarity rigid = fitSimilarity(a, c, false);
    EXPECT_EQ(rigid.scale, 1.0);
    worst = std::max(worst, (rigid.R - truth.R).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(Similarity, AMirroredPointSetGivesAProperRotation) {
  std::mt19937 rng(3);
  const auto a = randomPoints(30, rng);
  std::vector<Eigen::Vector3d> b;
  for (const auto& p : a) b.push_back(sagittalMirror() * p);
  const Similarity fit = fitSimilarity(a, b, true);
  EXPECT_NEAR(fit.R.determinant(), 1.0, 1e-12);
}

TEST(Similarity, IdenticalPointsGiveTheIdentityToRoundOff) {
  std::mt19937 rng(11);
  const auto a = randomPoints(500, rng);
  const Similarity fit = fitSimilarity(a, a, true);
  const double error = std::max({std::abs(fit.scale - 1), (fit.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), fit.t.cwiseAbs().maxCoeff()});
  EXPECT_LT(MYOKNEE_FIGURE("identity_error", error), 1e-14);
}

TEST(Similarity, ComposesAndInverts) {
  std::mt19937 rng(5);
  const Similarity a{1.1, randomRotation(rng), {0.1, 0.2, 0.3}}, b{0.8, randomRotation(rng), {-0.1, 0, 0.05}};
  const Eigen::Vector3d p(0.01, 0.02, -0.03);
  EXPECT_LT((b.after(a).apply(p) - b.apply(a.apply(p))).norm(), 1e-15);
  EXPECT_LT((a.inverse().apply(a.apply(p)) - p).norm(), 1e-15);
}

TEST(Similarity, BodyFixedXYZRoundTripsAndMatchesTheElementaryRotations) {
  const Eigen::Vector3d angles(0.3, -0.7, 1.2);
  const Eigen::Matrix3d R = rotationFromBodyFixedXYZ(angles);
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ()))
                                       .toRotationMatrix();
  EXPECT_LT((R - expected).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((bodyFixedXYZFromRotation(R) - angles).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_NEAR(rotationAngle(Eigen::AngleAxisd(0.25, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix()), 0.25, 1e-15);
  EXPECT_NEAR(rotationAngle(Eigen::AngleAxisd(1e-9, Eigen::Vector3d::UnitZ()).toRotationMatrix()), 1e-9, 1e-22);
}

TEST(Similarity, MirroringAFrameKeepsItRightHanded) {
  const Eigen::Matrix3d R = rotationFromBodyFixedXYZ({0.2, 0.4, -0.3});
  const Eigen::Matrix3d Rm = mirrorRotation(R);
  EXPECT_NEAR(Rm.determinant(), 1.0, 1e-15);
  // A point p of the frame lands at M·(R p): the mirrored frame holds M p.
  const Eigen::Vector3d p(0.01, -0.02, 0.03);
  EXPECT_LT((Rm * (sagittalMirror() * p) - sagittalMirror() * (R * p)).norm(), 1e-17);
}
