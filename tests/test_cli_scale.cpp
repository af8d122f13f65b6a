// myoknee scale: OpenSim's ScaleTool setup on the ps model; bad input exits 2 and writes nothing.
#include "cli_runner.h"
#include "shared_data.h"

#include "myoknee/io/osim.h"
#include "myoknee/io/scale_settings.h"
#include "myoknee/io/table.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace myoknee {
namespace {

namespace fs = std::filesystem;

constexpr const char* kModels = "ps/models";

TEST(CliScale, SetupWritesTheScaledModelAndItsFiles) {
  MYOKNEE_REQUIRE_DATA("ps/models/Rajagopal2015_no_arms.osim");
  const fs::path dir = test::tempDir("cli-scale");
  const std::string m = test::dataPath(kModels);
  const auto r = test::runCli(dir, {"scale", "--setup", m + "/SetupScaling.xml", "--model", m + "/Rajagopal2015_no_arms.osim", "--out",
                                    (dir / "scaled.osim").string(), "--scale-factors", (dir / "factors.xml").string(), "--static-pose",
                                    (dir / "static.mot").string(), "--marker-set", (dir / "markers.xml").string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("measurement pelvis: scale factor 1.098875"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("mass 75.3370 kg -> 75.0000 kg"), std::string::npos) << r.output;
  // The written model reads back with the scaled values; the others files too.
  const model::ModelSpec scaled = io::readOsim((dir / "scaled.osim").string());
  EXPECT_EQ(scaled.markers.size(), 47u);
  double mass = 0;
  for (const auto& b : scaled.bodies) mass += b.mass;
  EXPECT_NEAR(mass, 75.0, 1e-9);
  const auto factors = io::readScaleSet((dir / "factors.xml").string());
  EXPECT_EQ(factors.size(), scaled.bodies.size() + 1);
  const io::Table pose = io::readSto((dir / "static.mot").string());
  EXPECT_EQ(pose.rows(), 1);
  EXPECT_EQ(pose.labels.size(), scaled.coordinates.size());
  model::ModelSpec withSet = scaled;
  io::readMarkerSet((dir / "markers.xml").string(), withSet);
  EXPECT_EQ(withSet.markers.size(), 47u);
}

TEST(CliScale, BadInputExitsTwoAndWritesNothing) {
  MYOKNEE_REQUIRE_DATA("ps/models/Rajagopal2015_no_arms.osim");
  const fs::path dir = test::tempDir("cli-scale-bad");
  const std::string m = test::dataPath(kModels);
  const std::string out = (dir / "scaled.osim").string();
  // The setup names no model and none is given.
  auto r = test::runCli(dir, {"scale", "--setup", m + "/SetupScaling.xml", "--out", out});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("model_file"), std::string::npos) << r.output;
  // A measurement naming a marker the model does not have.
  std::string text = test::readText(m + "/SetupScaling.xml");
  const std::string pair = "<markers> RAsis LAsis</markers>";
  text.replace(text.find(pair), pair.size(), "<markers> RAsis Nowhere</markers>");
  const std::string marker = "<marker_file>Static_for_scaling.trc</marker_file>";
  for (std::size_t p; (p = text.find(marker)) != std::string::npos;)
    text.replace(p, marker.size(), "<marker_file>" + m + "/Static_for_scaling.trc</marker_file>");
  test::writeText(dir / "setup.xml", text);
  r = test::runCli(dir, {"scale", "--setup", (dir / "setup.xml").string(), "--model", m + "/Rajagopal2015_no_arms.osim", "--out", out});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("Nowhere"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Measurement[@name='pelvis']"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);  // setup.xml only
}

}  // namespace
}  // namespace myoknee
