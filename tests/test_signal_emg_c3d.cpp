// Raw EMG from the ps c3d files through our pipeline, against SciPy on the same samples.
#include "myoknee/io/c3d.h"
#include "myoknee/io/c3d_export.h"
#include "myoknee/io/emg_map.h"
#include "myoknee/signal/emg.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

using namespace myoknee;

namespace {

const std::vector<std::string> kChannels = {"gracilis", "semimem", "bifeml", "vasmed", "vaslat", "rf", "medgas", "latgas",
                                            "tfl", "tibant", "peronl", "soleus", "addmag", "gmax", "gmed", "sartorius"};

Eigen::MatrixXd readCsv(const std::string& path, Eigen::Index rows, Eigen::Index cols) {
  Eigen::MatrixXd m(rows, cols);
  std::ifstream in(path);
  std::string line;
  for (Eigen::Index r = 0; r < rows && std::getline(in, line); ++r) {
    std::stringstream ls(line);
    std::string v;
    for (Eigen::Index c = 0; c < cols && std::getline(ls, v, ','); ++c) m(r, c) = std::stod(v);
  }
  return m;
}

}  // namespace

TEST(EmgC3d, PsRawChannelsEqualScipyAndLieInUnitRange) {
  MYOKNEE_REQUIRE_DATA("ps/c3d/PS_ngait_og_ss1.c3d");
  if (std::system("/usr/bin/python3 -c 'import scipy.signal' > /dev/null 2>&1") != 0)
    MYOKNEE_SKIP_OR_FAIL_UNDER_CI("Debian's SciPy (/usr/bin/python3 with python3-scipy) is needed for this reference");
  for (const std::string trial : {"ss1", "ss3"}) {
    const io::C3dFile c3d = io::readC3d(test::dataPath("ps/c3d/PS_ngait_og_" + trial + ".c3d"));
    const io::Table raw = io::c3dAnalogTable(c3d, kChannels);
    const double fs = signal::uniformSamplingRate(raw);
    signal::EmgSettings settings;  // band-pass 30–300, notch 50, rectify, low-pass 6 Hz
    Eigen::MatrixXd ours = signal::calcEnvelopes(raw, kChannels, settings);
    for (Eigen::Index c = 0; c < ours.cols(); ++c) ours.col(c) /= ours.col(c).maxCoeff();

    // The same raw samples through SciPy.
    const auto dir = test::tempDir("emg-c3d-" + trial);
    {
      std::ofstream out(dir / "raw.csv");
      out.precision(17);
      for (Eigen::Index r = 0; r < raw.rows(); ++r)
        for (Eigen::Index c = 0; c < raw.data.cols(); ++c)
          out << raw.data(r, c) << (c + 1 < raw.data.cols() ? "," : "\n");
    }
    const std::string cmd = "/usr/bin/python3 " + std::string(MYOKNEE_SOURCE_DIR) + "/tests/fixtures/emg_pipeline.py " +
                            (dir / "raw.csv").string() + " " + (dir / "scipy.csv").string() + " " + std::to_string(fs);
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const Eigen::MatrixXd ref = readCsv((dir / "scipy.csv").string(), raw.rows(), static_cast<Eigen::Index>(kChannels.size()));

    const double maxDiff = (ours - ref).cwiseAbs().maxCoeff();
    EXPECT_LT(maxDiff, 1e-12);  // 2.2e-13 (ss1), 2.0e-13 (ss3)

    // The excitations the pipeline hands on (one muscle per channel here) lie in [0, 1]: the
    // low-pass undershoot at the ends is clamped and reported.
    io::EmgMap map;
    for (const auto& c : kChannels) map.entries.push_back({c, c + "_l", 0});
    const signal::EmgExcitations ex = signal::calcExcitations(raw, {}, map, {}, nullptr, settings);
    std::printf("PS %s: %zu EMG channels x %ld samples at %.0f Hz: max |ours - SciPy| = %.2e (normalised envelopes, "
                "unclamped range [%.3g, %.3g]); excitations in [%.3g, %.3g], %zu channels clamped\n",
                trial.c_str(), kChannels.size(), static_cast<long>(raw.rows()), fs, maxDiff, ours.minCoeff(), ours.maxCoeff(),
                ex.excitations.data.minCoeff(), ex.excitations.data.maxCoeff(), ex.warnings.size());
    MYOKNEE_FIGURE(trial + "_max_difference", maxDiff);
    MYOKNEE_FIGURE(trial + "_unclamped_min", ours.minCoeff());
    MYOKNEE_FIGURE(trial + "_unclamped_max", ours.maxCoeff());
    MYOKNEE_FIGURE(trial + "_excitation_min", ex.excitations.data.minCoeff());
    MYOKNEE_FIGURE(trial + "_excitation_max", ex.excitations.data.maxCoeff());
    MYOKNEE_FIGURE(trial + "_channels_clamped", ex.warnings.size());
    EXPECT_GE(ex.excitations.data.minCoeff(), 0.0);
    EXPECT_LE(ex.excitations.data.maxCoeff(), 1.0);
    EXPECT_EQ(ex.warnings.size(), trial == "ss1" ? 5u : 3u);  // one warning per clamped channel
  }
}
