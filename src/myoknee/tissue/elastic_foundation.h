// Elastic-foundation pressure–depth kernels (pure functions; SI units: Pa, m, J/m²).
//
// Foundation modulus (Bei & Fregly 2004, Med Eng Phys 26:777): K = (1−ν)E / ((1+ν)(1−2ν)).
// Lumped layer of thickness h (Bei & Fregly 2004; OpenSim JAM Smith2018ArticularContactForce):
//   linear     p = K·d/h,              U/A = ½·K·d²/h
//   nonlinear  p = −K·ln(1 − d/h),     U/A = −K·[(d − h)·ln(1 − d/h) − d]
// Two layers in series (Zevenbergen et al. 2018, PLoS ONE 13:e0191772): d = d_c + d_t, p_c = p_t.
//   linear     k_x = K_x/h_x,  p = k_c·k_t/(k_c + k_t)·d,  U/A = ½(k_c·d_c² + k_t·d_t²) = ½·p·d
//   nonlinear  h_c(1 − e^(−p/K_c)) + h_t(1 − e^(−p/K_t)) = d, solved for p by Newton from p = 0
//              (the left side is increasing and concave in p, so the iterates rise monotonically
//              to the root); U/A = Σ_x −K_x[(d_x − h_x)ln(1 − d_x/h_x) − d_x] with
//              d_x = h_x(1 − e^(−p/K_x)) (with K_x, not JAM's K_x/h_x, which has the wrong units).
// Only d > 0 carries pressure. The nonlinear laws diverge as d → h; past d = 0.99·h (h the total
// thickness) they continue along their tangent (C¹), so that a deep ray gives a large finite force.
#pragma once

#include "myoknee/model/tissue_parameters.h"

namespace myoknee::tissue {

using model::FoundationLaw;

/// Pressure p [Pa], its derivative dp/dd [Pa/m] and the energy per unit area U/A [J/m²].
struct FoundationResponse {
  double pressure = 0, stiffness = 0, energyDensity = 0;
};

/// K = (1−ν)E / ((1+ν)(1−2ν)) [Pa]; requires 0 ≤ ν < 0.5.
double foundationModulus(double elasticModulus, double poissonsRatio);

/// Lumped linear layer: p = K·d/h.
FoundationResponse lumpedLinear(double K, double h, double depth);
/// Lumped nonlinear layer: p = −K·ln(1 − d/h).
FoundationResponse lumpedNonlinear(double K, double h, double depth);
/// Two linear layers in series (casting c, target t).
FoundationResponse layeredLinear(double Kc, double hc, double Kt, double ht, double depth);
/// Two nonlinear layers in series, equal pressure.
FoundationResponse layeredNonlinear(double Kc, double hc, double Kt, double ht, double depth);

/// The response of a pair of triangles: lumped (E, ν averaged, h = h_c + h_t) or layered.
FoundationResponse foundationResponse(FoundationLaw law, bool lumped, double Ec, double nuc, double hc, double Et,
                                      double nut, double ht, double depth);

}  // namespace myoknee::tissue
