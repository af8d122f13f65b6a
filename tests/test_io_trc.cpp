#include "myoknee/io/trc.h"

#include "myoknee/error.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>

using myoknee::InputError;
using myoknee::io::MarkerTable;
using myoknee::io::readTrc;
using myoknee::test::dataPath;
using myoknee::test::tempDir;

using myoknee::test::writeText;
using myoknee::test::expectInputError;

namespace {
// Header of a two-marker file in `units` declaring `frames` frames; data rows are appended.
std::string smallHeader(const std::string& units, int frames) {
  return "PathFileType\t4\t(X/Y/Z)\tsmall.trc\n"
         "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
         "100\t100\t" + std::to_string(frames) + "\t2\t" + units + "\t100\t1\t" + std::to_string(frames) + "\n"
         "Frame#\tTime\tA\t\t\tB\t\t\n"
         "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
         "\n";
}

}  // namespace

// ---- real files -------------------------------------------------------------------------------

TEST(ReadTrc, JamOverground) {
  MYOKNEE_REQUIRE_DATA("jam-walking/motion/overground_17.trc");
  const MarkerTable t = readTrc(dataPath("jam-walking/motion/overground_17.trc"));
  EXPECT_EQ(t.dataRate, 200.0);
  EXPECT_EQ(t.units, "mm");
  ASSERT_EQ(t.markers.size(), 40u);
  EXPECT_EQ(t.markers.front(), "R.Shoulder");
  EXPECT_EQ(t.markers.back(), "L.MT5");
  ASSERT_EQ(t.time.size(), 515u);
  EXPECT_EQ(t.xyz.rows(), 515);
  EXPECT_EQ(t.xyz.cols(), 120);
  EXPECT_EQ(t.time.front(), 0.0);
  EXPECT_EQ(t.time.back(), 2.57);
  // First row "1  0.00000  -1697.800  1355.952  -80.047 ...", in metres.
  const Eigen::Vector3d shoulder = t.position(0, t.marker("R.Shoulder"));
  EXPECT_DOUBLE_EQ(shoulder.x(), -1.6978);
  EXPECT_DOUBLE_EQ(shoulder.y(), 1.355952);
  EXPECT_DOUBLE_EQ(shoulder.z(), -0.080047);
  // Last row ends with L.MT5 at (1444.641, 73.891, -290.920) mm.
  const Eigen::Vector3d mt5 = t.position(514, t.marker("L.MT5"));
  EXPECT_DOUBLE_EQ(mt5.x(), 1.444641);
  EXPECT_DOUBLE_EQ(mt5.y(), 0.073891);
  EXPECT_DOUBLE_EQ(mt5.z(), -0.29092);
  EXPECT_FALSE(t.xyz.hasNaN());
  EXPECT_EQ(t.marker("Nose"), -1);
}

TEST(ReadTrc, DmOvergroundWithTrailingTabs) {
  MYOKNEE_REQUIRE_DATA("dm/trials/DM_ngait_og1_new.trc");
  const MarkerTable t = readTrc(dataPath("dm/trials/DM_ngait_og1_new.trc"));
  EXPECT_EQ(t.dataRate, 120.0);
  ASSERT_EQ(t.markers.size(), 68u);
  EXPECT_EQ(t.markers.front(), "Sternum");
  EXPECT_EQ(t.markers.back(), "Zglobal");
  ASSERT_EQ(t.time.size(), 381u);
  EXPECT_EQ(t.time.front(), 0.75);
  EXPECT_EQ(t.time.back(), 3.916667);
  const Eigen::Vector3d sternum = t.position(0, 0);
  EXPECT_DOUBLE_EQ(sternum.x(), -1.44617);
  EXPECT_DOUBLE_EQ(sternum.y(), 1.35648);
  EXPECT_DOUBLE_EQ(sternum.z(), 0.134832);
  // Zglobal on the first row is (-0, 200, 0) mm.
  EXPECT_DOUBLE_EQ(t.position(0, 67).y(), 0.2);
  EXPECT_FALSE(t.xyz.hasNaN());
}

