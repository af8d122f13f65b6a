// myoknee contact: JAM-like contact columns, ligament forces, frame poses, binary pressure maps
// with every mesh posed in ground; bad input exits 2 and writes nothing.
#include "cli_runner.h"
#include "figures.h"
#include "shared_data.h"
#include "vtp_reader.h"

#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/frame_pose.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/tissue/contact_stage.h"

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
  // Seven frames of the trial (speeds need 6 rows).
  io::Table ik = io::readSto(dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot"));
  const Eigen::Index n = 7;
  ik.time.resize(n);
  ik.data.conservativeResize(n, Eigen::NoChange);
  const std::string q = (dir / "ik5.mot").string();
  io::writeSto(ik, q);
  const fs::path out = dir / "out";
  const RunResult r = runCli(dir, {"contact", "--model", model, "--coordinates", q, "--out", out.string(), "--vtp", "--prefix", "p1",
                                   "--frame-pose", "/bodyset/tibia_proximal_r:/bodyset/femur_distal_r", "--frame-pose",
                                   "/bodyset/patella_r:/bodyset/femur_distal_r"});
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
  // Frame poses: both requests, six columns each, in degrees where rotational.
  const io::Table poses = io::readSto((out / "p1_frame_poses.sto").string());
  EXPECT_TRUE(poses.inDegrees);
  ASSERT_EQ(poses.labels.size(), 12u);
  EXPECT_EQ(poses.labels[0], "tibia_proximal_r_in_femur_distal_r.tx");
  EXPECT_EQ(poses.labels[11], "patella_r_in_femur_distal_r.rz");

  // The library at the same rows: every mesh posed in ground, the poses as the table says.
  const auto m = model::compile(io::readOsim(model));
  model::Data d(*m);
  const Eigen::MatrixXd qs = mechanics::coordinatesFromTable(*m, ik);
  const model::FrameTable frames(*m);
  const model::Frame tibia = frames.require("tibia_proximal_r", "test"), femur = frames.require("femur_distal_r", "test");
  // The series: one map per contact mesh (casting and target) and frame, one part per mesh.
  const std::string pvd = readText(out / "p1_contact.pvd");
  EXPECT_EQ(test::pvdDataSetCount(pvd), static_cast<std::size_t>(4 * n)) << pvd.substr(0, 400);
  double worstPoint = 0, worstPose = 0, worstPressure = 0;
  // The same maps raw (--vtp-uncompressed): the same arrays, and the size without compression.
  const fs::path outRaw = dir / "out-raw";
  const RunResult raw = runCli(dir, {"contact", "--model", model, "--coordinates", q, "--out", outRaw.string(), "--vtp", "--prefix", "p1",
                                     "--vtp-uncompressed"});
  ASSERT_EQ(raw.exitCode, 0) << raw.output;
  std::uintmax_t bytes = 0, rawBytes = 0;
  for (Eigen::Index f = 0; f < n; ++f) {
    d.q = qs.row(f).transpose();
    mechanics::calcPositionKinematics(*m, d);
    tissue::calcContacts(*m, d);
    const auto pose = mechanics::poseTranslationAndXyzAngles(mechanics::calcFramePose(*m, d, tibia, femur));
    for (int k = 0; k < 6; ++k)
      worstPose = std::max(worstPose, std::abs(poses.data(f, k) - pose[k] * (k < 3 ? 1.0 : 180.0 / M_PI)) / (k < 3 ? 1.0 : 180.0 / M_PI));
    for (const auto& cm : m->contactMeshes()) {
      const fs::path file = out / "vtp" / ("p1_contact_" + cm.mesh.name + "_" + std::to_string(f) + ".vtp");
      EXPECT_NE(pvd.find("file=\"vtp/" + file.filename().string() + "\""), std::string::npos) << file;
      bytes += fs::file_size(file);
      const test::VtpArrays a = test::decodeVtp(readText(file));
      EXPECT_TRUE(a.compressed) << file;  // vtkZLibDataCompressor by default
      const fs::path rawFile = outRaw / "vtp" / file.filename();
      rawBytes += fs::file_size(rawFile);
      const test::VtpArrays b = test::decodeVtp(readText(rawFile));
      EXPECT_FALSE(b.compressed) << rawFile;
      EXPECT_EQ(a.arrays, b.arrays) << file;
      ASSERT_EQ(a.numberOfPoints, static_cast<long>(cm.mesh.vertices.size())) << file;
      ASSERT_EQ(a.numberOfPolys, cm.mesh.numTriangles()) << file;
      const SimTK::Transform X_GM = mechanics::getBodyTransform(*m, d, cm.body) * cm.X_BM;
      const std::vector<double>& pts = a.arrays.at("Points");
      for (size_t v = 0; v < cm.mesh.vertices.size(); ++v) {
        const SimTK::Vec3 g = X_GM * SimTK::Vec3(cm.mesh.vertices[v][0], cm.mesh.vertices[v][1], cm.mesh.vertices[v][2]);
        for (int k = 0; k < 3; ++k) worstPoint = std::max(worstPoint, std::abs(pts[3 * v + k] - g[k]));
      }
      // Casting meshes carry their pair's pressure; the femoral cartilage (a target only) none.
      EXPECT_EQ(a.arrays.count("pressure"), cm.mesh.name == "femur_cartilage" ? 0u : 1u) << file;
      for (size_t k = 0; k < m->contacts().size(); ++k) {
        if (&m->contactMeshes()[static_cast<size_t>(m->contacts()[k].castingMesh)] != &cm) continue;
        const std::vector<double>& p = a.arrays.at("pressure");
        for (size_t t = 0; t < p.size(); ++t)
          worstPressure = std::max(worstPressure, std::abs(p[t] - d.contacts[k].pressure[t]) / std::max(1.0, d.contacts[k].pressure[t]));
      }
    }
  }
  std::printf("P1 contact maps: %ju bytes compressed (%ju raw) for %d frames × 4 meshes; points within %.2g m of the library's pose; "
              "frame poses within %.2g (m, rad); pressures within %.2g relative\n", bytes, rawBytes, static_cast<int>(n), worstPoint, worstPose,
              worstPressure);
  MYOKNEE_FIGURE("map_bytes_per_frame", static_cast<double>(bytes) / static_cast<double>(n));
  MYOKNEE_FIGURE("raw_map_bytes_per_frame", static_cast<double>(rawBytes) / static_cast<double>(n));
  EXPECT_LT(static_cast<double>(bytes), 0.5 * static_cast<double>(rawBytes));  // 0.43 achieved
  MYOKNEE_FIGURE("worst_point_m", worstPoint);
  MYOKNEE_FIGURE("worst_pressure_relative", worstPressure);
  EXPECT_LT(worstPoint, 1e-7);  // Float32 points, ~1 m from the origin (3.0e-8 achieved)
  EXPECT_LT(worstPose, 2e-15);  // the table's 17 significant digits (3.7e-16 achieved)
  EXPECT_LT(worstPressure, 1e-7);  // Float32 pressures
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

TEST(CliContact, UnknownFrameExitsTwoAndWritesNothing) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const fs::path dir = tempDir("cli-contact-frame");
  for (const std::vector<std::string>& extra : {std::vector<std::string>{"--frame-pose", "tibia_implant:femur_r"},
                                                std::vector<std::string>{"--frame-pose", "tibia_r"},
                                                std::vector<std::string>{"--vtp", "--vtp-frame", "/bodyset/tibia"}}) {
    const fs::path out = dir / "out";
    std::vector<std::string> args{"contact", "--model", dataPath("dm-bouncy/model/P1_lenhart2015.osim"), "--coordinates",
                                  dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot"), "--out", out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const RunResult r = runCliVector(dir, args);
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find(extra[1] == "tibia_r" ? "CHILD_FRAME:PARENT_FRAME" : "does not exist"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out)) << extra[1];
  }
}
