#include "myoknee/io/table.h"

#include "myoknee/error.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <unistd.h>

using myoknee::InputError;
using myoknee::io::readSto;
using myoknee::io::Table;
using myoknee::io::writeSto;
using myoknee::test::dataPath;
using myoknee::test::tempDir;

using myoknee::test::writeText;
using myoknee::test::expectInputError;

namespace {
bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A small valid version=1 file, for the bad-input tests to break one line of.
const std::string header = "bad\nversion=1\ninDegrees=no\nendheader\ntime\ta\tb\n";

}  // namespace

// ---- real files -------------------------------------------------------------------------------

TEST(ReadSto, Version3WithNameLine) {
  MYOKNEE_REQUIRE_DATA("jam-walking/reference/results/comak/walking_values.sto");
  const Table t = readSto(dataPath("jam-walking/reference/results/comak/walking_values.sto"));
  EXPECT_EQ(t.name, "COMAK Model Values");
  EXPECT_TRUE(t.inDegrees);
  EXPECT_EQ(t.timeLabel, "time");
  EXPECT_EQ(t.labels.size(), 52u);
  EXPECT_EQ(t.rows(), 112);
  EXPECT_EQ(t.data.rows(), 112);
  EXPECT_EQ(t.data.cols(), 52);
  EXPECT_DOUBLE_EQ(t.time.front(), 1.21);
  EXPECT_DOUBLE_EQ(t.time.back(), 2.32);
  EXPECT_EQ(t.header.at("OpenSimVersion"), "4.1");
  EXPECT_EQ(t.header.at("DataType"), "double");
  EXPECT_EQ(t.header.count("nRows"), 0u);  // interpreted, not kept
  const int tilt = t.requireColumn("pelvis_tilt");
  EXPECT_EQ(tilt, 0);
  EXPECT_EQ(t.data(0, tilt), -6.025924954090926);
  EXPECT_EQ(t.data(111, tilt), -5.428582285866555);
  EXPECT_GE(t.column("knee_flex_r"), 0);
  EXPECT_EQ(t.column("no_such_coordinate"), -1);
}

TEST(ReadSto, Version3WithoutNameLine) {
  MYOKNEE_REQUIRE_DATA("dm/trials/DM_ngait_og1_grf.sto");
  const Table t = readSto(dataPath("dm/trials/DM_ngait_og1_grf.sto"));
  EXPECT_EQ(t.name, "DM_ngait_og1_grf");  // the file stem
  EXPECT_FALSE(t.inDegrees);
  EXPECT_EQ(t.header.at("OpenSimVersion"), "4.3-2021-08-16-8f48f0ce8");
  EXPECT_EQ(t.rows(), 3809);
  EXPECT_EQ(t.labels.size(), 27u);
  EXPECT_DOUBLE_EQ(t.time.front(), 0.750833);
  EXPECT_DOUBLE_EQ(t.time.back(), 3.924167);
  // Line 2000 of the file is data row 1992: "2.410833  24.1943  42.1753  11.6211 ...".
  EXPECT_DOUBLE_EQ(t.time[1992], 2.410833);
  EXPECT_EQ(t.data(1992, t.requireColumn("ground_force_1_vx")), 24.1943);
  EXPECT_EQ(t.data(1992, t.requireColumn("ground_force_1_vy")), 42.1753);
  EXPECT_EQ(t.data(1992, t.requireColumn("ground_force_1_vz")), 11.6211);
  EXPECT_EQ(t.data.col(t.requireColumn("ground_force_1_vy")).maxCoeff(), 758.728);
  // "-0" is read as negative zero.
  EXPECT_TRUE(std::signbit(t.data(0, t.requireColumn("ground_force_1_vy"))));
}