TEST(ReadTrc, DmWritesGapsAsZerosAndTheyCanBeMadeGaps) {
  MYOKNEE_REQUIRE_DATA("dm/trials/DM_ngait_og1_new.trc");
  MarkerTable t = readTrc(dataPath("dm/trials/DM_ngait_og1_new.trc"));
  // The medial knee and ankle, shoulder front/back and a few others are (-0, 0, 0) in every
  // frame (calibration markers removed for walking), as is the lab origin marker Oglobal.
  const auto zeros = myoknee::io::zeroSamples(t);
  int allFrames = 0, total = 0;
  bool knee = false;
  for (const auto& [name, n] : zeros) {
    allFrames += n == 381;
    total += n;
    knee = knee || (name == "R_Knee_Medial" && n == 381);
  }
  EXPECT_TRUE(knee);
  EXPECT_GE(allFrames, 10);
  EXPECT_EQ(myoknee::io::zeroSamplesToGaps(t), total);
  EXPECT_TRUE(std::isnan(t.position(0, t.marker("R_Knee_Medial")).x()));
  EXPECT_FALSE(std::isnan(t.position(0, t.marker("Sternum")).x()));
  EXPECT_TRUE(myoknee::io::zeroSamples(t).empty());
}

TEST(ReadTrc, PsGapsAreNaN) {
  MYOKNEE_REQUIRE_DATA("ps/trc/PS_ngait_og_ss1.trc");
  const MarkerTable t = readTrc(dataPath("ps/trc/PS_ngait_og_ss1.trc"));
  EXPECT_EQ(t.dataRate, 120.0);
  ASSERT_EQ(t.markers.size(), 36u);
  ASSERT_EQ(t.time.size(), 132u);
  EXPECT_EQ(t.time.back(), 1.092);
  const int midfoot = t.marker("RMidfootSuperior");
  ASSERT_EQ(midfoot, 35);
  // Frame 70 (t = 0.575) still sees the marker; frame 71 has empty fields there.
  EXPECT_DOUBLE_EQ(t.position(69, midfoot).x(), 0.96288177);
  EXPECT_DOUBLE_EQ(t.position(69, midfoot).z(), 0.25139842);
  EXPECT_TRUE(t.position(70, midfoot).array().isNaN().all());
  EXPECT_DOUBLE_EQ(t.position(70, midfoot - 1).x(), 0.50670737);
  EXPECT_TRUE(t.xyz.col(0).allFinite());
}

// ---- synthetic files --------------------------------------------------------------------------

TEST(ReadTrc, UnitsAndGaps) {
  const auto dir = tempDir("trc-units");
  const std::string rows = "1\t0.00\t1\t2\t3\t4\t5\t6\n"
                           "2\t0.01\t\t\t\t4\t5\t6\n"   // A missing
                           "3\t0.02\t1\t2\t3\n"         // B missing: short row
                           "4\t0.03\t1\t\t3\t4\t5\t6\n"  // A half missing: missing as a whole
                           "\n\n";
  const std::pair<const char*, double> units[] = {{"mm", 1e-3}, {"cm", 1e-2}, {"m", 1.0}};
  for (const auto& [unit, scale] : units) {
    const auto path = dir / (std::string(unit) + ".trc");
    writeText(path, smallHeader(unit, 4) + rows);
    const MarkerTable t = readTrc(path.string());
    EXPECT_EQ(t.units, unit);
    ASSERT_EQ(t.time.size(), 4u);
    EXPECT_DOUBLE_EQ(t.position(0, 1).z(), 6 * scale);
    EXPECT_DOUBLE_EQ(t.position(0, 0).x(), 1 * scale);
    EXPECT_TRUE(t.position(1, 0).array().isNaN().all());
    EXPECT_DOUBLE_EQ(t.position(1, 1).y(), 5 * scale);
    EXPECT_TRUE(t.position(2, 1).array().isNaN().all());
    EXPECT_DOUBLE_EQ(t.position(2, 0).z(), 3 * scale);
    EXPECT_TRUE(t.position(3, 0).array().isNaN().all());
    EXPECT_DOUBLE_EQ(t.position(3, 1).x(), 4 * scale);
  }
}

// ---- bad input --------------------------------------------------------------------------------

TEST(ReadTrcBadInput, UnknownUnits) {
  const auto path = tempDir("trc-inch") / "inch.trc";
  writeText(path, smallHeader("in", 1) + "1\t0\t1\t2\t3\t4\t5\t6\n");
  expectInputError([&] { readTrc(path.string()); }, {path.string(), "line 3", "unknown Units 'in'"});
}

TEST(ReadTrcBadInput, TruncatedRowInTheMiddle) {
  const auto path = tempDir("trc-trunc") / "trunc.trc";
  writeText(path, smallHeader("mm", 3) + "1\t0.00\t1\t2\t3\t4\t5\t6\n2\n3\t0.02\t1\t2\t3\t4\t5\t6\n");
  expectInputError([&] { readTrc(path.string()); }, {path.string(), "line 8", "truncated row"});
}

