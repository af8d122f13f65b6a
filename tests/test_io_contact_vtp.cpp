// Pressure maps: the .vtp reads back as the same mesh (io::readMesh), carries its CellData, and
// a wrong-sized array is refused before anything is written; the .pvd lists the series.
#include "myoknee/io/contact_vtp.h"

#include "myoknee/io/mesh.h"

#include "cli_runner.h"
#include "shared_data.h"

#include <gtest/gtest.h>

using namespace myoknee;

TEST(ContactVtp, RoundTripsTheMeshAndWritesCellData) {
  const auto dir = test::tempDir("contact-vtp");
  const std::vector<Eigen::Vector3d> v{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0.5}};
  const std::vector<std::array<int, 3>> t{{0, 1, 2}, {1, 3, 2}};
  const std::vector<double> pressure{0, 2.5e6}, depth{0, 1e-3};
  const std::string path = (dir / "map.vtp").string();
  io::writeContactVtp(path, v, t, {{"pressure", &pressure}, {"proximity", &depth}});
  const model::TriangleMesh m = io::readMesh(path);
  ASSERT_EQ(m.vertices.size(), 4u);
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.triangles[1], (std::array<int, 3>{1, 3, 2}));
  EXPECT_DOUBLE_EQ(m.vertices[3].z(), 0.5);
  const std::string text = test::readText(path);
  EXPECT_NE(text.find("<CellData Scalars=\"pressure\">"), std::string::npos);
  EXPECT_NE(text.find("2500000"), std::string::npos);
  EXPECT_NE(text.find("Name=\"proximity\""), std::string::npos);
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

TEST(ContactVtp, PvdListsTheSeries) {
  const auto dir = test::tempDir("contact-pvd");
  io::writePvd((dir / "s.pvd").string(), {{0.0, "vtp/a_0.vtp"}, {0.01, "vtp/a_1.vtp"}});
  const std::string text = test::readText(dir / "s.pvd");
  EXPECT_NE(text.find("type=\"Collection\""), std::string::npos);
  EXPECT_NE(text.find("<DataSet timestep=\"0.01\" group=\"\" part=\"0\" file=\"vtp/a_1.vtp\"/>"), std::string::npos);
}
