// Which foot loads which plate (io/c3d_export.h): from the COP and the foot markers of the ps
// trials, written as an ExternalLoads that the project's own reader takes with the GRF .mot.
#include "cli_runner.h"
#include "shared_data.h"

#include "myoknee/io/c3d.h"
#include "myoknee/io/c3d_export.h"
#include "myoknee/io/external_loads.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace myoknee {
namespace {

namespace fs = std::filesystem;

TEST(PlateFeet, PsTrialsPlateOneLeftPlatesTwoAndThreeRight) {
  MYOKNEE_REQUIRE_DATA("ps/c3d/PS_ngait_og_ss8.c3d");
  for (const char* t : {"ss1", "ss3", "ss8"}) {
    const io::C3dFile f = io::readC3d(test::dataPath(std::string("ps/c3d/PS_ngait_og_") + t + ".c3d"));
    EXPECT_EQ(io::footMarkers(f, 'L').size(), 8u) << t;  // LHeel LToe LMidfootMedial … (not Lumbar, LAsis)
    const auto plates = io::calcForcePlateLoads(f);
    const auto feet = io::assignPlatesToFeet(f, plates, 10.0);
    ASSERT_EQ(feet.size(), 3u);
    // Plate 1 carries the left foot (ps/grf's ExternalLoads apply it to calcn_l); the right foot
    // stands on plates 2 and 3 (ps/grf leaves those to ground: the upstream study modelled the left leg).
    const char* expected[3] = {"left", "right", "right"};
    for (int p = 0; p < 3; ++p) {
      const auto& a = feet[static_cast<size_t>(p)];
      std::printf("%s plate %d: %s, %d loaded frames (%d nearer the other foot), COP %.3f m from the foot markers\n", t, a.plate, a.side.c_str(),
                  a.loadedFrames, a.framesNearerOther, a.medianDistance);
      EXPECT_EQ(a.side, expected[p]) << t << " plate " << a.plate;
      EXPECT_LE(a.framesNearerOther, 1) << t << " plate " << a.plate;  // ss3 plate 1: one frame at the edge of the contact
      EXPECT_GT(a.loadedFrames, 20) << t;
      EXPECT_LT(a.medianDistance, 0.08) << t;  // 1.6–7.8 cm
      EXPECT_TRUE(a.note.empty()) << a.note;
    }
  }
}

TEST(PlateFeet, C3dExportWritesExternalLoadsTheReaderTakes) {
  MYOKNEE_REQUIRE_DATA("ps/c3d/PS_ngait_og_ss1.c3d");
  const fs::path dir = test::tempDir("c3d-export-external-loads");
  const auto r = test::runCli(dir, {"c3d-export", test::dataPath("ps/c3d/PS_ngait_og_ss1.c3d"), "--out", (dir / "out").string(),
                                    "--rotate=-x,z,y", "--plate-feet", "3=none"});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("plate 1: left foot (calcn_l)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("plate 3: not applied — as given by --plate-feet"), std::string::npos) << r.output;
  const io::ExternalLoads e = io::readExternalLoads((dir / "out" / "PS_ngait_og_ss1_external_loads.xml").string());
  ASSERT_EQ(e.forces.size(), 3u);
  EXPECT_EQ(e.forces[0].appliedToBody, "calcn_l");
  EXPECT_TRUE(e.forces[0].enabled);
  EXPECT_EQ(e.forces[1].appliedToBody, "calcn_r");
  EXPECT_FALSE(e.forces[2].enabled);
  EXPECT_EQ(e.data.column("1_ground_force_vy"), e.forces[0].forceColumns[1]);
  EXPECT_EQ(e.data.column("2_ground_torque_z"), e.forces[1].torqueColumns[2]);
  const auto bad = test::runCli(dir, {"c3d-export", test::dataPath("ps/c3d/PS_ngait_og_ss1.c3d"), "--out", (dir / "bad").string(),
                                      "--plate-feet", "4=left"});
  EXPECT_EQ(bad.exitCode, 2) << bad.output;
  EXPECT_NE(bad.output.find("the file has 3 force plates"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

}  // namespace
}  // namespace myoknee
