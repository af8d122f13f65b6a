// myoknee emg-assisted as users run it: dm-bouncy (outputs, status file, OpenSim column names)
// and bad input (unknown muscle in the map, missing channel, NaN) with exit 2 and no output.
#include "cli_runner.h"
#include "myoknee/io/table.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <filesystem>

using namespace myoknee;
namespace fs = std::filesystem;

TEST(CliEmgAssisted, DmBouncyWritesForcesAndStatus) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_emg.sto");
  const auto dir = test::tempDir("cli-emg-assisted");
  const auto out = dir / "out";
  const std::string trial = test::dataPath("dm-bouncy/trial/");
  const auto r = test::runCli(dir, {"emg-assisted", "--model", test::dataPath("dm-bouncy/model/P1_lenhart2015.osim"), "--coordinates",
                                    trial + "DM_bouncy1_1_IK.mot", "--external-loads", trial + "DM_bouncy1_1_grf_Setup.xml", "--emg",
                                    trial + "DM_bouncy1_1_emg.sto", "--map", trial + "emg_to_muscle_map.csv", "--coordinates-to-track",
                                    "hip_flex_r", "knee_flex_r", "ankle_flex_r", "--secondary-coordinates", "knee_add_r", "knee_rot_r",
                                    "knee_tx_r", "knee_ty_r", "knee_tz_r", "pf_flex_r", "pf_rot_r", "pf_tilt_r", "pf_tx_r", "pf_ty_r",
                                    "pf_tz_r", "--secondary-driver", "knee_flex_r", "--end", "0.2", "--out", out.string()});
  std::printf("%s", r.output.c_str());
  ASSERT_TRUE(r.exitCode == 0 || r.exitCode == 1) << r.output;
  const io::Table force = io::readSto((out / "emg_assisted_forces.sto").string());
  const io::Table status = io::readSto((out / "emg_assisted_status.sto").string());
  const io::Table ex = io::readSto((out / "emg_assisted_excitations.sto").string());
  EXPECT_GE(force.column("vasmed_r"), 0);
  EXPECT_GE(force.column("soleus_r"), 0);
  EXPECT_EQ(force.rows(), status.rows());
  EXPECT_GE(force.data.minCoeff(), -1e-6);  // muscles pull (to the equilibrium tolerance)
  EXPECT_GE(ex.data.minCoeff(), 0.0);
  EXPECT_LE(ex.data.maxCoeff(), 1.0);
  // Exit code 1 exactly when a frame did not converge, and the status file says which.
  int bad = 0;
  for (Eigen::Index i = 0; i < status.rows(); ++i) bad += status.data(i, status.column("status")) != 0.0 ? 1 : 0;
  std::printf("dm-bouncy 0–0.2 s: %d of %ld frames not converged, exit code %d\n", bad, static_cast<long>(status.rows()), r.exitCode);
  EXPECT_EQ(r.exitCode, bad > 0 ? 1 : 0);

  // A second run refuses to overwrite.
  const auto again = test::runCli(dir, {"emg-assisted", "--model", test::dataPath("dm-bouncy/model/P1_lenhart2015.osim"), "--coordinates",
                                        trial + "DM_bouncy1_1_IK.mot", "--emg", trial + "DM_bouncy1_1_emg.sto", "--map",
                                        trial + "emg_to_muscle_map.csv", "--out", out.string()});
  EXPECT_EQ(again.exitCode, 2) << again.output;
}