TEST(ReadSto, Version1PaddedColumns) {
  MYOKNEE_REQUIRE_DATA("jam-walking/reference/results/inverse-dynamics/walking_inverse_dynamics.sto");
  const Table t = readSto(dataPath("jam-walking/reference/results/inverse-dynamics/walking_inverse_dynamics.sto"));
  EXPECT_EQ(t.name, "Inverse Dynamics Generalized Forces");
  EXPECT_FALSE(t.inDegrees);
  EXPECT_EQ(t.rows(), 107);
  EXPECT_EQ(t.labels.size(), 52u);
  EXPECT_DOUBLE_EQ(t.time.front(), 1.26);
  EXPECT_DOUBLE_EQ(t.time.back(), 2.32);
  EXPECT_EQ(t.data(0, t.requireColumn("pelvis_tilt_moment")), 34.18149438);
  EXPECT_EQ(t.data(106, t.requireColumn("mtp_angle_r_moment")), -0.04918540);
}

TEST(ReadSto, Version1WithFreeComments) {
  MYOKNEE_REQUIRE_DATA("ps/ik/PS_ngait_og_ss1_kinematics.mot");
  const Table t = readSto(dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot"));
  EXPECT_EQ(t.name, "Coordinates");
  EXPECT_TRUE(t.inDegrees);
  EXPECT_EQ(t.rows(), 132);
  EXPECT_EQ(t.labels.size(), 25u);
  ASSERT_EQ(t.comments.size(), 2u);
  EXPECT_EQ(t.comments[1], "Angles are in degrees.");
  EXPECT_EQ(t.time.front(), 0.0);
  EXPECT_EQ(t.time.back(), 1.09166667);
  EXPECT_EQ(t.data(0, t.requireColumn("knee_angle_r")), 7.58380387);
  EXPECT_EQ(t.data(131, t.requireColumn("knee_angle_r")), 8.31866434);
  EXPECT_GE(t.column("knee_angle_l_beta"), 0);
}

TEST(ReadSto, GroundReactionMot) {
  MYOKNEE_REQUIRE_DATA("ps/grf/PS_ngait_og_ss1_kinetics.mot");
  const Table t = readSto(dataPath("ps/grf/PS_ngait_og_ss1_kinetics.mot"));
  EXPECT_EQ(t.rows(), 1320);
  EXPECT_EQ(t.labels.size(), 27u);
  EXPECT_EQ(t.time.back(), 1.09916667);
  EXPECT_EQ(t.data(0, t.requireColumn("1_ground_force_vy")), 49.56590843);
  EXPECT_EQ(t.data(0, t.requireColumn("2_ground_force_vy")), 838.88697961);
}

TEST(ReadSto, EmgEnvelopesFullPrecision) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_emg.sto");
  const Table t = readSto(dataPath("dm-bouncy/trial/DM_bouncy1_1_emg.sto"));
  EXPECT_EQ(t.name, "DM_bouncy1_1_emg");
  EXPECT_EQ(t.rows(), 97);
  ASSERT_EQ(t.labels.size(), 15u);
  EXPECT_EQ(t.labels.front(), "semimem");
  EXPECT_EQ(t.labels.back(), "sartorius");
  EXPECT_EQ(t.time.front(), 0.0);
  EXPECT_EQ(t.time.back(), 0.7999999999999999);
  EXPECT_EQ(t.data(0, 0), 0.05058911950780798);
  EXPECT_EQ(t.data(96, 14), 0.17077937912483376);
  EXPECT_GT(t.data.minCoeff(), 0.0);
  EXPECT_LT(t.data.maxCoeff(), 1.0);
}

// ---- writing ----------------------------------------------------------------------------------

