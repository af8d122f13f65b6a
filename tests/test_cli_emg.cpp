// myoknee emg, run as users run it: dm-bouncy envelopes on P1_lenhart2015 resampled to the IK
// times, a raw synthetic EMG file, and bad input (missing channel, NaN, existing output).
#include "emg_reference.h"
#include "myoknee/io/table.h"
#include "cli_runner.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <iostream>
#include <sstream>

namespace fs = std::filesystem;
using myoknee::test::dataPath;
using myoknee::test::tempDir;
using myoknee::test::RunResult;
using myoknee::test::runCli;

namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The synthetic raw EMG of emg_reference.py as an .sto with channels a (x) and b (2x), and NaN at row `nanRow` of b if >= 0.
void writeRawSto(const fs::path& p, int nanRow = -1) {
  const auto x = myoknee::test::emgLikeSignal();
  std::ofstream f(p);
  f << "raw\nversion=1\nnRows=" << x.size() << "\nnColumns=3\ninDegrees=no\nendheader\ntime\ta\tb\n";
  f.precision(17);
  for (size_t i = 0; i < x.size(); ++i) {
    f << static_cast<double>(i) / 2000.0 << "\t" << x[i] << "\t";
    if (static_cast<int>(i) == nanRow) f << "NaN\n";
    else f << 2.0 * x[i] << "\n";
  }
}

}  // namespace

TEST(CliEmg, DmBouncyEnvelopesOnP1Lenhart2015) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_emg.sto");
  const fs::path dir = tempDir("cli-emg-dm");
  const std::string out = (dir / "excitations.sto").string();
  const RunResult r = runCli(dir, {"emg", "--emg", dataPath("dm-bouncy/trial/DM_bouncy1_1_emg.sto"), "--map",
                             dataPath("dm-bouncy/trial/emg_to_muscle_map.csv"), "--model", dataPath("dm-bouncy/model/P1_lenhart2015.osim"),
                             "--times", dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot"), "--envelope", "--out", out});
  std::cout << "---- myoknee emg (dm-bouncy, exit " << r.exitCode << ")\n" << r.output;
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "muscles with EMG: 23"));
  EXPECT_TRUE(contains(r.output, "muscles without EMG: 21"));
  EXPECT_TRUE(contains(r.output, "channels (15)"));
  const auto t = myoknee::io::readSto(out);
  EXPECT_EQ(t.labels.size(), 23u);
  EXPECT_EQ(t.rows(), 97);
  EXPECT_LE(t.data.maxCoeff(), 1.0);
  EXPECT_GE(t.data.minCoeff(), 0.0);
  // Existing output: refused without --overwrite.
  const RunResult again = runCli(dir, {"emg", "--emg", dataPath("dm-bouncy/trial/DM_bouncy1_1_emg.sto"), "--map",
                                 dataPath("dm-bouncy/trial/emg_to_muscle_map.csv"), "--envelope", "--out", out});
  EXPECT_EQ(again.exitCode, 2);
  EXPECT_TRUE(contains(again.output, "--overwrite"));
  // Raw filters on 120 Hz envelopes: the 300 Hz edge is above Nyquist, a clear error.
  const RunResult raw = runCli(dir, {"emg", "--emg", dataPath("dm-bouncy/trial/DM_bouncy1_1_emg.sto"), "--map",
                               dataPath("dm-bouncy/trial/emg_to_muscle_map.csv"), "--raw", "--out", (dir / "raw.sto").string()});
  EXPECT_EQ(raw.exitCode, 2) << raw.output;
  EXPECT_TRUE(contains(raw.output, "half the sampling rate")) << raw.output;
  EXPECT_FALSE(fs::exists(dir / "raw.sto"));
}

