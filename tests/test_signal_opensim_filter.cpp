// OpenSim's coordinate preprocessing: Signal::Pad, Signal::LowpassIIR, quintic GCV splines.
#include "myoknee/error.h"
#include "myoknee/signal/opensim_filter.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include "myoknee/units.h"
#include <vector>

using namespace myoknee::signal;

namespace {

using myoknee::kPi;

// |H|^2 of the forward-backward digital Butterworth of order 3 at frequency f.
double zeroPhaseGain(double f, double fc, double T) {
  const double r = std::tan(kPi * f * T) / std::tan(kPi * fc * T);
  return 1.0 / (1.0 + std::pow(r, 6));
}

}  // namespace

TEST(OpenSimFilter, PadReflectsAndNegatesAboutTheEnds) {
  const std::vector<double> s = {1, 2, 4, 7};
  const std::vector<double> p = padLikeOpenSim(s, 2);
  // 2*s0 - s2, 2*s0 - s1, s..., 2*s3 - s2, 2*s3 - s1
  const std::vector<double> expected = {1 - 3, 1 - 1, 1, 2, 4, 7, 14 - 4, 14 - 2};
  ASSERT_EQ(p.size(), expected.size());
  for (size_t i = 0; i < p.size(); ++i) EXPECT_DOUBLE_EQ(p[i], expected[i]);
  // Uniform times stay uniform.
  const std::vector<double> t = padLikeOpenSim(std::vector<double>{0.0, 0.01, 0.02, 0.03, 0.04}, 2);
  for (size_t i = 1; i < t.size(); ++i) EXPECT_NEAR(t[i] - t[i - 1], 0.01, 1e-15);
  EXPECT_THROW(padLikeOpenSim(s, 4), myoknee::InputError);
  EXPECT_EQ(padLikeOpenSim(s, 0), s);
}

TEST(OpenSimFilter, ButterworthMatchesScipy) {
  // Reference numbers printed by tests/fixtures/butter3_reference.py (scipy.signal.butter(3, fc/(fs/2))).
  struct Case {
    double fs, fc;
    std::array<double, 4> num, den;
  };
  const Case cases[] = {
      {100.0, 6.0,
       {0.0047505236109808618, 0.014251570832942585, 0.014251570832942585, 0.0047505236109808618},
       {1, -2.250085081726394, 1.756401381785953, -0.46831211117171223}},
      {1000.0, 10.0,
       {2.914649446569766e-05, 8.7439483397092985e-05, 8.7439483397092985e-05, 2.914649446569766e-05},
       {1, -2.8743568926774841, 2.7564831952256954, -0.88189313059248553}},
      {120.0, 50.0,
       {0.58867513459481269, 1.7660254037844381, 1.7660254037844381, 0.58867513459481269},
       {1, 1.9629909152447276, 1.3999999999999999, 0.34641016151377541}},
  };
  for (const Case& c : cases) {
    const Butterworth3 f = butterworth3LikeOpenSim(1.0 / c.fs, c.fc);
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(f.a[k], c.num[k], 1e-14 * std::max(1.0, std::abs(c.num[k])));
      EXPECT_NEAR(f.b[k], c.den[k], 1e-14 * std::max(1.0, std::abs(c.den[k])));
    }
  }
  // At or above Nyquist the cutoff becomes 0.49 fs, as OpenSim does.
  EXPECT_DOUBLE_EQ(butterworth3LikeOpenSim(1.0 / 120.0, 70.0).cutoff, 0.49 * 120.0);
}

TEST(OpenSimFilter, ZeroPhaseLowpassPassesLowAndStopsHighFrequencies) {
  const double fs = 100.0, T = 1.0 / fs, fc = 6.0;
  const int n = 1000;
  for (double f : {1.0, 6.0, 20.0}) {
    std::vector<double> s(n);
    for (int i = 0; i < n; ++i) s[i] = std::sin(2 * kPi * f * i * T);
    const std::vector<double> y = lowpassIIRLikeOpenSim(s, T, fc);
    const double g = zeroPhaseGain(f, fc, T);
    // Away from the start-up transients the output is g * input, in phase.
    for (int i = 300; i < 700; ++i) EXPECT_NEAR(y[i], g * s[i], 2e-3) << "f=" << f << " i=" << i;
  }
  EXPECT_NEAR(zeroPhaseGain(1.0, fc, T), 1.0, 1e-4);
  EXPECT_NEAR(zeroPhaseGain(6.0, fc, T), 0.5, 1e-12);  // -6 dB at the cutoff (two passes)
  EXPECT_LT(zeroPhaseGain(20.0, fc, T), 1e-3);
}

TEST(OpenSimFilter, FirstThreeSamplesStartEachPass) {
  // OpenSim copies the first three samples into the output of each pass: a constant signal
  // passes unchanged (unit DC gain, no start-up transient).
  const std::vector<double> s(50, 3.25);
  const std::vector<double> y = lowpassIIRLikeOpenSim(s, 0.01, 6.0);
  for (double v : y) EXPECT_NEAR(v, 3.25, 1e-12);
  EXPECT_THROW(lowpassIIRLikeOpenSim(std::vector<double>{1, 2, 3}, 0.01, 6.0), myoknee::InputError);
}

