// myoknee contact: JAM-like contact columns, ligament forces, pressure maps; bad input exits 2
// and writes nothing.
#include "cli_runner.h"
#include "shared_data.h"

#include "myoknee/io/table.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace fs = std::filesystem;
using namespace myoknee;
using namespace myoknee::test;

TEST(CliContact, P1Lenhart2015AtBouncyIKWritesForcesLigamentsAndMaps) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const fs::path dir = tempDir("cli-contact-p1");
  const std::string model = dataPath("dm-bouncy/model/P1_lenhart2015.osim");
  // Seven frames of the trial (a map is ~1 MB of ASCII per pair and frame; speeds need 6 rows).
  io::Table ik = io::readSto(dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot"));
  const Eigen::Index n = 7;
  ik.time.resize(n);
  ik.data.conservativeResize(n, Eigen::NoChange);
  const std::string q = (dir / "ik5.mot").string();
  io::writeSto(ik, q);
  const fs::path out = dir / "out";
  const RunResult r = runCli(dir, {"contact", "--model", model, "--coordinates", q, "--out", out.string(), "--vtp",
                                   "--prefix", "p1"});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const io::Table c = io::readSto((out / "p1_contact.sto").string(), true);
  EXPECT_EQ(c.rows(), n);
  const int fy = c.requireColumn("tf_contact_Med.tibia_cartilage_Med.total.contact_force_y");
  c.requireColumn("tf_contact_Lat.tibia_cartilage_Lat.regional.center_of_pressure_5_z");
  c.requireColumn("pf_contact.patella_cartilage.total.contact_area");
  const double maxMedial = c.data.col(fy).cwiseAbs().maxCoeff();
  std::printf("myoknee contact P1: max |medial TF force y| %.1f N over %d frames\n", maxMedial, static_cast<int>(n));
  EXPECT_TRUE(c.data.col(fy).allFinite());
  const io::Table l = io::readSto((out / "p1_ligaments.sto").string());
  EXPECT_EQ(l.labels.size(), 6u * 76u);
  EXPECT_GE(l.data.col(l.requireColumn("MCLd1.force_total")).minCoeff(), 0.0);
  // Speeds from the splines drive the damping (ITB1 lengthens over these frames).
  EXPECT_GT(l.data.col(l.requireColumn("ITB1.lengthening_speed")).cwiseAbs().maxCoeff(), 1e-4);
  const Eigen::VectorXd total = l.data.col(l.requireColumn("PT1.force_total")), spring = l.data.col(l.requireColumn("PT1.force_spring")),
                        damping = l.data.col(l.requireColumn("PT1.force_damping"));
  EXPECT_LT((total - spring - damping).cwiseAbs().maxCoeff(), 1e-12);
  // The series lists one map per frame, each a VTK XML PolyData with pressure cell data.
  const std::string pvd = readText(out / "p1_contact_tf_contact_Med_tibia_cartilage_Med.pvd");
  EXPECT_EQ(std::count(pvd.begin(), pvd.end(), '\n') - 5, n) << pvd.substr(0, 400);
  const std::string vtp = readText(out / "vtp" / "p1_contact_tf_contact_Med_tibia_cartilage_Med_0.vtp");
  EXPECT_NE(vtp.find("<DataArray type=\"Float64\" Name=\"pressure\""), std::string::npos);
  // A second run does not overwrite without --overwrite.
  const RunResult again = runCli(dir, {"contact", "--model", model, "--coordinates", q, "--out", out.string(), "--prefix", "p1"});
  EXPECT_EQ(again.exitCode, 2) << again.output;
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos) << again.output;
}

TEST(CliContact, MissingContactMeshExitsTwoAndWritesNothing) {
  MYOKNEE_REQUIRE_DATA("jam-walking/model/lenhart2015.osim");
  const fs::path dir = tempDir("cli-contact-missing");
  const fs::path out = dir / "out";
  const RunResult r = runCli(dir, {"contact", "--model", dataPath("jam-walking/model/lenhart2015.osim"), "--coordinates",
                                   dataPath("jam-walking/reference/results/comak/walking_values.sto"), "--out", out.string()});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("femur_cartilage"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("lenhart2015-R-femur-cartilage.stl"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}
