// The EMG pipeline: against SciPy on a synthetic raw EMG, normalisation and resampling on the
// CEINMS Running1 envelopes, the channel → muscle map on dm-bouncy with P1_lenhart2015, and
// bad input (missing channel, NaN, times outside the EMG, filters above Nyquist).
#include "emg_reference.h"
#include "figures.h"
#include "myoknee/error.h"
#include "myoknee/io/emg_map.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/io/ceinms.h"
#include "myoknee/signal/emg.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

using namespace myoknee::signal;
using myoknee::InputError;
using myoknee::io::EmgMap;
using myoknee::io::Table;
using myoknee::test::dataPath;
using myoknee::test::emgLikeSignal;

namespace {

// A table of one channel per entry of `channels`, all holding x scaled by the entry's factor.
Table makeTable(const std::vector<double>& x, double fs, const std::vector<std::pair<std::string, double>>& channels,
                const std::string& source) {
  Table t;
  t.name = "synthetic";
  t.source = source;
  t.time.resize(x.size());
  for (size_t i = 0; i < x.size(); ++i) t.time[i] = static_cast<double>(i) / fs;
  t.data.resize(static_cast<Eigen::Index>(x.size()), static_cast<Eigen::Index>(channels.size()));
  for (size_t c = 0; c < channels.size(); ++c) {
    t.labels.push_back(channels[c].first);
    for (size_t i = 0; i < x.size(); ++i) t.data(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(c)) = channels[c].second * x[i];
  }
  return t;
}

EmgMap makeMap(const std::vector<std::pair<std::string, std::string>>& pairs) {
  EmgMap m;
  m.source = "map.csv";
  int line = 2;
  for (const auto& [c, mu] : pairs) m.entries.push_back({c, mu, line++});
  return m;
}

// CEINMS's own data files: "datacolumns N", "datarows R", then labels and rows (no endheader).

}  // namespace

TEST(Emg, RawPipelineEqualsScipy) {
  const auto ref = myoknee::test::readEmgReference();
  const std::vector<double> x = emgLikeSignal();
  const Table trial = makeTable(x, myoknee::test::kReferenceRate, {{"ch", 1.0}}, "synthetic.sto");
  const auto& env = myoknee::test::findRecord(ref, "emg", "envelope").groups.at(0);
  const double envMax = myoknee::test::findRecord(ref, "emg", "envelope_max").groups.at(0).at(0);
  const int stride = 20;
  const EmgSettings s;  // 30–300 Hz order 4, notch 50 Hz Q 30, low-pass 6 Hz order 4
  // The input is the script's, and so are the band-pass and notch stages.
  auto stageDeviation = [&](const std::vector<double>& y, const char* stage) {
    const auto& r = myoknee::test::findRecord(ref, "emg", stage).groups.at(0);
    double d = 0.0, scale = 0.0;
    for (size_t k = 0; k < r.size(); ++k) {
      d = std::max(d, std::abs(y[k * stride] - r[k]));
      scale = std::max(scale, std::abs(r[k]));
    }
    return d / scale;
  };
  EXPECT_LT(stageDeviation(x, "input"), 1e-15);
  const auto bp = ZeroPhaseFilter(designButterworth(4, BandType::Bandpass, 30.0, 300.0, 2000.0)).apply(x);
  const auto notched = ZeroPhaseFilter(Sos{designNotch(50.0, 30.0, 2000.0)}).apply(bp);
  EXPECT_LT(stageDeviation(bp, "bandpass"), 1e-13);  // 1.2e-14
  EXPECT_LT(stageDeviation(notched, "notch"), 1e-12);  // 2.1e-13
  std::cout << "[ figures ] EMG stages vs SciPy: band-pass " << stageDeviation(bp, "bandpass") << ", notch "
            << stageDeviation(notched, "notch") << " of their peaks\n";
  const Eigen::MatrixXd e = calcEnvelopes(trial, {"ch"}, s);
  double dev = 0.0;
  for (size_t k = 0; k < env.size(); ++k) dev = std::max(dev, std::abs(e(static_cast<Eigen::Index>(k * stride), 0) - env[k]));
  MYOKNEE_FIGURE("envelope_deviation", dev / envMax);
  EXPECT_LT(dev / envMax, 2e-12);  // 3.8e-13
  EXPECT_NEAR(e.maxCoeff(), envMax, 2e-12 * envMax);

  // Normalised and mapped to two muscles: env / max, in [0, 1] up to the low-pass undershoot.
  const EmgExcitations r = calcExcitations(trial, {}, makeMap({{"ch", "m1"}, {"ch", "m2"}}), {}, nullptr, s);
  ASSERT_EQ(r.excitations.labels, (std::vector<std::string>{"m1", "m2"}));
  double devNorm = 0.0;
  for (size_t k = 0; k < env.size(); ++k)
    devNorm = std::max(devNorm, std::abs(r.excitations.data(static_cast<Eigen::Index>(k * stride), 1) - env[k] / envMax));
  EXPECT_LT(devNorm, 2e-12);  // 3.5e-13
  EXPECT_DOUBLE_EQ(r.largest, 1.0);
  EXPECT_GT(r.smallest, -0.05);
  std::cout << "[ figures ] EMG pipeline vs SciPy (band-pass, notch, |x|, low-pass): max deviation " << dev / envMax
            << " of the envelope peak; normalised: " << devNorm << "; range [" << r.smallest << ", " << r.largest << "]\n";
}

