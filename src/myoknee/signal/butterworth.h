// Digital IIR filter design: Butterworth (any order; low-pass, high-pass, band-pass, band-stop)
// by the bilinear transform with prewarping, as second-order sections, and the second-order IIR
// notch. The designs equal scipy.signal.butter(N, Wn, btype, fs=fs) and scipy.signal.iirnotch.
//
// Butterworth (Oppenheim & Schafer, Discrete-Time Signal Processing, 3rd ed., §7.2; the steps
// of scipy.signal.iirfilter):
//  1. analog prototype of order N: no zeros, poles p_k = -exp(i pi (2k - N + 1) / (2N)),
//     k = 0..N-1 (the left half of the unit circle), gain 1;
//  2. prewarp each digital edge f (Hz) to the analog frequency w = 2 fs' tan(pi f / fs) with
//     fs' = 2 (SciPy designs at a normalised rate of 2 and so do we: the result is the same);
//  3. frequency transform of the prototype (zeros z, poles p, gain k; d = #p - #z):
//     low-pass  s -> s / w:       z w, p w, k w^d;
//     high-pass s -> w / s:       w / z, w / p, d zeros at 0, k Re(prod(-z) / prod(-p));
//     band-pass s -> (s^2 + w0^2) / (s B), w0 = sqrt(w1 w2), B = w2 - w1: each root r becomes
//               r B/2 ± sqrt((r B/2)^2 - w0^2), d zeros at 0, k B^d;
//     band-stop s -> s B / (s^2 + w0^2): each root r becomes (B/2)/r ± sqrt(((B/2)/r)^2 - w0^2),
//               d zeros at ±i w0, k Re(prod(-z) / prod(-p));
//  4. bilinear transform z = (2fs' + s) / (2fs' - s): each root r -> (2fs' + r) / (2fs' - r),
//     d zeros at -1, k Re(prod(2fs' - z) / prod(2fs' - p));
//  5. roots grouped into second-order sections: each complex-conjugate pole pair with a pair of
//     zeros (band-pass: one zero at +1 and one at -1 per section), a real pole left over from an
//     odd order forms a first-order section (b2 = a2 = 0), placed first; the gain goes into the
//     first section. (The sections may be grouped differently from SciPy's zpk2sos; the filter,
//     its transfer function and its zero-phase output are the same.)
// The band filters have 2N poles (N is the prototype order, as in SciPy).
#pragma once

#include <array>
#include <vector>

namespace myoknee::signal {

/// One second-order section {b0, b1, b2, a0, a1, a2} with a0 = 1, in SciPy's sos row layout:
/// H(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2).
using SosSection = std::array<double, 6>;
using Sos = std::vector<SosSection>;

enum class BandType { Lowpass, Highpass, Bandpass, Bandstop };

/// Butterworth filter of prototype order `order` >= 1 for sampling rate fs (Hz). Low-/high-pass
/// use f1 (Hz); band-pass/-stop use f1 < f2 (Hz). Edges must lie in (0, fs/2).
/// Throws InputError (naming the bad value) otherwise.
Sos designButterworth(int order, BandType type, double f1, double f2, double fs);
inline Sos designButterworth(int order, BandType type, double f, double fs) { return designButterworth(order, type, f, 0.0, fs); }

/// Second-order IIR notch at f0 (Hz) with quality factor Q = f0 / (-3 dB bandwidth), as
/// scipy.signal.iirnotch(f0, Q, fs): with w0 = 2 pi f0 / fs and beta = tan(w0 / (2Q)),
/// g = 1 / (1 + beta), b = g [1, -2 cos w0, 1], a = [1, -2 g cos w0, 2g - 1].
/// Throws InputError unless 0 < f0 < fs/2 and Q > 0.
SosSection designNotch(double f0, double Q, double fs);

/// Transfer function (b, a) of a cascade: the product of the section polynomials in z^-1
/// (a[0] = 1), for comparisons with scipy.signal.butter(..., output='ba').
struct TransferFunction {
  std::vector<double> b, a;
};
TransferFunction sosToTransferFunction(const Sos& sos);

/// |H(e^{i 2 pi f / fs})| of a cascade.
double sosGain(const Sos& sos, double f, double fs);

}  // namespace myoknee::signal
