// Elastic-foundation kernels: energy consistent with pressure, slope with pressure, the layered
// laws reduce to the lumped ones where they must.
#include "myoknee/tissue/elastic_foundation.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace myoknee::tissue;

namespace {

const double K = foundationModulus(10e6, 0.45);

template <class F>
void expectConsistent(F law, double d, double tol) {
  const double h = 1e-8;
  const FoundationResponse r = law(d), rp = law(d + h), rm = law(d - h);
  EXPECT_NEAR((rp.energyDensity - rm.energyDensity) / (2 * h), r.pressure, tol * r.pressure) << "d = " << d;
  EXPECT_NEAR((rp.pressure - rm.pressure) / (2 * h), r.stiffness, tol * r.stiffness) << "d = " << d;
}

}  // namespace

TEST(ElasticFoundation, ModulusOfBeiFregly) {
  // K = (1−ν)E/((1+ν)(1−2ν)): ν = 0.45, E = 10 MPa → 0.55·10/(1.45·0.1) MPa.
  EXPECT_NEAR(K, 0.55 * 10e6 / (1.45 * 0.1), 1e-6);
}

TEST(ElasticFoundation, NoPressureWithoutPenetration) {
  EXPECT_EQ(lumpedLinear(K, 0.005, -1e-3).pressure, 0.0);
  EXPECT_EQ(lumpedNonlinear(K, 0.005, 0.0).pressure, 0.0);
  EXPECT_EQ(layeredNonlinear(K, 0.003, 2 * K, 0.002, -1e-4).energyDensity, 0.0);
}

TEST(ElasticFoundation, EnergyAndSlopeConsistentWithPressure) {
  for (double d : {1e-4, 1e-3, 3e-3}) {
    expectConsistent([](double x) { return lumpedLinear(K, 0.005, x); }, d, 1e-6);
    expectConsistent([](double x) { return lumpedNonlinear(K, 0.005, x); }, d, 1e-6);
    expectConsistent([](double x) { return layeredLinear(K, 0.003, 2 * K, 0.002, x); }, d, 1e-6);
    expectConsistent([](double x) { return layeredNonlinear(K, 0.003, 2 * K, 0.002, x); }, d, 1e-5);
  }
  // Past 0.99·h the nonlinear law continues along its tangent: still consistent.
  expectConsistent([](double x) { return lumpedNonlinear(K, 0.005, x); }, 0.0052, 1e-6);
}

TEST(ElasticFoundation, LinearIsTheSmallDepthLimitOfNonlinear) {
  const double d = 1e-6, h = 0.005;
  EXPECT_NEAR(lumpedNonlinear(K, h, d).pressure / lumpedLinear(K, h, d).pressure, 1.0, 1e-3);
}

TEST(ElasticFoundation, LayersOfOneMaterialEqualTheLumpedLayer) {
  for (double d : {2e-4, 2e-3, 4e-3}) {
    const FoundationResponse a = layeredNonlinear(K, 0.003, K, 0.002, d), b = lumpedNonlinear(K, 0.005, d);
    EXPECT_NEAR(a.pressure, b.pressure, 1e-9 * b.pressure);
    EXPECT_NEAR(a.energyDensity, b.energyDensity, 1e-8 * b.energyDensity);
    const FoundationResponse c = layeredLinear(K, 0.003, K, 0.002, d), e = lumpedLinear(K, 0.005, d);
    EXPECT_NEAR(c.pressure, e.pressure, 1e-9 * e.pressure);
  }
}

TEST(ElasticFoundation, LayeredNonlinearClosedFormAtEqualModuliMatchesItsNewton) {
  // Equal moduli take the closed form (the lumped layer); moduli a hair apart take the Newton
  // iteration. The two agree to the Newton's tolerance, including past the strain cap.
  for (double d : {2e-5, 2e-4, 2e-3, 4e-3, 4.96e-3}) {
    const FoundationResponse a = layeredNonlinear(K, 0.003, K, 0.002, d);
    const FoundationResponse b = layeredNonlinear(K, 0.003, K * (1 + 1e-13), 0.002, d);
    EXPECT_NEAR(a.pressure, b.pressure, 1e-11 * b.pressure) << d;
    EXPECT_NEAR(a.stiffness, b.stiffness, 1e-11 * b.stiffness) << d;
    EXPECT_NEAR(a.energyDensity, b.energyDensity, 1e-10 * b.energyDensity) << d;
  }
}

TEST(ElasticFoundation, LayeredLinearIsSpringsInSeries) {
  // k = k_c·k_t/(k_c + k_t) with k_x = K_x/h_x.
  const double kc = K / 0.003, kt = 3 * K / 0.002, d = 1e-3;
  EXPECT_NEAR(layeredLinear(K, 0.003, 3 * K, 0.002, d).pressure, kc * kt / (kc + kt) * d, 1e-6);
}

TEST(ElasticFoundation, LumpedAveragesTheProperties) {
  const FoundationResponse r = foundationResponse(FoundationLaw::Linear, true, 10e6, 0.4, 0.002, 30e6, 0.44, 0.003, 1e-3);
  EXPECT_NEAR(r.pressure, foundationModulus(20e6, 0.42) * 1e-3 / 0.005, 1e-6);
}