TEST(Emg, MvcMaximaNormaliseAndValuesAboveOneAreReportedAndClamped) {
  const std::vector<double> x = emgLikeSignal();
  const Table trial = makeTable(x, 2000.0, {{"a", 1.0}, {"b", 1.0}}, "trial.sto");
  // An MVC with channel a twice as strong and b half as strong as in the trial.
  const Table mvc = makeTable(x, 2000.0, {{"a", 2.0}, {"b", 0.5}}, "mvc.sto");
  const EmgMap map = makeMap({{"a", "ma"}, {"b", "mb"}});
  EmgSettings s;
  const EmgExcitations r = calcExcitations(trial, {mvc}, map, {}, nullptr, s);
  const double trialMax = calcEnvelopes(trial, {"a"}, s).maxCoeff();
  EXPECT_NEAR(r.maxima[0], 2.0 * trialMax, 1e-12 * trialMax);
  EXPECT_EQ(r.maximumFrom[0], "mvc.sto");
  EXPECT_NEAR(r.maxima[1], trialMax, 1e-12 * trialMax);
  EXPECT_EQ(r.maximumFrom[1], "trial.sto");
  EXPECT_NEAR(r.excitations.data.col(0).maxCoeff(), 0.5, 1e-12);
  EXPECT_NEAR(r.excitations.data.col(1).maxCoeff(), 1.0, 1e-12);
  // Normalised by the MVC alone, channel b reaches 2: warned about and clamped to 1 by default,
  // kept as computed with clamp = false.
  s.trialInMaximum = false;
  const EmgExcitations m = calcExcitations(trial, {mvc}, map, {}, nullptr, s);
  EXPECT_NEAR(m.largest, 1.0, 1e-12);
  const bool warned = std::any_of(m.warnings.begin(), m.warnings.end(), [](const std::string& w) {
    return w.find("channel 'b'") != std::string::npos && w.find("above 1") != std::string::npos &&
           w.find("clamped") != std::string::npos;
  });
  EXPECT_TRUE(warned);
  s.clamp = false;
  const EmgExcitations kept = calcExcitations(trial, {mvc}, map, {}, nullptr, s);
  EXPECT_NEAR(kept.largest, 2.0, 1e-12);
}