TEST(ReadTrcBadInput, BadValuesAndCounts) {
  const auto dir = tempDir("trc-bad");
  writeText(dir / "text.trc", smallHeader("mm", 1) + "1\t0\t1\t2\t3\t4\tfive\t6\n");
  expectInputError([&] { readTrc((dir / "text.trc").string()); }, {"text.trc", "line 7", "marker 'B' Y", "'five'"});
  writeText(dir / "extra.trc", smallHeader("mm", 1) + "1\t0\t1\t2\t3\t4\t5\t6\t7\n");
  expectInputError([&] { readTrc((dir / "extra.trc").string()); }, {"extra.trc", "line 7", "more values"});
  writeText(dir / "time.trc", smallHeader("mm", 2) + "1\t0.1\t1\t2\t3\t4\t5\t6\n2\t0.1\t1\t2\t3\t4\t5\t6\n");
  expectInputError([&] { readTrc((dir / "time.trc").string()); }, {"time.trc", "line 8", "does not increase"});
  writeText(dir / "frames.trc", smallHeader("mm", 3) + "1\t0\t1\t2\t3\t4\t5\t6\n");
  expectInputError([&] { readTrc((dir / "frames.trc").string()); }, {"frames.trc", "NumFrames=3", "1 data rows"});
}

// NumFrames is a hint, never an allocation size (issue 29: std::bad_alloc from ik and scale).
TEST(ReadTrcBadInput, ANumFramesThatLiesIsNamedNotAllocated) {
  const auto path = tempDir("trc-lying-frames") / "frames.trc";
  std::string text = smallHeader("mm", 1);
  const std::string counts = "\t1\t2\tmm";
  text.replace(text.find(counts), counts.size(), "\t99999999999\t2\tmm");
  writeText(path, text + "1\t0\t1\t2\t3\t4\t5\t6\n");
  expectInputError([&] { readTrc(path.string()); }, {path.string(), "NumFrames=99999999999", "1 data rows"});
}

TEST(ReadTrc, AByteOrderMarkIsAccepted) {
  const auto path = tempDir("trc-bom") / "bom.trc";
  writeText(path, "\xEF\xBB\xBF" + smallHeader("mm", 1) + "1\t0\t1\t2\t3\t4\t5\t6\n");
  EXPECT_EQ(readTrc(path.string()).time.size(), 1u);
}

TEST(ReadTrcBadInput, BrokenHeader) {
  const auto dir = tempDir("trc-header");
  expectInputError([&] { readTrc((dir / "absent.trc").string()); }, {"absent.trc", "cannot open"});
  writeText(dir / "notrc.trc", "time\tx\n0\t1\n");
  expectInputError([&] { readTrc((dir / "notrc.trc").string()); }, {"notrc.trc", "line 1", "PathFileType"});
  writeText(dir / "short.trc", "PathFileType\t4\t(X/Y/Z)\tx.trc\nDataRate\tNumFrames\n");
  expectInputError([&] { readTrc((dir / "short.trc").string()); }, {"short.trc", "line 3", "end of file"});
  writeText(dir / "nounits.trc", "PathFileType\t4\nDataRate\tNumFrames\tNumMarkers\n100\t1\t1\n");
  expectInputError([&] { readTrc((dir / "nounits.trc").string()); }, {"nounits.trc", "line 2", "'Units'"});
  std::string wrongCount = smallHeader("mm", 1);
  wrongCount.replace(wrongCount.find("\t2\tmm"), 5, "\t3\tmm");
  writeText(dir / "count.trc", wrongCount + "1\t0\t1\t2\t3\t4\t5\t6\n");
  expectInputError([&] { readTrc((dir / "count.trc").string()); }, {"count.trc", "line 4", "NumMarkers=3", "names 2"});
}

TEST(WriteTrc, RoundTripKeepsPositionsAndGaps) {
  myoknee::io::MarkerTable m;
  m.markers = {"A", "B"};
  m.time = {0.0, 0.01, 0.02};
  m.dataRate = 100;
  m.xyz.resize(3, 6);
  m.xyz << 0.1, 0.2, 0.3, -1.25, 0.5, 0.75,  //
      0.11, 0.21, 0.31, NAN, NAN, NAN,         //
      0.12, 0.22, 0.32, -1.2, 0.55, 0.7;
  const auto path = (myoknee::test::tempDir("trc-write") / "m.trc").string();
  myoknee::io::writeTrc(m, path);
  const auto back = myoknee::io::readTrc(path);
  ASSERT_EQ(back.markers, m.markers);
  ASSERT_EQ(back.time.size(), 3u);
  EXPECT_EQ(back.dataRate, 100);
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 6; ++k) {
      if (std::isnan(m.xyz(r, k))) EXPECT_TRUE(std::isnan(back.xyz(r, k)));
      else EXPECT_NEAR(back.xyz(r, k), m.xyz(r, k), 1e-15);
    }
}