TEST(OpenSimFilter, SplineKinematicsWithoutFilterDifferentiatesTheData) {
  const int n = 101;
  std::vector<double> t(n);
  Eigen::MatrixXd q(n, 2);
  for (int i = 0; i < n; ++i) {
    t[i] = 0.01 * i;
    q(i, 0) = std::sin(2 * kPi * t[i]);
    q(i, 1) = 0.3 * t[i] * t[i];
  }
  const std::vector<double> at = {0.2, 0.5, 0.735};
  const SplinedKinematics k = splineKinematicsLikeOpenSim(t, q, -1.0, at);
  for (size_t i = 0; i < at.size(); ++i) {
    const double w = 2 * kPi, x = at[i];
    EXPECT_NEAR(k.q(i, 0), std::sin(w * x), 1e-9);
    EXPECT_NEAR(k.qdot(i, 0), w * std::cos(w * x), 1e-6);
    EXPECT_NEAR(k.qddot(i, 0), -w * w * std::sin(w * x), 1e-3);
    EXPECT_NEAR(k.q(i, 1), 0.3 * x * x, 1e-12);
    EXPECT_NEAR(k.qdot(i, 1), 0.6 * x, 1e-10);
    EXPECT_NEAR(k.qddot(i, 1), 0.6, 1e-7);
  }
}

TEST(OpenSimFilter, SplineKinematicsWithFilterScalesBySquaredGain) {
  const int n = 301;
  const double T = 0.01, fc = 3.0, f = 2.0;
  std::vector<double> t(n);
  Eigen::MatrixXd q(n, 1);
  for (int i = 0; i < n; ++i) {
    t[i] = T * i;
    q(i, 0) = std::sin(2 * kPi * f * t[i]);
  }
  const FilteredTable table = padAndLowpassLikeOpenSim(t, q, fc);
  EXPECT_EQ(table.time.size(), static_cast<size_t>(n + 2 * (n / 2)));
  EXPECT_NEAR(table.time.front(), -T * (n / 2), 1e-12);
  const std::vector<double> at = {1.0, 1.5, 2.0};
  const SplinedKinematics k = splineKinematicsLikeOpenSim(t, q, fc, at);
  const double g = zeroPhaseGain(f, fc, T), w = 2 * kPi * f;
  for (size_t i = 0; i < at.size(); ++i) {
    EXPECT_NEAR(k.q(i, 0), g * std::sin(w * at[i]), 2e-3);
    EXPECT_NEAR(k.qdot(i, 0), g * w * std::cos(w * at[i]), 3e-2);
  }
}

TEST(OpenSimFilter, NonUniformTimesAreResampledAtTheSmallestStep) {
  const int n = 60;
  std::vector<double> t(n);
  Eigen::MatrixXd q(n, 1);
  for (int i = 0; i < n; ++i) {
    t[i] = 0.01 * i + (i % 7 == 3 ? 0.002 : 0.0);
    q(i, 0) = std::cos(t[i]);
  }
  const FilteredTable table = padAndLowpassLikeOpenSim(t, q, 6.0);
  for (size_t i = 1; i < table.time.size(); ++i) EXPECT_NEAR(table.time[i] - table.time[i - 1], 0.008, 1e-12);
  const SplinedKinematics k = splineKinematicsLikeOpenSim(t, q, 6.0, std::vector<double>{0.3});
  EXPECT_NEAR(k.q(0, 0), std::cos(0.3), 1e-3);
  EXPECT_THROW(splineKinematicsLikeOpenSim(std::vector<double>{0, 1}, q, -1, std::vector<double>{0.0}),
               myoknee::InputError);
}

// A cut-off at or above the Nyquist frequency, 0 Hz, NaN or infinity is refused, naming the file
// (OpenSim clamps the first to 0.49 fs without a word; NaN reached the spline fit as "GCVSpline:
// point 0 is not finite"); a negative one means no filter. Times whose smallest step would make
// OpenSim's resampling unbounded are refused before anything is allocated.
TEST(OpenSimFilter, CutOffsOutsideTheBandAndUnboundedResamplingAreRefused) {
  std::vector<double> t(40);
  for (size_t i = 0; i < t.size(); ++i) t[i] = i / 120.0;
  myoknee::signal::requireLowpassCutoff(6, t, "q.mot");
  myoknee::signal::requireLowpassCutoff(-1, t, "q.mot");
  myoknee::signal::requireLowpassCutoff(59.9, t, "q.mot");
  myoknee::test::expectInputError([&] { myoknee::signal::requireLowpassCutoff(60, t, "q.mot"); },
                                  {"q.mot: low-pass cut-off 60 Hz is at or above the Nyquist frequency 60 Hz", "120 Hz",
                                   "OpenSim would quietly filter at 58.8 Hz", "expected a cut-off below 60 Hz"});
  myoknee::test::expectInputError([&] { myoknee::signal::requireLowpassCutoff(1000, t, "q.mot"); }, {"1000 Hz is at or above"});
  for (double bad : {0.0, std::nan(""), std::numeric_limits<double>::infinity()})
    myoknee::test::expectInputError([&] { myoknee::signal::requireLowpassCutoff(bad, t, "q.mot"); }, {"q.mot: low-pass cut-off", "expected a cut-off > 0 Hz"});
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(40, 1);
  myoknee::test::expectInputError([&] { padAndLowpassLikeOpenSim(t, q, 60.0); }, {"Nyquist"});
  // One step of 1e-12 s among 1/120 s ones: OpenSim resamples everything at 1e-12 s.
  std::vector<double> u = t;
  u[1] = 1e-12;
  myoknee::test::expectInputError([&] { padAndLowpassLikeOpenSim(u, q, 1e-6); }, {"resampling at the smallest time step", "frames"});
}