TEST(CliEmgAssisted, BadInputExitsTwoWithoutOutput) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_emg.sto");
  const auto dir = test::tempDir("cli-emg-assisted-bad");
  const std::string trial = test::dataPath("dm-bouncy/trial/");
  const std::string emgText = test::readText(trial + "DM_bouncy1_1_emg.sto");
  test::writeText(dir / "unknown.csv", "emg_channel,muscle\nsemimem,semimem_r\nrf,no_such_muscle\n");
  test::writeText(dir / "missing.csv", "emg_channel,muscle\nsemimem,semimem_r\nnot_a_channel,recfem_r\n");
  // The EMG file with one value of the rf column replaced by NaN.
  std::string nanText = emgText;
  const size_t header = nanText.find("endheader");
  const size_t row = nanText.find('\n', nanText.find('\n', header + 10) + 1);  // first data row
  const size_t fieldStart = nanText.find('\t', row + 1);
  const size_t fieldEnd = nanText.find('\t', fieldStart + 1);
  nanText.replace(fieldStart + 1, fieldEnd - fieldStart - 1, "NaN");
  test::writeText(dir / "nan.sto", nanText);
  test::writeText(dir / "good.csv", "emg_channel,muscle\nsemimem,semimem_r\n");
  struct Case {
    std::string emg, map, expect;
  };
  const Case cases[] = {{trial + "DM_bouncy1_1_emg.sto", (dir / "unknown.csv").string(), "no_such_muscle"},
                        {trial + "DM_bouncy1_1_emg.sto", (dir / "missing.csv").string(), "not_a_channel"},
                        {(dir / "nan.sto").string(), (dir / "good.csv").string(), "NaN"}};
  for (const Case& c : cases) {
    const auto out = dir / "out";
    const auto r = test::runCli(dir, {"emg-assisted", "--model", test::dataPath("dm-bouncy/model/P1_lenhart2015.osim"), "--coordinates",
                                      trial + "DM_bouncy1_1_IK.mot", "--emg", c.emg, "--map", c.map, "--out", out.string()});
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out / "emg_assisted_forces.sto"));
    EXPECT_FALSE(fs::exists(out / "emg_assisted_status.sto"));
  }
}

// Issue 15.3/15.4: emg's per-muscle excitations go straight into emg-assisted (no --map), and
// by default it tracks the leg the EMG covers — its coordinates other than translations — not
// the pelvis translations, with OpenSim's column names.
TEST(CliEmgAssisted, TakesEmgsExcitationsAndTracksTheEmgLegByDefault) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_emg.sto");
  const auto dir = test::tempDir("cli-emg-assisted-default");
  const std::string trial = test::dataPath("dm-bouncy/trial/"), model = test::dataPath("dm-bouncy/model/P1_lenhart2015.osim");
  const auto ex = test::runCli(dir, {"emg", "--emg", trial + "DM_bouncy1_1_emg.sto", "--map", trial + "emg_to_muscle_map.csv", "--model", model,
                                     "--times", trial + "DM_bouncy1_1_IK.mot", "--envelope", "--out", (dir / "excitations.sto").string()});
  ASSERT_EQ(ex.exitCode, 0) << ex.output;
  const auto out = dir / "out";
  const auto r = test::runCli(dir, {"emg-assisted", "--model", model, "--coordinates", trial + "DM_bouncy1_1_IK.mot", "--external-loads",
                                    trial + "DM_bouncy1_1_grf_Setup.xml", "--emg", (dir / "excitations.sto").string(), "--start", "0.3",
                                    "--end", "0.33", "--out", out.string()});
  std::printf("%s", r.output.c_str());
  ASSERT_TRUE(r.exitCode == 0 || r.exitCode == 1) << r.output;
  const io::Table moments = io::readSto((out / "emg_assisted_moments.sto").string());
  EXPECT_GE(moments.column("knee_flex_r_moment"), 0);
  EXPECT_GE(moments.column("hip_flex_r_moment"), 0);
  for (const auto& l : moments.labels) {
    EXPECT_EQ(l.find("pelvis_t"), std::string::npos) << l;
    EXPECT_EQ(l.find("_l_"), std::string::npos) << l;
  }
  const std::string header = test::readText(out / "emg_assisted_moments.sto");
  EXPECT_NE(header.find("map none (per-muscle columns)"), std::string::npos);
  EXPECT_NE(header.find("low-pass 6 Hz (the default)"), std::string::npos);
  EXPECT_NE(r.output.find("not tracked, no muscle with EMG spans them (a leg or joint the EMG does not cover): mtp_angle_r"), std::string::npos)
      << r.output;
}