TEST(Emg, CeinmsRunning1EnvelopesNormaliseAndResampleToTheLmtTimes) {
  MYOKNEE_REQUIRE_DATA("ceinms/TestData/unix/_Running1_/emg.txt");
  const Table emg = myoknee::io::readCeinmsTable(dataPath("ceinms/TestData/unix/_Running1_/emg.txt"));
  const Table lmt = myoknee::io::readCeinmsTable(dataPath("ceinms/TestData/unix/_Running1_/lmt.txt"));
  ASSERT_EQ(emg.labels.size(), 16u);
  EXPECT_NEAR(uniformSamplingRate(emg), 2000.0, 1e-6);
  EmgMap map;
  map.source = "identity";
  for (const auto& c : emg.labels) map.entries.push_back({c, c, 0});
  EmgSettings s;
  s.raw = false;
  const EmgExcitations r = calcExcitations(emg, {}, map, {}, &lmt.time, s);
  ASSERT_EQ(r.excitations.rows(), lmt.rows());
  ASSERT_EQ(r.excitations.labels, emg.labels);
  // The 250 Hz lmt times fall on every 8th EMG sample: interpolation returns the samples.
  double dev = 0.0;
  for (Eigen::Index i = 0; i < lmt.rows(); ++i) {
    const auto k = static_cast<Eigen::Index>(std::lround((lmt.time[static_cast<size_t>(i)] - emg.time.front()) * 2000.0));
    ASSERT_NEAR(emg.time[static_cast<size_t>(k)], lmt.time[static_cast<size_t>(i)], 1e-9);
    for (Eigen::Index c = 0; c < emg.data.cols(); ++c)
      dev = std::max(dev, std::abs(r.excitations.data(i, c) - emg.data(k, c) / r.maxima[static_cast<size_t>(c)]));
  }
  MYOKNEE_FIGURE("rows", emg.rows());
  MYOKNEE_FIGURE("lmt_rows", lmt.rows());
  MYOKNEE_FIGURE("deviation", dev);
  MYOKNEE_FIGURE("smallest", r.smallest);
  MYOKNEE_FIGURE("largest", r.largest);
  EXPECT_EQ(dev, 0.0);  // the lmt times are EMG samples
  for (size_t c = 0; c < r.maxima.size(); ++c) EXPECT_EQ(r.maxima[c], emg.data.col(static_cast<Eigen::Index>(c)).maxCoeff());
  EXPECT_GE(r.smallest, 0.0);
  EXPECT_LE(r.largest, 1.0);
  EXPECT_TRUE(r.warnings.empty());
  // Midway between two samples: the mean of the neighbours.
  const std::vector<double> mid{emg.time[100] + 0.00025};
  const Eigen::MatrixXd v = resampleLinear(emg.time, emg.data, mid, emg.source);
  EXPECT_NEAR(v(0, 3), 0.5 * (emg.data(100, 3) + emg.data(101, 3)), 1e-15);
  std::cout << "[ figures ] CEINMS Running1 emg.txt: " << emg.rows() << " rows at 2000 Hz resampled to " << lmt.rows()
            << " lmt times (3.164–3.472 s); max interpolation deviation " << dev << "; normalised range [" << r.smallest
            << ", " << r.largest << "]\n";
  // Requested times beyond the EMG are an error naming the file.
  const std::vector<double> late{emg.time.back() + 0.01};
  try {
    resampleLinear(emg.time, emg.data, late, emg.source);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("emg.txt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("outside the EMG"), std::string::npos) << e.what();
  }
}

TEST(Emg, DmBouncyMapOnP1Lenhart2015) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_emg.sto");
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const Table emg = myoknee::io::readSto(dataPath("dm-bouncy/trial/DM_bouncy1_1_emg.sto"));
  const Table ik = myoknee::io::readSto(dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot"));
  const EmgMap map = myoknee::io::readEmgMap(dataPath("dm-bouncy/trial/emg_to_muscle_map.csv"));
  const auto spec = myoknee::io::readOsim(dataPath("dm-bouncy/model/P1_lenhart2015.osim"));
  std::vector<std::string> muscles;
  for (const auto& m : spec.muscles) muscles.push_back(m.name);
  EmgSettings s;
  s.raw = false;
  const EmgExcitations r = calcExcitations(emg, {}, map, muscles, &ik.time, s);
  MYOKNEE_FIGURE("muscles", muscles.size());
  MYOKNEE_FIGURE("channels", r.channels.size());
  MYOKNEE_FIGURE("muscles_with_emg", r.excitations.labels.size());
  MYOKNEE_FIGURE("muscles_without_emg", r.musclesWithoutEmg.size());
  EXPECT_EQ(muscles.size(), 44u);
  EXPECT_EQ(r.channels.size(), 15u);
  EXPECT_EQ(r.excitations.labels.size(), 23u);
  EXPECT_EQ(r.musclesWithoutEmg.size(), 21u);
  EXPECT_EQ(r.excitations.rows(), ik.rows());
  // Same time base (the IK .mot writes times to 1e-8 s, so interpolation moves values by
  // < 1e-7): excitations = envelope / channel maximum; glmax1-3 share gmax.
  const int gmax = emg.requireColumn("gmax");
  const int glmax2 = r.excitations.requireColumn("glmax2_r");
  const double mx = emg.data.col(gmax).maxCoeff();
  for (Eigen::Index i = 0; i < ik.rows(); ++i) EXPECT_NEAR(r.excitations.data(i, glmax2), emg.data(i, gmax) / mx, 1e-7);
  EXPECT_EQ(r.excitations.data.col(r.excitations.requireColumn("glmax1_r")), r.excitations.data.col(glmax2));
  EXPECT_TRUE(std::find(r.musclesWithoutEmg.begin(), r.musclesWithoutEmg.end(), "semiten_r") != r.musclesWithoutEmg.end());
  std::string without;
  for (const auto& m : r.musclesWithoutEmg) without += " " + m;
  std::cout << "[ figures ] dm-bouncy: " << muscles.size() << " muscles in P1_lenhart2015, " << r.channels.size() << " channels → "
            << r.excitations.labels.size() << " muscles with EMG, " << r.musclesWithoutEmg.size() << " without:" << without << "\n";
  // The raw filters cannot run on these 120 Hz envelopes: the 300 Hz band edge is above Nyquist.
  s.raw = true;
  EXPECT_THROW(calcExcitations(emg, {}, map, muscles, &ik.time, s), InputError);
}

TEST(Emg, MissingChannelNaNAndUnknownMuscleAreInputErrors) {
  const std::vector<double> x = emgLikeSignal();
  const Table trial = makeTable(x, 2000.0, {{"a", 1.0}}, "trial.sto");
  auto message = [&](const Table& t, const EmgMap& m, const std::vector<std::string>& muscles) -> std::string {
    try {
      calcExcitations(t, {}, m, muscles, nullptr, EmgSettings{});
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  const std::string missing = message(trial, makeMap({{"a", "ma"}, {"zz", "mz"}}), {});
  EXPECT_NE(missing.find("trial.sto"), std::string::npos) << missing;
  EXPECT_NE(missing.find("'zz'"), std::string::npos) << missing;
  Table withNaN = trial;
  withNaN.data(1000, 0) = std::numeric_limits<double>::quiet_NaN();
  const std::string nan = message(withNaN, makeMap({{"a", "ma"}}), {});
  EXPECT_NE(nan.find("trial.sto"), std::string::npos) << nan;
  EXPECT_NE(nan.find("'a'"), std::string::npos) << nan;
  EXPECT_NE(nan.find("time 0.5"), std::string::npos) << nan;
  EXPECT_NE(nan.find("NaN"), std::string::npos) << nan;
  const std::string unknown = message(trial, makeMap({{"a", "nosuch_r"}}), {"ma", "mb"});
  EXPECT_NE(unknown.find("map.csv: line 2"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("nosuch_r"), std::string::npos) << unknown;
}
