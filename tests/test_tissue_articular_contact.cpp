// Articular contact of one pair on synthetic meshes: a sphere pressed into a plane against the
// closed form (linear) and a numerical integral (nonlinear), symmetry of the regions, temporal
// coherence, and the analytic stiffness against central differences.
#include "myoknee/tissue/articular_contact.h"

#include "contact_fixtures.h"
#include "figures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

using namespace myoknee;
using namespace myoknee::tissue;
using myoknee::model::buildContactMesh;
using myoknee::model::ContactMesh;
using myoknee::model::ContactMeshProperties;
using myoknee::model::kRegionLateral;
using myoknee::model::kRegionMedial;

namespace {

constexpr double kR = 0.03, kE = 10e6, kNu = 0.45, kH = 0.0025;  // each layer 2.5 mm: h = 5 mm lumped

struct SpherePlane {
  ContactMesh plane, sphere;
  SpherePlane() {
    ContactMeshProperties p;
    p.elasticModulus = kE;
    p.poissonsRatio = kNu;
    p.thickness = kH;
    plane = buildContactMesh("plane", test::planeMesh(0.013, 104), p);
    sphere = buildContactMesh("sphere", test::sphereCapMesh(kR, 0.014, 100), p);
  }
};

const SpherePlane& fixture() {
  static const SpherePlane f;
  return f;
}

/// The plane (casting) pushed into the sphere (target) by `depth`: in the sphere's frame the
/// plane sits at y = depth.
Eigen::Isometry3d pressed(double depth) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0, depth, 0);
  return X;
}

/// d(r) = δ − (R − √(R² − r²)): the overlap of the sphere and the plane at radius r.
double overlap(double depth, double r) { return depth - (kR - std::sqrt(kR * kR - r * r)); }

/// Linear lumped law integrated over the contact disc:
/// F = (2πK/h)·[(δ − R)·a²/2 + (R³ − (R − δ)³)/3], a² = 2Rδ − δ².
double linearClosedForm(double depth) {
  const double K = foundationModulus(kE, kNu), h = 2 * kH;
  const double a2 = 2 * kR * depth - depth * depth;
  return 2 * M_PI * K / h * ((depth - kR) * a2 / 2 + (std::pow(kR, 3) - std::pow(kR - depth, 3)) / 3);
}

/// F = ∫₀ᵃ −K·ln(1 − d(r)/h)·2πr dr by composite Simpson.
double nonlinearIntegral(double depth) {
  const double K = foundationModulus(kE, kNu), h = 2 * kH;
  const double a = std::sqrt(2 * kR * depth - depth * depth);
  const int n = 20000;
  double sum = 0;
  for (int i = 0; i <= n; ++i) {
    const double r = a * i / n;
    const double f = -K * std::log1p(-std::max(0.0, overlap(depth, r)) / h) * 2 * M_PI * r;
    sum += f * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
  }
  return sum * a / n / 3;
}

double evaluateForce(FoundationLaw law, double depth, ContactPairState& s) {
  ContactPairParameters pair;
  pair.law = law;
  pair.maxProximity = 0.01;
  calcArticularContact(pair, fixture().plane, fixture().sphere, pressed(depth), {}, s);
  return -s.total.force.y();
}

}  // namespace

TEST(ArticularContact, SpherePlaneLinearMatchesClosedForm) {
  ContactPairState s(fixture().plane);
  double previous = 1;
  for (double depth : {0.25e-3, 0.5e-3, 1e-3, 2e-3}) {
    const double F = evaluateForce(FoundationLaw::Linear, depth, s), ref = linearClosedForm(depth);
    const double a = std::sqrt(2 * kR * depth - depth * depth);
    const double error = (F - ref) / ref;
    std::printf("sphere-plane linear: depth %.2f mm  F = %.3f N  closed form %.3f N  error %.4f %%; area %.4f %% off π a²\n",
                depth * 1e3, F, ref, 100 * error, 100 * (s.total.contactArea / (M_PI * a * a) - 1));
    const std::string d = std::to_string(static_cast<int>(std::lround(depth * 1e5)));  // 25, 50, 100, 200 (1e-5 m)
    MYOKNEE_FIGURE("F_" + d, F);
    MYOKNEE_FIGURE("closed_form_" + d, ref);
    MYOKNEE_FIGURE("error_percent_" + d, 100 * error);
    // Achieved −0.35 % … −0.04 %: the discretisation of the disc's edge, which falls as it grows.
    EXPECT_LT(std::abs(error), 0.005);
    EXPECT_LT(std::abs(error), previous);
    previous = std::abs(error);
    EXPECT_NEAR(s.total.force.x(), 0, 1e-9 * F);
    EXPECT_NEAR(s.total.contactArea, M_PI * a * a, 0.003 * M_PI * a * a);  // within 0.15 %
    // The energy is ∫F dδ of the same law.
    EXPECT_GT(s.total.energy, 0);
  }
}

TEST(ArticularContact, SpherePlaneNonlinearMatchesIntegral) {
  ContactPairState s(fixture().plane);
  double previous = 1;
  for (double depth : {0.25e-3, 0.5e-3, 1e-3, 2e-3}) {
    const double F = evaluateForce(FoundationLaw::Nonlinear, depth, s), ref = nonlinearIntegral(depth);
    const double error = (F - ref) / ref;
    std::printf("sphere-plane nonlinear: depth %.2f mm  F = %.3f N  integral %.3f N  error %.4f %%\n", depth * 1e3, F,
                ref, 100 * error);
    const std::string d = std::to_string(static_cast<int>(std::lround(depth * 1e5)));
    MYOKNEE_FIGURE("F_" + d, F);
    MYOKNEE_FIGURE("integral_" + d, ref);
    MYOKNEE_FIGURE("error_percent_" + d, 100 * error);
    EXPECT_LT(std::abs(error), 0.005);  // −0.36 % … −0.05 %
    EXPECT_LT(std::abs(error), previous);
    previous = std::abs(error);
  }
}