TEST(WriteSto, RoundTripIsBitExact) {
  // Random doubles over the whole exponent range, with the awkward ones added.
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-1070, 1023);  // powers of two
  const int nRows = 200, nCols = 9;
  Table t;
  t.name = "round trip";
  t.inDegrees = true;
  t.labels = {"a", "b", "c", "d", "e", "f", "g", "h", "knee_flex"};
  t.header["DataType"] = "double";
  t.comments = {"free text kept"};
  t.data.resize(nRows, nCols);
  for (int r = 0; r < nRows; ++r) {
    t.time.push_back(r == 0 ? -1e-300 : t.time.back() + std::abs(mantissa(rng)) * 1e-3 + 1e-9);
    for (int c = 0; c < nCols; ++c) t.data(r, c) = std::ldexp(mantissa(rng), exponent(rng));
  }
  const double special[] = {0.0, -0.0, std::numeric_limits<double>::denorm_min(), -std::numeric_limits<double>::denorm_min(),
                            std::numeric_limits<double>::min(), std::numeric_limits<double>::max(),
                            -std::numeric_limits<double>::max(), 0.1, 1.0 / 3.0, 123456789012345680.0, 1e-320};
  for (std::size_t k = 0; k < std::size(special); ++k) t.data(static_cast<int>(k), static_cast<int>(k % nCols)) = special[k];

  const auto path = (tempDir("sto-roundtrip") / "out.sto").string();
  writeSto(t, path);
  const Table back = readSto(path);
  EXPECT_EQ(back.name, t.name);
  EXPECT_EQ(back.inDegrees, t.inDegrees);
  EXPECT_EQ(back.labels, t.labels);
  EXPECT_EQ(back.header, t.header);
  EXPECT_EQ(back.comments, t.comments);
  ASSERT_EQ(back.rows(), nRows);
  ASSERT_EQ(back.data.cols(), nCols);
  int mismatches = 0;
  for (int r = 0; r < nRows; ++r) {
    mismatches += !sameBits(back.time[r], t.time[r]);
    for (int c = 0; c < nCols; ++c) mismatches += !sameBits(back.data(r, c), t.data(r, c));
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp-" + std::to_string(::getpid())));
}

// A NaN is never written (OpenSim's Storage keeps one row and zeros from the first NaN): the
// writer refuses it, names the row and column, and writes nothing. readSto's allowNaN still
// admits NaN in the files others write (EMG gaps).
TEST(WriteSto, RefusesNaNAndWritesNothing) {
  Table t;
  t.labels = {"x"};
  t.time = {0.0, 0.01};
  t.data.resize(2, 1);
  t.data << 1.5, std::numeric_limits<double>::quiet_NaN();
  const auto dir = tempDir("sto-nan");
  const auto path = (dir / "gap.sto").string();
  expectInputError([&] { writeSto(t, path); }, {path, "NaN", "row 2", "'x'", "Storage"});
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  writeText(dir / "given.sto", "given\nversion=1\nnRows=2\nnColumns=2\ninDegrees=no\nendheader\ntime\tx\n0\t1.5\n0.01\tNaN\n");
  expectInputError([&] { readSto((dir / "given.sto").string()); }, {"given.sto", "line 9", "NaN", "allowNaN"});
  const Table back = readSto((dir / "given.sto").string(), true);
  EXPECT_EQ(back.data(0, 0), 1.5);
  EXPECT_TRUE(std::isnan(back.data(1, 0)));
}

TEST(WriteSto, RealFileRoundTrip) {
  MYOKNEE_REQUIRE_DATA("dm/trials/DM_ngait_og1_grf.sto");
  const Table t = readSto(dataPath("dm/trials/DM_ngait_og1_grf.sto"));
  const auto path = (tempDir("sto-real") / "grf.sto").string();
  writeSto(t, path);
  const Table back = readSto(path);
  EXPECT_EQ(back.name, t.name);
  EXPECT_EQ(back.header, t.header);
  EXPECT_EQ(back.labels, t.labels);
  EXPECT_EQ(back.time, t.time);
  EXPECT_TRUE(back.data.cwiseEqual(t.data).all());
}

TEST(WriteSto, FailureLeavesNoFile) {
  const auto dir = tempDir("sto-fail");
  Table t;
  t.labels = {"a", "b"};
  t.time = {0.0};
  t.data.resize(1, 3);  // inconsistent with the labels
  t.data.setZero();
  expectInputError([&] { writeSto(t, (dir / "x.sto").string()); }, {"x.sto", "2 labels"});
  t.data.resize(1, 2);
  t.data << 1.0, std::numeric_limits<double>::infinity();
  expectInputError([&] { writeSto(t, (dir / "x.sto").string()); }, {"x.sto", "infinite", "'b'"});
  // A label with a blank: OpenSim's Storage would split it (c3d's "load cell").
  t.data << 1.0, 2.0;
  t.labels = {"a", "load cell"};
  expectInputError([&] { writeSto(t, (dir / "x.sto").string()); }, {"x.sto", "'load cell'", "blank"});
  t.labels = {"a", "b"};
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  expectInputError([&] { writeSto(t, (dir / "no-such-dir" / "x.sto").string()); }, {"x.sto", "cannot open"});
}