TEST(CliEmg, RawSyntheticEmgAndBadInput) {
  const fs::path dir = tempDir("cli-emg-raw");
  writeRawSto(dir / "raw.sto");
  std::ofstream(dir / "map.csv") << "emg_channel,muscle\na,ma\nb,mb1\nb,mb2\n";
  const std::string out = (dir / "e.sto").string();
  const RunResult r = runCli(dir, {"emg", "--emg", (dir / "raw.sto").string(), "--map", (dir / "map.csv").string(), "--raw", "--notch", "50",
                             "--out", out});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const auto t = myoknee::io::readSto(out);
  ASSERT_EQ(t.labels, (std::vector<std::string>{"ma", "mb1", "mb2"}));
  // Channel b is twice channel a: after normalisation both are equal.
  EXPECT_LT((t.data.col(0) - t.data.col(1)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(t.data.maxCoeff(), 1.0, 1e-15);

  // Neither --raw nor --envelope: refused.
  EXPECT_EQ(runCli(dir, {"emg", "--emg", (dir / "raw.sto").string(), "--map", (dir / "map.csv").string(), "--out",
                         (dir / "x.sto").string()}).exitCode, 2);
  // A mapped channel missing from the file: names the file and the channel, no output.
  std::ofstream(dir / "map2.csv") << "emg_channel,muscle\na,ma\nzz,mz\n";
  const RunResult missing = runCli(dir, {"emg", "--emg", (dir / "raw.sto").string(), "--map", (dir / "map2.csv").string(), "--raw", "--out",
                                   (dir / "m.sto").string()});
  EXPECT_EQ(missing.exitCode, 2);
  EXPECT_TRUE(contains(missing.output, "raw.sto: channel 'zz'")) << missing.output;
  EXPECT_FALSE(fs::exists(dir / "m.sto"));
  // NaN samples: the file, the channel and the time.
  writeRawSto(dir / "nan.sto", 1000);
  const RunResult nan = runCli(dir, {"emg", "--emg", (dir / "nan.sto").string(), "--map", (dir / "map.csv").string(), "--raw", "--out",
                               (dir / "n.sto").string()});
  EXPECT_EQ(nan.exitCode, 2);
  EXPECT_TRUE(contains(nan.output, "nan.sto: channel 'b', time 0.5: NaN sample")) << nan.output;
  EXPECT_FALSE(fs::exists(dir / "n.sto"));
}

TEST(CliEmg, RawEmgFromThePsC3dOnTheIkTimeBase) {
  MYOKNEE_REQUIRE_DATA("ps/c3d/PS_ngait_og_ss1.c3d");
  const fs::path dir = tempDir("cli-emg-c3d");
  {
    std::ofstream map(dir / "map.csv");
    map << "emg_channel,muscle\nvasmed,vasmed_l\nvaslat,vaslat_l\nrf,recfem_l\nmedgas,gasmed_l\nsemimem,semimem_l\n";
  }
  // The ps trc and IK start at c3d frame 618 (OrigDataStartFrame), the c3d at frame 611: 7 frames at 120 Hz.
  const fs::path out = dir / "excitations.sto";
  const RunResult r = runCli(dir, {"emg", "--c3d", dataPath("ps/c3d/PS_ngait_og_ss1.c3d"), "--raw", "--map",
                                   (dir / "map.csv").string(), "--model", dataPath("ps/models/GC5.osim"),
                                   "--time-shift=-0.0583333333333", "--times", dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot"),
                                   "--out", out.string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const myoknee::io::Table t = myoknee::io::readSto(out.string());
  EXPECT_EQ(t.rows(), 132);
  EXPECT_EQ(t.labels.size(), 5u);
  EXPECT_GE(t.data.minCoeff(), 0.0);
  EXPECT_LE(t.data.maxCoeff(), 1.0);
  // A channel the map names but the c3d lacks is an error naming the channel.
  {
    std::ofstream map(dir / "bad.csv");
    map << "emg_channel,muscle\nnot_a_channel,vasmed_l\n";
  }
  const RunResult bad = runCli(dir, {"emg", "--c3d", dataPath("ps/c3d/PS_ngait_og_ss1.c3d"), "--raw", "--map",
                                     (dir / "bad.csv").string(), "--out", (dir / "bad.sto").string()});
  EXPECT_EQ(bad.exitCode, 2) << bad.output;
  EXPECT_NE(bad.output.find("not_a_channel"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad.sto"));
}
