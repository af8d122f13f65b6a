// Zero-phase filtering against scipy.signal.sosfiltfilt (tests/fixtures/emg_reference.py) and
// its defining properties: padding length, steady-state start, zero phase.
#include "emg_reference.h"
#include "figures.h"
#include "myoknee/error.h"
#include "myoknee/signal/filtfilt.h"
#include "myoknee/units.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

using namespace myoknee::signal;
using myoknee::test::bandType;
using myoknee::test::emgLikeSignal;
using myoknee::test::readEmgReference;

namespace {

double maxAbs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

}  // namespace

TEST(FiltFilt, OddExtensionIsPointReflection) {
  const std::vector<double> s = {1, 2, 4, 7};
  std::vector<double> out(8);
  oddExtend(s.data(), 4, 2, out.data());
  const std::vector<double> expected = {1 - 3, 1 - 1, 1, 2, 4, 7, 14 - 4, 14 - 2};
  EXPECT_EQ(out, expected);
}

TEST(FiltFilt, PadLengthFollowsScipysRule) {
  // 3 (2 S + 1 - #first-order sections).
  EXPECT_EQ(ZeroPhaseFilter(designButterworth(4, BandType::Lowpass, 6.0, 2000.0)).padLength(), 15);
  EXPECT_EQ(ZeroPhaseFilter(designButterworth(3, BandType::Lowpass, 6.0, 2000.0)).padLength(), 12);
  EXPECT_EQ(ZeroPhaseFilter(designButterworth(1, BandType::Lowpass, 6.0, 2000.0)).padLength(), 6);
  EXPECT_EQ(ZeroPhaseFilter(designButterworth(4, BandType::Bandpass, 30.0, 300.0, 2000.0)).padLength(), 27);
  EXPECT_EQ(ZeroPhaseFilter(Sos{designNotch(50.0, 30.0, 2000.0)}).padLength(), 9);
}

TEST(FiltFilt, SteadyStateStartLeavesAConstantUnchanged) {
  // sosfilt_zi makes a constant input a fixed point: no start-up transient at all.
  const ZeroPhaseFilter lp(designButterworth(4, BandType::Lowpass, 6.0, 2000.0));
  const std::vector<double> c(200, 3.5);
  for (double y : lp.apply(c)) EXPECT_NEAR(y, 3.5, 1e-11);  // rounding of poles near z = 1
  const ZeroPhaseFilter hp(designButterworth(5, BandType::Highpass, 30.0, 2000.0));
  for (double y : hp.apply(c)) EXPECT_NEAR(y, 0.0, 1e-12);
}

TEST(FiltFilt, ZeroPhaseGainIsTheSquaredMagnitude) {
  const double fs = 2000.0;
  const Sos sos = designButterworth(4, BandType::Bandpass, 30.0, 300.0, fs);
  const ZeroPhaseFilter f(sos);
  for (double freq : {20.0, 100.0, 400.0}) {
    std::vector<double> x(4000);
    for (size_t i = 0; i < x.size(); ++i) x[i] = std::sin(2 * myoknee::kPi * freq * static_cast<double>(i) / fs);
    const auto y = f.apply(x);
    const double g = std::pow(sosGain(sos, freq, fs), 2);
    for (size_t i = 1000; i < 3000; ++i) EXPECT_NEAR(y[i], g * x[i], 1e-9) << freq;
  }
}

TEST(FiltFilt, OutputEqualsScipySosfiltfilt) {
  const auto ref = readEmgReference();
  const std::vector<double> x = emgLikeSignal();
  const double scale = maxAbs(x);
  std::vector<double> y(x.size()), work;
  int cases = 0;
  double worst = 0.0;
  for (const auto& r : ref) {
    if (r.key[0] != "filt") continue;
    const auto& d = *std::find_if(ref.begin(), ref.end(), [&](const auto& q) { return q.key[0] == "design" && q.key[1] == r.key[1]; });
    const ZeroPhaseFilter f(designButterworth(std::stoi(d.key[2]), bandType(d.key[3]), std::stod(d.key[4]), std::stod(d.key[5]), std::stod(d.key[6])));
    f.apply(x.data(), static_cast<int>(x.size()), y.data(), work);
    const int stride = std::stoi(r.key[2]);
    ASSERT_EQ(r.groups[0].size(), (x.size() + stride - 1) / stride);
    double dev = 0.0;
    for (size_t k = 0; k < r.groups[0].size(); ++k) dev = std::max(dev, std::abs(y[k * stride] - r.groups[0][k]));
    EXPECT_LT(dev / scale, 5e-13) << r.key[1];  // worst of all 5.9e-14
    worst = std::max(worst, dev / scale);
    ++cases;
  }
  EXPECT_EQ(cases, 9);
  MYOKNEE_FIGURE("filters", cases);
  MYOKNEE_FIGURE("worst_relative_deviation", worst);
  std::cout << "[ figures ] sosfiltfilt vs SciPy on the synthetic EMG: " << cases
            << " filters, max deviation " << worst << " of the signal scale\n";
}

TEST(FiltFilt, TooShortSignalIsAnInputError) {
  const ZeroPhaseFilter lp(designButterworth(4, BandType::Lowpass, 6.0, 2000.0));
  EXPECT_THROW(lp.apply(std::vector<double>(15, 1.0)), myoknee::InputError);
  EXPECT_NO_THROW(lp.apply(std::vector<double>(16, 1.0)));
}
