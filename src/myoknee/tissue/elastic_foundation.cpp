#include "myoknee/tissue/elastic_foundation.h"

#include <cassert>
#include <cmath>

namespace myoknee::tissue {
namespace {

constexpr double kMaxStrain = 0.99;

/// Continues a response along its tangent from d0 to d (d > d0).
FoundationResponse tangentExtension(const FoundationResponse& r0, double d0, double d) {
  const double s = d - d0;
  FoundationResponse r;
  r.pressure = r0.pressure + r0.stiffness * s;
  r.stiffness = r0.stiffness;
  r.energyDensity = r0.energyDensity + r0.pressure * s + 0.5 * r0.stiffness * s * s;
  return r;
}

}  // namespace

double foundationModulus(double E, double nu) {
  assert(nu >= 0 && nu < 0.5);
  return (1 - nu) * E / ((1 + nu) * (1 - 2 * nu));
}

FoundationResponse lumpedLinear(double K, double h, double d) {
  if (!(d > 0)) return {};
  return {K * d / h, K / h, 0.5 * K * d * d / h};
}

FoundationResponse lumpedNonlinear(double K, double h, double d) {
  if (!(d > 0)) return {};
  const double dMax = kMaxStrain * h;
  const double dd = d < dMax ? d : dMax;
  const double l = std::log1p(-dd / h);
  FoundationResponse r{-K * l, K / (h - dd), -K * ((dd - h) * l - dd)};
  return d > dMax ? tangentExtension(r, dMax, d) : r;
}

FoundationResponse layeredLinear(double Kc, double hc, double Kt, double ht, double d) {
  if (!(d > 0)) return {};
  const double kc = Kc / hc, kt = Kt / ht;
  const double k = kc * kt / (kc + kt);
  return {k * d, k, 0.5 * k * d * d};
}

FoundationResponse layeredNonlinear(double Kc, double hc, double Kt, double ht, double d) {
  if (!(d > 0)) return {};
  // Equal moduli (K_c = K_t = K, as in lenhart2015's and DM's cartilage): h_c(1 − e^(−p/K)) +
  // h_t(1 − e^(−p/K)) = d has the closed form p = −K·ln(1 − d/(h_c + h_t)), i.e. the lumped layer of
  // modulus K and thickness h_c + h_t (pressure, stiffness and energy alike, with the same strain
  // cap), which the Newton below reaches to 1e-14 at the cost of two exp per step.
  if (Kc == Kt) return lumpedNonlinear(Kc, hc + ht, d);
  const double dMax = kMaxStrain * (hc + ht);
  const double dd = d < dMax ? d : dMax;
  // Newton on g(p) = h_c(1 − e^(−p/K_c)) + h_t(1 − e^(−p/K_t)) − d from p = 0.
  double p = 0, slope = hc / Kc + ht / Kt;
  for (int it = 0; it < 200; ++it) {
    const double ec = std::exp(-p / Kc), et = std::exp(-p / Kt);
    const double g = hc * (1 - ec) + ht * (1 - et) - dd;
    slope = hc / Kc * ec + ht / Kt * et;
    const double step = -g / slope;
    p += step;
    if (std::abs(step) <= 1e-14 * p) break;
  }
  const double ec = std::exp(-p / Kc), et = std::exp(-p / Kt);
  slope = hc / Kc * ec + ht / Kt * et;
  const double dc = hc * (1 - ec), dt = ht * (1 - et);
  // U_x/A = −K_x[(d_x − h_x)ln(1 − d_x/h_x) − d_x] with ln(1 − d_x/h_x) = −p/K_x.
  const double u = (dc - hc) * p + Kc * dc + (dt - ht) * p + Kt * dt;
  FoundationResponse r{p, 1.0 / slope, u};
  return d > dMax ? tangentExtension(r, dMax, d) : r;
}

FoundationResponse foundationResponse(FoundationLaw law, bool lumped, double Ec, double nuc, double hc, double Et,
                                      double nut, double ht, double d) {
  if (lumped) {
    const double K = foundationModulus(0.5 * (Ec + Et), 0.5 * (nuc + nut));
    return law == FoundationLaw::Linear ? lumpedLinear(K, hc + ht, d) : lumpedNonlinear(K, hc + ht, d);
  }
  const double Kc = foundationModulus(Ec, nuc), Kt = foundationModulus(Et, nut);
  return law == FoundationLaw::Linear ? layeredLinear(Kc, hc, Kt, ht, d) : layeredNonlinear(Kc, hc, Kt, ht, d);
}

}  // namespace myoknee::tissue
