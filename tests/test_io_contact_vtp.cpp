// Pressure maps: the binary .vtp, compressed (vtkZLibDataCompressor, the default) or raw, decodes
// (tests/vtp_reader.h, independent of the writer: zlib's uncompress) to the same points, triangles
// and CellData; a wrong-sized array is refused before anything is written; the .pvd lists the
// series with its parts.
#include "myoknee/io/contact_vtp.h"

#include "cli_runner.h"
#include "shared_data.h"
#include "vtp_reader.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace myoknee;

TEST(ContactVtp, BinaryArraysDecodeToTheMeshAndCellData) {
  const auto dir = test::tempDir("contact-vtp");
  const std::vector<Eigen::Vector3d> v{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0.5}, {-0.125, 2.5e-3, 7}};
  const std::vector<std::array<int, 3>> t{{0, 1, 2}, {1, 3, 2}, {2, 3, 4}};
  const std::vector<double> pressure{0, 2.5e6, 1.25e5}, depth{0, 1e-3, 2e-4};
  const std::string path = (dir / "map.vtp").string();
  io::writeContactVtp(path, v, t, {{"pressure", &pressure}, {"proximity", &depth}});
  const test::VtpArrays a = test::decodeVtp(test::readText(path));
  EXPECT_EQ(a.numberOfPoints, 5);
  EXPECT_EQ(a.numberOfPolys, 3);
  ASSERT_EQ(a.arrays.at("Points").size(), 15u);
  for (size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(a.arrays.at("Points")[3 * i + k], static_cast<float>(v[i][k]));
  ASSERT_EQ(a.arrays.at("connectivity").size(), 9u);
  for (size_t i = 0; i < t.size(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(a.arrays.at("connectivity")[3 * i + k], t[i][k]);
  EXPECT_EQ(a.arrays.at("offsets"), (std::vector<double>{3, 6, 9}));
  for (size_t i = 0; i < t.size(); ++i) {
    EXPECT_FLOAT_EQ(a.arrays.at("pressure")[i], static_cast<float>(pressure[i]));
    EXPECT_FLOAT_EQ(a.arrays.at("proximity")[i], static_cast<float>(depth[i]));
  }
  EXPECT_NE(a.head.find("<CellData Scalars=\"pressure\">"), std::string::npos);
  // A second map through one writer reuses its buffers and is as complete as the first.
  io::ContactVtpWriter writer;
  writer.write(path, v, t, {{"pressure", &pressure}});
  writer.write((dir / "map2.vtp").string(), v, {t[0]}, {});
  const test::VtpArrays b = test::decodeVtp(test::readText(dir / "map2.vtp"));
  EXPECT_EQ(b.numberOfPolys, 1);
  EXPECT_EQ(b.arrays.at("offsets"), (std::vector<double>{3}));
  EXPECT_EQ(b.arrays.count("pressure"), 0u);
}

// A mesh large enough for several compression blocks (32768 bytes each, the last one partial):
// the compressed and the raw file decode to identical arrays, equal to the input in Float32.
TEST(ContactVtp, CompressedAndRawDecodeToTheSameArrays) {
  const auto dir = test::tempDir("contact-vtp-zlib");
  const int n = 120;  // (n + 1)² vertices, 2n² triangles: the points take 175,692 bytes (6 blocks)
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> t;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) v.emplace_back(0.001 * i, 0.001 * j, 1e-4 * std::sin(0.1 * i) * std::cos(0.07 * j));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j;
      t.push_back({a, a + 1, a + n + 1});
      t.push_back({a + 1, a + n + 2, a + n + 1});
    }
  std::vector<double> pressure(t.size()), depth(t.size(), 0.0);
  for (size_t k = 0; k < t.size(); ++k) pressure[k] = k % 7 == 0 ? 0.0 : 1e6 * std::exp(-1e-4 * static_cast<double>(k));
  const std::string zPath = (dir / "z.vtp").string(), rPath = (dir / "r.vtp").string();
  io::writeContactVtp(zPath, v, t, {{"pressure", &pressure}, {"proximity", &depth}});
  io::writeContactVtp(rPath, v, t, {{"pressure", &pressure}, {"proximity", &depth}}, io::VtpCompression::None);
  const std::string zText = test::readText(zPath), rText = test::readText(rPath);
  const test::VtpArrays z = test::decodeVtp(zText), r = test::decodeVtp(rText);
  EXPECT_TRUE(z.compressed);
  EXPECT_FALSE(r.compressed);
  EXPECT_NE(z.head.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  EXPECT_EQ(r.head.find("compressor"), std::string::npos);
  ASSERT_EQ(z.arrays.size(), 5u);
  for (const auto& [name, values] : r.arrays) EXPECT_EQ(z.arrays.at(name), values) << name;
  ASSERT_EQ(z.arrays.at("Points").size(), 3 * v.size());
  for (size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) ASSERT_EQ(z.arrays.at("Points")[3 * i + k], static_cast<float>(v[i][k]));
  for (size_t k = 0; k < t.size(); ++k) ASSERT_EQ(z.arrays.at("pressure")[k], static_cast<float>(pressure[k]));
  EXPECT_EQ(z.rawBytes, r.rawBytes);
  std::printf("appended arrays: %llu bytes raw, %llu compressed (files %zu and %zu bytes)\n",
              static_cast<unsigned long long>(r.compressedBytes), static_cast<unsigned long long>(z.compressedBytes), rText.size(),
              zText.size());
  EXPECT_LT(zText.size(), rText.size() / 2);
}

TEST(ContactVtp, RefusesAnArrayOfTheWrongSize) {
  const auto dir = test::tempDir("contact-vtp-bad");
  const std::vector<Eigen::Vector3d> v{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<std::array<int, 3>> t{{0, 1, 2}};
  const std::vector<double> wrong{1, 2};
  test::expectInputError([&] { io::writeContactVtp((dir / "x.vtp").string(), v, t, {{"pressure", &wrong}}); },
                         {"x.vtp", "pressure", "1 per-triangle"});
  EXPECT_FALSE(std::filesystem::exists(dir / "x.vtp"));
}

TEST(ContactVtp, PvdListsTheSeriesWithParts) {
  const auto dir = test::tempDir("contact-pvd");
  io::writePvd((dir / "s.pvd").string(), {{0.0, 0, "vtp/a_0.vtp"}, {0.0, 1, "vtp/b_0.vtp"}, {0.01, 0, "vtp/a_1.vtp"}});
  const std::string text = test::readText(dir / "s.pvd");
  EXPECT_NE(text.find("type=\"Collection\""), std::string::npos);
  EXPECT_NE(text.find("<DataSet timestep=\"0\" group=\"\" part=\"1\" file=\"vtp/b_0.vtp\"/>"), std::string::npos);
  EXPECT_NE(text.find("<DataSet timestep=\"0.01\" group=\"\" part=\"0\" file=\"vtp/a_1.vtp\"/>"), std::string::npos);
}
