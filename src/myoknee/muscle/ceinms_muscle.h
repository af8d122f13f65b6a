// The CEINMS muscle–tendon unit (../shared/specs/ceinms.md §3; Lloyd & Besier 2003; Pizzolato et
// al. 2015): curves as cubic splines through point lists (Forsythe–Malcolm–Moler end conditions,
// held at the end values outside the points), stiff or equilibrium-elastic tendon, pennation at
// constant thickness, activation-dependent optimal fibre length (Huijing 1995) and a strength
// coefficient s multiplying F0 in fibre and tendon force. Units: m, m/s, N, rad.
// Curves are built once; per-frame functions do not allocate.
#pragma once

#include "myoknee/model/muscle_parameters.h"

#include <cstddef>
#include <vector>

namespace myoknee::muscle {

/// The coefficients of the FMM cubic spline through (x[i], y[i]), i < n (x strictly increasing,
/// n ≥ 2, unchecked): on [x_i, x_i+1] the spline is y_i + b_i·dx + c_i·dx² + d_i·dx³. Writes into the
/// caller's arrays of n values; no allocation (CeinmsCurve and the offline fibre velocity use it).
void fmmSpline(const double* x, const double* y, std::size_t n, double* b, double* c, double* d);

/// Cubic spline through (x[i], y[i]) with the FMM end conditions (third derivatives at the ends
/// from third divided differences; needs ≥ 4 points for that, 3 points give a natural-type end,
/// 2 points a line). Outside [x0, xn] the value is held at the end y and the derivative is 0.
class CeinmsCurve {
 public:
  CeinmsCurve() = default;
  /// Throws InputError unless x is strictly increasing and x, y have the same size ≥ 2.
  CeinmsCurve(std::vector<double> x, std::vector<double> y);
  double value(double x) const;
  double derivative(double x) const;
  bool empty() const { return x_.empty(); }
  const std::vector<double>& x() const { return x_; }  ///< the points, as given
  const std::vector<double>& y() const { return y_; }

 private:
  std::size_t segment(double x) const;
  std::vector<double> x_, y_, b_, c_, d_;
};

/// The four CEINMS curves: active and passive force–length (x = normalised fibre length),
/// force–velocity (x = normalised velocity in [−1, 1], > 0 lengthening), tendon force–strain.
struct CeinmsCurves {
  CeinmsCurve activeForceLength, passiveForceLength, forceVelocity, tendonForceStrain;
  /// The default point lists of CEINMS (ceinms.md §3; the subject files' mtuDefault curves).
  static CeinmsCurves defaults();
};

/// Parameters of one MTU (subject file names in the comments): the Hill parameters, as CEINMS
/// names them optimalFibreLength l0 [m], pennationAngle φ0 at l0 [rad] (pennationAngleAtOptimal
/// here), tendonSlackLength lts [m], maxIsometricForce F0 [N] and maxContractionVelocity vmax
/// [l0/s], and CEINMS's own three.
struct CeinmsMtuParameters : model::MuscleParameters {
  double strengthCoefficient = 1;     ///< strengthCoefficient s
  double damping = 0.1;               ///< damping dm (of the normalised velocity)
  double percentageChange = 0.15;     ///< percentageChange γ of l0 with activation
};

/// Variants of the fibre force. `spec` is ceinms.md §3 (current CEINMS): l̃a = lm/l0(a),
/// l̃ = lm/l0, φ from l0, ṽ = clamp(vm/l0, ±vmax)/vmax, force clamped at ≥ 0 (ceinms2).
/// `legacy2013` is CEINMS at commit 479be7c (the shared reference outputs): l̃a = l̃ = lm/l0(a),
/// φ from l0(a), ṽ = 0.002·vm/l0(a), no clamp.
enum class CeinmsForceVariant { spec, legacy2013 };

/// Optimal fibre length at activation a: l0(a) = l0·(γ·(1 − a) + 1).
inline double ceinmsOptimalFibreLength(const CeinmsMtuParameters& p, double a) {
  return p.optimalFibreLength * (p.percentageChange * (1 - a) + 1);
}

/// Pennation at constant thickness: φ = asin(lRef·sin φ0 / lm), 0 if the argument ≤ 0, π/2 if ≥ 1.
double ceinmsPennation(double referenceLength, double pennationAtReference, double fibreLength);

/// Stiff tendon (lt = lts): lm = √((l0·sin φ0)² + (lmt − lts)²). The legacy2013 variant uses
/// l0(a) in place of l0 (CEINMS 479be7c), hence the activation argument.
double ceinmsStiffFibreLength(const CeinmsMtuParameters& p, double lmt, double activation = 1,
                              CeinmsForceVariant variant = CeinmsForceVariant::spec);

/// Fibre force along the tendon and its parts for one frame.
struct CeinmsFibreForce {
  double normFibreLength = 0, normFibreVelocity = 0, pennation = 0;
  double activeForceLength = 0, passiveForceLength = 0, forceVelocity = 0;
  double force = 0;  ///< s·F0·[fa·fv·a + fp + dm·ṽ]·cos φ [N]
};

CeinmsFibreForce ceinmsFibreForce(const CeinmsCurves& c, const CeinmsMtuParameters& p, double activation,
                                  double fibreLength, double fibreVelocity,
                                  CeinmsForceVariant variant = CeinmsForceVariant::spec);

/// Tendon force s·F0·ft(ε), ε = (lt − lts)/lts, lt = lmt − lm·cos φ(lm) (φ from l0).
double ceinmsTendonForce(const CeinmsCurves& c, const CeinmsMtuParameters& p, double lmt, double fibreLength);

/// Result of the equilibrium-elastic tendon solve.
struct CeinmsElasticResult {
  double fibreLength = 0;
  double residual = 0;  ///< tendon force − fibre force at the solution [N]
  int iterations = 0;
  bool bracketed = true;  ///< false: no root in [0.2·l0, 2·l0]; stiff-tendon length returned
};

/// Equilibrium-elastic tendon: solves g(lm) = Ft(lm) − Fm(lm) = 0 on [0.2·l0, 2·l0] by Newton
/// steps (secant slope) safeguarded by bisection, with the backward-difference fibre velocity
/// vm = (lm − previousFibreLength)/dt (ceinms2's causal form; dt ≤ 0 means vm = 0). Stops when
/// |g| < forceTolerance [N] or the bracket is below 1e-15 m.
CeinmsElasticResult ceinmsElasticFibreLength(const CeinmsCurves& c, const CeinmsMtuParameters& p, double activation,
                                             double lmt, double previousFibreLength, double dt,
                                             double forceTolerance = 1e-9,
                                             CeinmsForceVariant variant = CeinmsForceVariant::spec,
                                             double nearFibreLength = 0);
// nearFibreLength > 0 (continuation, e.g. the previous frame's fibre length): the bracket is grown
// from [0.95, 1.05]·nearFibreLength by factors of 1.5 until the sign of g changes, within
// [0.2·l0, 2·l0], so that of several equilibria the one nearest the given length is returned and
// the force is a continuous function of activation and length.

}  // namespace myoknee::muscle