// Issue 12 item 4: CEINMS's execution from CEINMS's own files, writing CEINMS's output files.
TEST(CliEmgAssisted, CeinmsSetupWritesCeinmsFiles) {
  MYOKNEE_REQUIRE_DATA("ceinms/reference-calibration/setup_uncal__Running1__EA.xml");
  const auto dir = test::tempDir("cli-emg-assisted-ceinms");
  const std::string ref = test::dataPath("ceinms/reference-calibration/");
  // The setup's own outputDirectory (relative to the setup's folder, as CEINMS resolves it): a
  // copy of the setup here, naming the shared files by absolute path.
  std::string setup = test::readText(ref + "setup_uncal__Running1__EA.xml");
  for (const std::string f : {"uncalibratedSubject.xml", "inputData__Running1_.xml", "execution_EA.xml", "excitationGenerator.xml"})
    setup.replace(setup.find(">" + f + "<") + 1, f.size(), ref + f);
  test::writeText(dir / "setup.xml", setup);
  const auto r = test::runCli(dir, {"emg-assisted", "--setup", (dir / "setup.xml").string()});
  std::printf("%s", r.output.c_str());
  EXPECT_EQ(r.exitCode, 0) << r.output;
  const fs::path out = dir / "out/exec/uncal/_Running1_/EA";
  for (const char* f : {"Activations", "FiberLenghts", "NormFiberLengths", "FiberVelocities", "NormFiberVelocities", "PennationAngles",
                        "MuscleForces", "Torques", "AdjustedEmgs", "Status"})
    EXPECT_TRUE(fs::exists(out / (std::string(f) + ".sto"))) << f;
  const io::Table torques = io::readSto((out / "Torques.sto").string());
  EXPECT_EQ(torques.labels, (std::vector<std::string>{"R_hip_aa", "R_hip_fe", "R_knee_fe", "R_ankle_fe"}));
  EXPECT_EQ(torques.rows(), 78);
  const io::Table forces = io::readSto((out / "MuscleForces.sto").string());
  EXPECT_EQ(forces.labels.size(), 34u);
  EXPECT_GE(forces.column("psoas_r"), 0);
  const io::Table status = io::readSto((out / "Status.sto").string());
  EXPECT_EQ(status.data.col(status.column("status")).cwiseAbs().sum(), 0.0);  // 0 of 78 not converged, exit 0

  // Open-loop into --out; a second run without --overwrite refuses and changes nothing.
  const auto ol = test::runCli(dir, {"emg-assisted", "--setup", ref + "setup_uncal__Running1__OLoffline.xml", "--out", (dir / "ol").string()});
  EXPECT_EQ(ol.exitCode, 0) << ol.output;
  EXPECT_TRUE(fs::exists(dir / "ol/Torques.sto"));
  EXPECT_FALSE(fs::exists(dir / "ol/Status.sto"));
  const std::string before = test::readText(dir / "ol/Torques.sto");
  const auto again = test::runCli(dir, {"emg-assisted", "--setup", ref + "setup_uncal__Running1__OLoffline.xml", "--out", (dir / "ol").string()});
  EXPECT_EQ(again.exitCode, 2) << again.output;
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos) << again.output;
  EXPECT_EQ(test::readText(dir / "ol/Torques.sto"), before);

  // Bad input: exit 2, the file and element named, nothing written.
  std::string missing = setup;
  missing.replace(missing.find(ref + "uncalibratedSubject.xml"), ref.size() + 23, (dir / "no_subject.xml").string());
  test::writeText(dir / "missing.xml", missing);
  const auto bad = test::runCli(dir, {"emg-assisted", "--setup", (dir / "missing.xml").string(), "--out", (dir / "bad").string()});
  EXPECT_EQ(bad.exitCode, 2) << bad.output;
  EXPECT_NE(bad.output.find("no_subject.xml"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("subjectFile"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad"));
  const auto mixed = test::runCli(dir, {"emg-assisted", "--setup", (dir / "setup.xml").string(), "--model",
                                        test::dataPath("dm-bouncy/model/P1_lenhart2015.osim"), "--out", (dir / "mixed").string()});
  EXPECT_EQ(mixed.exitCode, 2) << mixed.output;
  EXPECT_NE(mixed.output.find("takes no --model"), std::string::npos) << mixed.output;
  EXPECT_FALSE(fs::exists(dir / "mixed"));
}