// ---- bad input --------------------------------------------------------------------------------

TEST(ReadStoBadInput, MissingFile) {
  const auto path = (tempDir("sto-missing") / "absent.sto").string();
  expectInputError([&] { readSto(path); }, {path, "cannot open"});
}

TEST(ReadStoBadInput, NoEndheader) {
  const auto path = tempDir("sto-noend") / "noend.sto";
  writeText(path, "name\nversion=1\nnRows=1\ntime\ta\n0\t1\n");
  expectInputError([&] { readSto(path.string()); }, {path.string(), "line 5", "endheader"});
}

TEST(ReadStoBadInput, TruncatedRow) {
  const auto path = tempDir("sto-trunc") / "trunc.sto";
  writeText(path, header + "0\t1\t2\n0.1\t1\n");
  expectInputError([&] { readSto(path.string()); }, {path.string(), "line 7", "expected 3 values", "found 2"});
}

TEST(ReadStoBadInput, TooManyValues) {
  const auto path = tempDir("sto-long") / "long.sto";
  writeText(path, header + "0\t1\t2\t3\n");
  expectInputError([&] { readSto(path.string()); }, {path.string(), "line 6", "expected 3 values", "found 4"});
}

TEST(ReadStoBadInput, NonNumeric) {
  const auto path = tempDir("sto-text") / "text.sto";
  writeText(path, header + "0\t1\t2\n0.1\t1\t2x\n");
  expectInputError([&] { readSto(path.string()); }, {path.string(), "line 7", "column 3", "'b'", "'2x'"});
}

TEST(ReadStoBadInput, NaNAndInf) {
  const auto dir = tempDir("sto-nonfinite");
  writeText(dir / "nan.sto", header + "0\t1\t2\n0.1\tnan\t2\n");
  expectInputError([&] { readSto((dir / "nan.sto").string()); }, {"nan.sto", "line 7", "'a'", "NaN"});
  EXPECT_TRUE(std::isnan(readSto((dir / "nan.sto").string(), true).data(1, 0)));
  writeText(dir / "inf.sto", header + "0\t1\t2\n0.1\t1\t-inf\n");
  expectInputError([&] { readSto((dir / "inf.sto").string(), true); }, {"inf.sto", "line 7", "'b'", "finite"});
  writeText(dir / "nantime.sto", header + "0\t1\t2\nNaN\t1\t2\n");
  expectInputError([&] { readSto((dir / "nantime.sto").string(), true); }, {"nantime.sto", "line 7", "'time'"});
  writeText(dir / "huge.sto", header + "0\t1\t1e999\n");
  expectInputError([&] { readSto((dir / "huge.sto").string()); }, {"huge.sto", "line 6", "out of the range"});
}

TEST(ReadStoBadInput, TimeNotIncreasing) {
  const auto path = tempDir("sto-time") / "time.sto";
  writeText(path, header + "0\t1\t2\n0.1\t1\t2\n0.1\t1\t2\n");
  expectInputError([&] { readSto(path.string()); }, {path.string(), "line 8", "does not increase"});
}

TEST(ReadStoBadInput, DuplicateLabels) {
  const auto path = tempDir("sto-dup") / "dup.sto";
  writeText(path, "dup\nendheader\ntime\ta\ta\n0\t1\t2\n");
  expectInputError([&] { readSto(path.string()); }, {path.string(), "line 3", "duplicate", "'a'"});
}

TEST(ReadStoBadInput, CountsDisagreeWithHeader) {
  const auto dir = tempDir("sto-counts");
  writeText(dir / "cols.sto", "nColumns=4\nendheader\ntime\ta\tb\n0\t1\t2\n");
  expectInputError([&] { readSto((dir / "cols.sto").string()); }, {"cols.sto", "line 3", "nColumns=4", "3 labels"});
  writeText(dir / "rows.sto", "nRows=3\nendheader\ntime\ta\tb\n0\t1\t2\n0.1\t1\t2\n\n");
  expectInputError([&] { readSto((dir / "rows.sto").string()); }, {"rows.sto", "nRows=3", "2 data rows"});
  writeText(dir / "badcount.sto", "nRows=many\nendheader\ntime\ta\n");
  expectInputError([&] { readSto((dir / "badcount.sto").string()); }, {"badcount.sto", "line 1", "'many'"});
  writeText(dir / "deg.sto", "x\ninDegrees=maybe\nendheader\ntime\ta\n");
  expectInputError([&] { readSto((dir / "deg.sto").string()); }, {"deg.sto", "line 2", "inDegrees"});
  writeText(dir / "nolabels.sto", "x\nendheader\n\n");
  expectInputError([&] { readSto((dir / "nolabels.sto").string()); }, {"nolabels.sto", "column labels"});
}

