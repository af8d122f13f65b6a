#include "myoknee/signal/butterworth.h"

#include "myoknee/error.h"
#include "myoknee/units.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>

namespace myoknee::signal {

namespace {

using Complex = std::complex<double>;

// Roots and gain of a rational transfer function (analog or digital).
struct Zpk {
  std::vector<Complex> z, p;
  double k = 1.0;
};

// Re(prod(a - z_i) / prod(a - p_i)): the gain factor of the transforms (a = 0 gives prod(-z)/prod(-p)).
double gainRatio(const Zpk& f, Complex a) {
  Complex num = 1.0, den = 1.0;
  for (const Complex& z : f.z) num *= a - z;
  for (const Complex& p : f.p) den *= a - p;
  return (num / den).real();
}

// Step 1: the analog Butterworth prototype of order n (cutoff 1 rad/s).
Zpk prototype(int n) {
  Zpk f;
  for (int m = -n + 1; m < n; m += 2) f.p.push_back(-std::exp(Complex(0.0, kPi * m / (2.0 * n))));
  return f;
}

// Step 3: the frequency transforms (w: edge of low-/high-pass; w0, bw: centre and width of a band).
Zpk toLowpass(Zpk f, double w) {
  const int d = static_cast<int>(f.p.size() - f.z.size());
  for (Complex& z : f.z) z *= w;
  for (Complex& p : f.p) p *= w;
  f.k *= std::pow(w, d);
  return f;
}

Zpk toHighpass(const Zpk& f, double w) {
  const int d = static_cast<int>(f.p.size() - f.z.size());
  Zpk g;
  g.k = f.k * gainRatio(f, 0.0);
  for (const Complex& z : f.z) g.z.push_back(w / z);
  for (const Complex& p : f.p) g.p.push_back(w / p);
  g.z.insert(g.z.end(), static_cast<size_t>(d), Complex(0.0));
  return g;
}

// Each root r -> c ± sqrt(c^2 - w0^2) with c = r bw/2 (band-pass) or c = (bw/2)/r (band-stop).
void splitRoots(const std::vector<Complex>& in, std::vector<Complex>& out, double w0, double bw, bool stop) {
  std::vector<Complex> minus;
  for (const Complex& r : in) {
    const Complex c = stop ? (bw / 2.0) / r : r * (bw / 2.0);
    const Complex s = std::sqrt(c * c - w0 * w0);
    out.push_back(c + s);
    minus.push_back(c - s);
  }
  out.insert(out.end(), minus.begin(), minus.end());
}

Zpk toBand(const Zpk& f, double w0, double bw, bool stop) {
  const int d = static_cast<int>(f.p.size() - f.z.size());
  Zpk g;
  splitRoots(f.z, g.z, w0, bw, stop);
  splitRoots(f.p, g.p, w0, bw, stop);
  if (stop) {
    g.k = f.k * gainRatio(f, 0.0);
    g.z.insert(g.z.end(), static_cast<size_t>(d), Complex(0.0, w0));
    g.z.insert(g.z.end(), static_cast<size_t>(d), Complex(0.0, -w0));
  } else {
    g.k = f.k * std::pow(bw, d);
    g.z.insert(g.z.end(), static_cast<size_t>(d), Complex(0.0));
  }
  return g;
}

// Step 4: the bilinear transform at sampling rate fs.
Zpk bilinear(const Zpk& f, double fs) {
  const double fs2 = 2.0 * fs;
  const int d = static_cast<int>(f.p.size() - f.z.size());
  Zpk g;
  g.k = f.k * gainRatio(f, fs2);
  for (const Complex& z : f.z) g.z.push_back((fs2 + z) / (fs2 - z));
  for (const Complex& p : f.p) g.p.push_back((fs2 + p) / (fs2 - p));
  g.z.insert(g.z.end(), static_cast<size_t>(d), Complex(-1.0));
  return g;
}

// Splits roots into the upper members of complex-conjugate pairs and the real roots (sorted).
void classify(const std::vector<Complex>& roots, std::vector<Complex>& upper, std::vector<double>& real) {
  for (const Complex& r : roots) {
    if (std::abs(r.imag()) <= 1e-10 * std::max(1.0, std::abs(r))) real.push_back(r.real());
    else if (r.imag() > 0.0) upper.push_back(r);
  }
  std::sort(real.begin(), real.end());
}

// Step 5: second-order sections from digital roots (see the header).
Sos toSections(const Zpk& f) {
  std::vector<Complex> pc, zc;
  std::vector<double> pr, zr;
  classify(f.p, pc, pr);
  classify(f.z, zc, zr);
  // Section denominators: a first-order one (odd real pole count), complex pairs, real pairs.
  std::vector<std::array<double, 2>> den;
  bool firstOrder = false;
  if (pr.size() % 2 == 1) {
    firstOrder = true;
    den.push_back({-pr[pr.size() / 2], 0.0});
    pr.erase(pr.begin() + static_cast<long>(pr.size() / 2));
  }
  for (const Complex& p : pc) den.push_back({-2.0 * p.real(), std::norm(p)});
  for (size_t i = 0; i < pr.size(); i += 2) den.push_back({-(pr[i] + pr[i + 1]), pr[i] * pr[i + 1]});
  // Section numerators in the same count: one real zero for the first-order section, then
  // conjugate zero pairs, then real zeros paired smallest with largest (±1 in a band-pass).
  std::vector<std::array<double, 2>> num;
  if (firstOrder) {
    num.push_back({-zr[zr.size() / 2], 0.0});
    zr.erase(zr.begin() + static_cast<long>(zr.size() / 2));
  }
  for (const Complex& z : zc) num.push_back({-2.0 * z.real(), std::norm(z)});
  for (size_t i = 0, j = zr.size(); i + 1 < j; ++i, --j) num.push_back({-(zr[i] + zr[j - 1]), zr[i] * zr[j - 1]});
  if (num.size() != den.size()) throw std::logic_error("toSections: zeros and poles do not pair into sections");
  Sos sos(den.size());
  for (size_t s = 0; s < sos.size(); ++s) {
    const double g = s == 0 ? f.k : 1.0;
    sos[s] = {g, g * num[s][0], g * num[s][1], 1.0, den[s][0], den[s][1]};
  }
  return sos;
}

void checkEdge(double f, double fs, const char* what) {
  if (!(f > 0.0 && f < 0.5 * fs))
    throw InputError(fmt::format("Butterworth design: {} {} Hz must lie in (0, {}) (half the sampling rate {} Hz)", what, f, 0.5 * fs, fs));
}

}  // namespace

Sos designButterworth(int order, BandType type, double f1, double f2, double fs) {
  if (order < 1) throw InputError(fmt::format("Butterworth design: order {} must be at least 1", order));
  if (!(fs > 0.0)) throw InputError(fmt::format("Butterworth design: sampling rate {} Hz must be positive", fs));
  const bool band = type == BandType::Bandpass || type == BandType::Bandstop;
  checkEdge(f1, fs, band ? "lower edge" : "cutoff");
  if (band) {
    checkEdge(f2, fs, "upper edge");
    if (!(f1 < f2)) throw InputError(fmt::format("Butterworth design: band edges {} and {} Hz must increase", f1, f2));
  }
  // Step 2, at the normalised rate 2 of SciPy: w = 4 tan(pi f / fs).
  const double rate = 2.0;
  const double w1 = 2.0 * rate * std::tan(kPi * f1 / fs);
  const double w2 = band ? 2.0 * rate * std::tan(kPi * f2 / fs) : 0.0;
  const Zpk proto = prototype(order);
  Zpk analog;
  switch (type) {
    case BandType::Lowpass: analog = toLowpass(proto, w1); break;
    case BandType::Highpass: analog = toHighpass(proto, w1); break;
    case BandType::Bandpass: analog = toBand(proto, std::sqrt(w1 * w2), w2 - w1, false); break;
    case BandType::Bandstop: analog = toBand(proto, std::sqrt(w1 * w2), w2 - w1, true); break;
  }
  return toSections(bilinear(analog, rate));
}

SosSection designNotch(double f0, double Q, double fs) {
  if (!(fs > 0.0)) throw InputError(fmt::format("notch design: sampling rate {} Hz must be positive", fs));
  if (!(f0 > 0.0 && f0 < 0.5 * fs))
    throw InputError(fmt::format("notch design: frequency {} Hz must lie in (0, {}) (half the sampling rate {} Hz)", f0, 0.5 * fs, fs));
  if (!(Q > 0.0)) throw InputError(fmt::format("notch design: quality factor {} must be positive", Q));
  // scipy.signal.iirnotch, term by term (gb = 1/sqrt(2) is the -3 dB level of the bandwidth).
  const double w0n = 2.0 * f0 / fs;
  const double bw = w0n / Q * kPi, w0 = w0n * kPi;
  const double gb = 1.0 / std::sqrt(2.0);
  const double beta = (std::sqrt(1.0 - gb * gb) / gb) * std::tan(bw / 2.0);
  const double g = 1.0 / (1.0 + beta);
  return {g, -2.0 * g * std::cos(w0), g, 1.0, -2.0 * g * std::cos(w0), 2.0 * g - 1.0};
}

TransferFunction sosToTransferFunction(const Sos& sos) {
  TransferFunction tf{{1.0}, {1.0}};
  auto multiply = [](std::vector<double>& p, const double* q) {
    std::vector<double> r(p.size() + 2, 0.0);
    for (size_t i = 0; i < p.size(); ++i)
      for (int j = 0; j < 3; ++j) r[i + static_cast<size_t>(j)] += p[i] * q[j];
    p = std::move(r);
  };
  for (const SosSection& s : sos) {
    multiply(tf.b, s.data());
    multiply(tf.a, s.data() + 3);
  }
  // First-order sections leave trailing zeros; drop those present in both polynomials.
  while (tf.a.size() > 1 && tf.b.size() > 1 && tf.a.back() == 0.0 && tf.b.back() == 0.0) {
    tf.a.pop_back();
    tf.b.pop_back();
  }
  return tf;
}

double sosGain(const Sos& sos, double f, double fs) {
  const Complex zi = std::exp(Complex(0.0, -2.0 * kPi * f / fs));  // z^-1
  Complex h = 1.0;
  for (const SosSection& s : sos) h *= (s[0] + zi * (s[1] + zi * s[2])) / (s[3] + zi * (s[4] + zi * s[5]));
  return std::abs(h);
}

}  // namespace myoknee::signal
