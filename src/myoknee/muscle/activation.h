// Activation dynamics of CEINMS (Lloyd & Besier 2003; Buchanan et al. 2004; Manal & Buchanan 2003):
// excitation e (0..1) → neural activation u by a critically damped second-order recursive filter
// run once per EMG sample, then u → muscle activation a by a nonlinear shape function.
// Spec: ../shared/specs/ceinms.md §2. Pure functions and a small state struct; no allocation.
#pragma once

namespace myoknee::muscle {

/// Coefficients of the recursive filter
///   u(t) = α·e(t − d) − β1·u(t−1) − β2·u(t−2),  β1 = C1 + C2,  β2 = C1·C2,  α = 1 + β1 + β2,
/// whose poles are z = −C1 and z = −C2 (stable for |C1| < 1, |C2| < 1; unit DC gain by the
/// choice of α). C1, C2 are dimensionless and tied to the EMG sampling rate.
struct ActivationFilter {
  double c1 = -0.5, c2 = -0.5;
  double alpha = 0.25, beta1 = -1, beta2 = 0.25;
  /// Clamp excitations to [0, 1] at the input (current CEINMS). CEINMS at commit 479be7c (2013,
  /// the shared reference outputs) did not clamp.
  bool clampExcitation = true;
};

/// The filter for C1, C2. Throws InputError unless −1 < C1 < 1 and −1 < C2 < 1 (`where` names
/// the muscle or file element in the message).
ActivationFilter makeActivationFilter(double c1, double c2, const char* where = "");

/// State of one muscle's filter: the two previous neural activations and excitations and the
/// number of samples already pushed (CEINMS initialises u(t−1) = u(t−2) = mean of the first two
/// excitations when the third sample arrives, removing the start-up transient).
struct NeuralState {
  double u1 = 0, u2 = 0;  ///< u(t−1), u(t−2)
  double e1 = 0, e2 = 0;  ///< e(t−1), e(t−2)
  long count = 0;         ///< samples pushed so far
};

/// Neural activation u(t) for excitation `e` (clamped to [0, 1] if f.clampExcitation) from `state`,
/// without changing the state (an optimiser can probe a frame).
double neuralActivation(const ActivationFilter& f, const NeuralState& state, double e);

/// Accepts the sample: shifts u(t) and e into the state (u(t−2) ← u(t−1) ← u(t)).
void pushNeural(NeuralState& state, double u, double e);  // e as given to neuralActivation, clamped by the caller

/// One filter step: neuralActivation then pushNeural; returns u(t).
double stepNeural(const ActivationFilter& f, NeuralState& state, double e);

/// Exponential shape (Lloyd & Besier 2003): a = (e^{A·u} − 1)/(e^{A} − 1); A = shape factor
/// (CEINMS calibrates A in (−3, 0); any A is accepted here). For |A| < 1e-6 the linear limit a = u.
double exponentialActivation(double u, double shapeFactor);

/// da/du of the exponential shape: A·e^{A·u}/(e^{A} − 1); 1 for |A| < 1e-6 (the linear limit).
double exponentialActivationSlope(double u, double shapeFactor);

/// Piecewise shape (Manal & Buchanan 2003), precomputed from A ∈ (0, 0.12]:
///   X0 = 0.3085 − A·cos45°, Y0 = 0.3085 + A·cos45°, linear part a = m·u + c for u ≥ X0 with
///   m = (1 − Y0)/(1 − X0), c = Y0 − m·X0; log part a = p·ln(b·u + 1) for u < X0 with
///   b = (e^{Y0/p} − 1)/X0 and p solved (Newton) so the slopes match at X0: m = p·b/(b·X0 + 1).
struct PiecewiseShape {
  double x0 = 0, y0 = 0, m = 0, c = 0, p = 0, b = 0;
};

/// Builds the piecewise shape for A. Throws InputError unless 0 < A < 0.3085/cos45°.
PiecewiseShape makePiecewiseShape(double shapeFactor);

/// a(u) of the piecewise shape; a = 0 where b·u + 1 ≤ 0.
double piecewiseActivation(const PiecewiseShape& s, double u);

/// Excitation at time t − delay from samples (times[i], values[i]), i < n, by linear
/// interpolation, held at the end values outside the sampled range (electromechanical delay).
double delayedExcitation(const double* times, const double* values, long n, double t, double delay);

}  // namespace myoknee::muscle