// A header count is a hint, never an allocation size (issue 29: nRows=99999999999 asked for 1.6 TB,
// std::bad_alloc, exit 3): the count's lie is named, and an empty file is called one.
TEST(ReadStoBadInput, AHeaderCountThatLiesIsNamedNotAllocated) {
  const auto dir = tempDir("sto-lying-count");
  writeText(dir / "rows.sto", "nRows=99999999999\nendheader\ntime\ta\tb\n0\t1\t2\n0.1\t1\t2\n");
  expectInputError([&] { readSto((dir / "rows.sto").string()); }, {"rows.sto", "line 5", "nRows=99999999999", "2 data rows"});
  writeText(dir / "max.sto", "nRows=9223372036854775807\nendheader\ntime\ta\n0\t1\n");
  expectInputError([&] { readSto((dir / "max.sto").string()); }, {"max.sto", "nRows=9223372036854775807", "1 data rows"});
  writeText(dir / "empty.sto", "");
  expectInputError([&] { readSto((dir / "empty.sto").string()); }, {"empty.sto: the file is empty"});
}

// A UTF-8 byte-order mark (a file saved by Excel or Notepad) is accepted: the name line stays the name.
TEST(ReadSto, AByteOrderMarkIsAccepted) {
  const auto path = tempDir("sto-bom") / "bom.sto";
  writeText(path, "\xEF\xBB\xBF" + header + "0\t1\t2\n");
  const Table t = readSto(path.string());
  EXPECT_EQ(t.name, "bad");
  EXPECT_EQ(t.rows(), 1);
}

TEST(ReadStoBadInput, RequireColumnNamesFileAndLabel) {
  const auto path = tempDir("sto-col") / "cols.sto";
  writeText(path, header + "0\t1\t2\n");
  const Table t = readSto(path.string());
  EXPECT_EQ(t.requireColumn("b"), 1);
  expectInputError([&] { t.requireColumn("knee_flex_r"); }, {path.string(), "missing column 'knee_flex_r'", "a, b"});
}

TEST(ReadSto, ToleratesCrlfBlankLinesAndSpaces) {
  const auto path = tempDir("sto-crlf") / "crlf.sto";
  writeText(path, "nColumns=3\r\nnRows=2\r\nendheader\r\ntime(sec)\ta\tb\t\r\n  0   +1  2e3\r\n\r\n0.5\t-1.5E-3\t.25\r\n\r\n\r\n");
  const Table t = readSto(path.string());
  EXPECT_EQ(t.timeLabel, "time(sec)");
  EXPECT_EQ(t.labels, (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(t.rows(), 2);
  EXPECT_EQ(t.data(0, 0), 1.0);
  EXPECT_EQ(t.data(0, 1), 2000.0);
  EXPECT_EQ(t.data(1, 0), -1.5e-3);
  EXPECT_EQ(t.data(1, 1), 0.25);
}

TEST(ReadSto, LargeFileRoundTripsExactly) {
  // 16000 rows × 100 columns, the largest files expected (speed: bench/bench_io).
  const int nRows = 16000, nCols = 100;
  Table t;
  for (int c = 0; c < nCols; ++c) t.labels.push_back("c" + std::to_string(c));
  t.data = Eigen::MatrixXd::Random(nRows, nCols) * 1000.0;
  for (int r = 0; r < nRows; ++r) t.time.push_back(r / 1200.0);
  const auto path = (tempDir("sto-large") / "large.sto").string();
  writeSto(t, path);
  const Table back = readSto(path);
  EXPECT_TRUE(back.data.cwiseEqual(t.data).all());
}
