// Butterworth and notch designs against SciPy (tests/fixtures/emg_reference.py) and against
// the defining properties of the filters.
#include "emg_reference.h"
#include "figures.h"
#include "myoknee/error.h"
#include "myoknee/signal/butterworth.h"
#include "myoknee/units.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

using namespace myoknee::signal;
using myoknee::test::bandType;
using myoknee::test::findRecord;
using myoknee::test::readEmgReference;

namespace {

// Largest |x - y| relative to the largest |y| (the coefficient scale).
double relativeDeviation(const std::vector<double>& x, const std::vector<double>& y) {
  EXPECT_EQ(x.size(), y.size());
  double scale = 0.0, dev = 0.0;
  for (double v : y) scale = std::max(scale, std::abs(v));
  for (size_t i = 0; i < std::min(x.size(), y.size()); ++i) dev = std::max(dev, std::abs(x[i] - y[i]));
  return dev / scale;
}

}  // namespace

TEST(Butterworth, TransferFunctionsEqualScipyForSeveralOrdersAndBands) {
  const auto ref = readEmgReference();
  int cases = 0;
  double worst = 0.0;
  for (const auto& r : ref) {
    if (r.key[0] != "design") continue;
    const int order = std::stoi(r.key[2]);
    const BandType type = bandType(r.key[3]);
    const double f1 = std::stod(r.key[4]), f2 = std::stod(r.key[5]), fs = std::stod(r.key[6]);
    const Sos sos = designButterworth(order, type, f1, f2, fs);
    // Sections: ceil(poles / 2), poles = order (low/high) or 2 order (bands).
    const int poles = (type == BandType::Bandpass || type == BandType::Bandstop) ? 2 * order : order;
    EXPECT_EQ(static_cast<int>(sos.size()), (poles + 1) / 2) << r.key[1];
    const TransferFunction tf = sosToTransferFunction(sos);
    const double db = relativeDeviation(tf.b, r.groups[0]), da = relativeDeviation(tf.a, r.groups[1]);
    EXPECT_LT(db, 2e-14) << r.key[1];  // worst of all 2.8e-15
    EXPECT_LT(da, 2e-14) << r.key[1];
    worst = std::max({worst, db, da});
    ++cases;
  }
  EXPECT_EQ(cases, 12);
  MYOKNEE_FIGURE("designs", cases);
  MYOKNEE_FIGURE("worst_relative_deviation", worst);
  std::cout << "[ figures ] Butterworth designs vs scipy.signal.butter: " << cases
            << " cases, max relative coefficient deviation " << worst << "\n";
}

TEST(Butterworth, NotchEqualsScipyIirnotch) {
  const auto ref = readEmgReference();
  double worst = 0.0;
  for (const auto& r : ref) {
    if (r.key[0] != "notch") continue;
    const SosSection s = designNotch(std::stod(r.key[1]), std::stod(r.key[2]), std::stod(r.key[3]));
    for (int k = 0; k < 3; ++k) {
      worst = std::max(worst, std::abs(s[k] - r.groups[0][k]));
      worst = std::max(worst, std::abs(s[3 + k] - r.groups[1][k]));
    }
  }
  MYOKNEE_FIGURE("worst_deviation", worst);
  EXPECT_LT(worst, 1e-15);  // 2.2e-16
  std::cout << "[ figures ] notch vs scipy.signal.iirnotch: max coefficient deviation " << worst << "\n";
}

TEST(Butterworth, GainIsOneInThePassbandAndHalfPowerAtTheEdges) {
  const double fs = 2000.0;
  for (int order : {1, 2, 3, 4, 7}) {
    const Sos lp = designButterworth(order, BandType::Lowpass, 6.0, fs);
    EXPECT_NEAR(sosGain(lp, 0.0, fs), 1.0, 1e-12);
    EXPECT_NEAR(sosGain(lp, 6.0, fs), 1.0 / std::sqrt(2.0), 1e-12);
    EXPECT_NEAR(sosGain(lp, fs / 2, fs), 0.0, 1e-12);
    const Sos hp = designButterworth(order, BandType::Highpass, 30.0, fs);
    EXPECT_NEAR(sosGain(hp, fs / 2, fs), 1.0, 1e-12);
    EXPECT_NEAR(sosGain(hp, 30.0, fs), 1.0 / std::sqrt(2.0), 1e-12);
    const Sos bp = designButterworth(order, BandType::Bandpass, 30.0, 300.0, fs);
    EXPECT_NEAR(sosGain(bp, std::atan(std::sqrt(std::tan(myoknee::kPi * 30 / fs) * std::tan(myoknee::kPi * 300 / fs))) * fs / myoknee::kPi, fs), 1.0, 1e-12);
    EXPECT_NEAR(sosGain(bp, 30.0, fs), 1.0 / std::sqrt(2.0), 1e-12);
    EXPECT_NEAR(sosGain(bp, 300.0, fs), 1.0 / std::sqrt(2.0), 1e-12);
    const Sos bs = designButterworth(order, BandType::Bandstop, 45.0, 55.0, fs);
    EXPECT_NEAR(sosGain(bs, 0.0, fs), 1.0, 1e-12);
    EXPECT_NEAR(sosGain(bs, 45.0, fs), 1.0 / std::sqrt(2.0), 1e-10);
  }
  // The notch removes its frequency and passes DC; -3 dB at f0 ± f0/(2Q) approximately.
  const Sos notch{designNotch(50.0, 30.0, fs)};
  EXPECT_NEAR(sosGain(notch, 50.0, fs), 0.0, 1e-12);
  EXPECT_NEAR(sosGain(notch, 0.0, fs), 1.0, 1e-12);
  EXPECT_NEAR(sosGain(notch, 50.0 + 50.0 / 60.0, fs), 1.0 / std::sqrt(2.0), 1e-2);
}

TEST(Butterworth, OddOrdersHaveOneFirstOrderSectionFirst) {
  const Sos lp = designButterworth(3, BandType::Lowpass, 10.0, 100.0);
  ASSERT_EQ(lp.size(), 2u);
  EXPECT_EQ(lp[0][2], 0.0);
  EXPECT_EQ(lp[0][5], 0.0);
  EXPECT_NE(lp[1][5], 0.0);
  // All poles inside the unit circle (stable): |a2| < 1 and |a1| < 1 + a2 per section.
  for (const SosSection& s : designButterworth(8, BandType::Bandpass, 20.0, 450.0, 1000.0)) {
    EXPECT_LT(std::abs(s[5]), 1.0);
    EXPECT_LT(std::abs(s[4]), 1.0 + s[5]);
  }
}

TEST(Butterworth, BadDesignsAreInputErrors) {
  using myoknee::InputError;
  EXPECT_THROW(designButterworth(0, BandType::Lowpass, 6.0, 2000.0), InputError);
  EXPECT_THROW(designButterworth(4, BandType::Lowpass, 1000.0, 2000.0), InputError);
  EXPECT_THROW(designButterworth(4, BandType::Bandpass, 30.0, 300.0, 120.0), InputError);
  EXPECT_THROW(designButterworth(4, BandType::Bandpass, 300.0, 30.0, 2000.0), InputError);
  EXPECT_THROW(designButterworth(4, BandType::Lowpass, 6.0, 0.0), InputError);
  EXPECT_THROW(designNotch(50.0, 0.0, 2000.0), InputError);
  EXPECT_THROW(designNotch(60.0, 30.0, 100.0), InputError);
}