TEST(ArticularContact, EnergyIsTheIntegralOfForce) {
  // dU/dδ = F (central difference over depth).
  ContactPairState s(fixture().plane);
  const double depth = 1e-3, h = 1e-7;
  evaluateForce(FoundationLaw::Nonlinear, depth + h, s);
  const double Up = s.total.energy;
  evaluateForce(FoundationLaw::Nonlinear, depth - h, s);
  const double Um = s.total.energy;
  const double F = evaluateForce(FoundationLaw::Nonlinear, depth, s);
  const double rel = std::abs((Up - Um) / (2 * h) - F) / F;
  std::printf("dU/dδ against F (nonlinear, δ = 1 mm): relative difference %.3g\n", rel);
  MYOKNEE_FIGURE("relative_difference", rel);
  EXPECT_LT(rel, 5e-9);  // 7.8e-10
}

TEST(ArticularContact, SymmetricCaseSplitsEquallyBetweenRegions) {
  ContactPairState s(fixture().plane);
  const double F = evaluateForce(FoundationLaw::Linear, 1e-3, s);
  const ContactSummary& medial = s.regional[kRegionMedial];
  const ContactSummary& lateral = s.regional[kRegionLateral];
  std::printf("symmetric split: total %.6f N, medial %.6f N, lateral %.6f N\n", F, -medial.force.y(), -lateral.force.y());
  MYOKNEE_FIGURE("total", F);
  MYOKNEE_FIGURE("medial", -medial.force.y());
  MYOKNEE_FIGURE("lateral", -lateral.force.y());
  EXPECT_NEAR(medial.force.y(), lateral.force.y(), 1e-9 * F);
  EXPECT_NEAR(-medial.force.y() - lateral.force.y(), F, 1e-9 * F);
  EXPECT_NEAR(medial.contactArea, lateral.contactArea, 1e-12);
  EXPECT_NEAR(medial.centerOfPressure.z(), -lateral.centerOfPressure.z(), 1e-12);
  EXPECT_LT(medial.centerOfPressure.z(), 0);
}

TEST(ArticularContact, SeparatedMeshesCarryNoForce) {
  ContactPairState s(fixture().plane);
  EXPECT_EQ(evaluateForce(FoundationLaw::Linear, -1e-3, s), 0.0);
  EXPECT_EQ(s.total.numContacting, 0);
  EXPECT_TRUE(std::isnan(s.total.centerOfPressure.x()));
}

TEST(ArticularContact, TemporalCoherenceGivesTheColdResult) {
  ContactPairParameters pair;
  ContactPairState cold(fixture().plane), warm(fixture().plane);
  ContactOptions noCache;
  noCache.temporalCoherence = false;
  calcArticularContact(pair, fixture().plane, fixture().sphere, pressed(1e-3), {}, warm);
  calcArticularContact(pair, fixture().plane, fixture().sphere, pressed(1.01e-3), {}, warm);
  calcArticularContact(pair, fixture().plane, fixture().sphere, pressed(1.01e-3), noCache, cold);
  std::printf("coherence: %d rays from the cache, %d to the BVH (cold: %d)\n", warm.coherentHits, warm.bvhQueries,
              cold.bvhQueries);
  EXPECT_GT(warm.coherentHits, 0);
  EXPECT_NEAR(warm.total.force.y(), cold.total.force.y(), 1e-9 * std::abs(cold.total.force.y()));
}

TEST(ArticularContact, StiffnessMatchesCentralDifferences) {
  // An off-centre, tilted contact so that every block of K is non-trivial.
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(-0.03, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(1e-3, 1e-3, -0.5e-3);
  for (FoundationLaw law : {FoundationLaw::Linear, FoundationLaw::Nonlinear}) {
    ContactPairParameters pair;
    pair.law = law;
    ContactPairState s(fixture().plane);
    ContactOptions withK;
    withK.stiffness = true;
    calcArticularContact(pair, fixture().plane, fixture().sphere, X, withK, s);
    const Matrix6d K = s.stiffness;
    auto eval = [&](const Eigen::Isometry3d& Y) {
      calcArticularContact(pair, fixture().plane, fixture().sphere, Y, {}, s);
      Vector6d w;
      w << s.total.moment, s.total.force;
      return w;
    };
    const double err = test::relativeStiffnessError(K, test::finiteDifferenceStiffness(X, eval, 1e-7));
    std::printf("sphere-plane stiffness (%s): relative FD error %.2e\n", law == FoundationLaw::Linear ? "linear" : "nonlinear",
                err);
    MYOKNEE_FIGURE(law == FoundationLaw::Linear ? "linear" : "nonlinear", err);
    EXPECT_LT(err, 5e-6);  // 1.1e-6: the differences' truncation
  }
}

TEST(ArticularContact, TargetWrenchOpposesCastingWrench) {
  // The two wrenches sum to zero when both are taken about the same point in the same frame.
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.01, -0.02, 0.03);
  const Eigen::Vector3d M(0.1, -0.2, 0.3), F(10, 20, -30);
  const Vector6d wT = contactWrenchOnTarget(X, M, F);
  // Casting wrench in T about T's origin: R·M + p × R·F.
  const Eigen::Vector3d FC = X.linear() * F, MC = X.linear() * M + X.translation().cross(FC);
  EXPECT_NEAR((wT.head<3>() + MC).norm(), 0, 1e-12);
  EXPECT_NEAR((wT.tail<3>() + FC).norm(), 0, 1e-12);
}
