// Tests of the myoknee command-line tool, run as users run it: the built binary (MYOKNEE_CLI)
// with its output captured to a file. Real models come from ../shared/data (skipped when
// absent); bad inputs are written to a temporary folder.
#include "myoknee/io/table.h"
#include "myoknee/io/trc.h"
#include "cli_runner.h"
#include "opensim_readers.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <regex>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using myoknee::test::dataPath;
using myoknee::test::tempDir;
using myoknee::test::readText;
using myoknee::test::RunResult;
using myoknee::test::runCli;

using myoknee::test::writeText;

namespace {

/// The first integer after `label` at the start of a line of the report, or -1.
int countAfter(const std::string& output, const std::string& label) {
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(label, 0) != 0) continue;
    std::istringstream rest(line.substr(label.size()));
    int n = -1;
    rest >> n;
    return n;
  }
  return -1;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// No file in `dir` other than those the test wrote (no output, no temporary left behind).
int fileCount(const fs::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}
// A small valid OpenSim 4 model: one body on a pin.
const char* kTinyModel = R"(<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="tiny">
    <BodySet>
      <objects>
        <Body name="link">
          <mass>2.5</mass>
          <mass_center>0 -0.2 0</mass_center>
          <inertia>0.1 0.1 0.01 0 0 0</inertia>
        </Body>
      </objects>
    </BodySet>
    <JointSet>
      <objects>
        <PinJoint name="pin">
          <socket_parent_frame>/ground</socket_parent_frame>
          <socket_child_frame>/bodyset/link</socket_child_frame>
          <coordinates>
            <Coordinate name="knee_flex_r">
              <range>-0.5 2</range>
              <clamped>true</clamped>
            </Coordinate>
          </coordinates>
        </PinJoint>
      </objects>
    </JointSet>
  </Model>
</OpenSimDocument>
)";

/// Runs inspect on a model of ../shared/data and prints its report, for the record.
RunResult inspectData(const std::string& relative, const std::string& testName) {
  const fs::path dir = tempDir(testName);
  RunResult r = runCli(dir, {"inspect", dataPath(relative)});
  std::cout << "---- myoknee inspect " << relative << " (exit " << r.exitCode << ")\n" << r.output;
  return r;
}

}  // namespace

TEST(Cli, InspectTinyModelAndJson) {
  const fs::path dir = tempDir("cli-tiny");
  writeText(dir / "tiny.osim", kTinyModel);
  const fs::path json = dir / "tiny.json";
  const RunResult r = runCli(dir, {"inspect", (dir / "tiny.osim").string(), "--json", json.string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "tiny")) << r.output;
  EXPECT_TRUE(contains(r.output, "2.500 kg")) << r.output;
  EXPECT_EQ(countAfter(r.output, "joints:"), 1);
  EXPECT_TRUE(contains(r.output, "1 PinJoint")) << r.output;
  EXPECT_EQ(countAfter(r.output, "knee coords:"), 1);
  // The range of a rotational coordinate in degrees: 2 rad = 114.6 deg; the clamped flag.
  EXPECT_TRUE(contains(r.output, "114.6")) << r.output;
  EXPECT_TRUE(contains(r.output, "clamped")) << r.output;

  const auto j = nlohmann::json::parse(readText(json));
  EXPECT_EQ(j["model"]["name"], "tiny");
  EXPECT_EQ(j["model"]["openSimVersion"], 40000);
  EXPECT_DOUBLE_EQ(j["model"]["mass_kg"].get<double>(), 2.5);
  EXPECT_EQ(j["coordinates"]["list"][0]["rangeUnit"], "deg");
  EXPECT_NEAR(j["coordinates"]["list"][0]["range"][1].get<double>(), 2 * 180 / 3.14159265358979323846, 1e-9);
  EXPECT_EQ(j["coordinates"]["list"][0]["clamped"], true);
  EXPECT_EQ(j["muscles"]["count"], 0);

  // The same output again: refused without --overwrite, replaced with it.
  writeText(json, "keep");
  const RunResult again = runCli(dir, {"inspect", (dir / "tiny.osim").string(), "--json", json.string()});
  EXPECT_NE(again.exitCode, 0);
  EXPECT_TRUE(contains(again.output, json.string())) << again.output;
  EXPECT_TRUE(contains(again.output, "--overwrite")) << again.output;
  EXPECT_EQ(readText(json), "keep");
  const RunResult replaced =
      runCli(dir, {"inspect", (dir / "tiny.osim").string(), "--json", json.string(), "--overwrite"});
  EXPECT_EQ(replaced.exitCode, 0) << replaced.output;
  EXPECT_EQ(nlohmann::json::parse(readText(json))["model"]["name"], "tiny");
  EXPECT_EQ(fileCount(dir), 2);  // the model and its JSON, no temporary left
}

TEST(Cli, InspectTruncatedModelFails) {
  const fs::path dir = tempDir("cli-truncated");
  const std::string text = kTinyModel;
  const fs::path model = dir / "truncated.osim";
  writeText(model, text.substr(0, text.find("</PinJoint>")));
  const fs::path json = dir / "out.json";
  const RunResult r = runCli(dir, {"inspect", model.string(), "--json", json.string()});
  EXPECT_NE(r.exitCode, 0);
  EXPECT_TRUE(contains(r.output, model.string())) << r.output;
  EXPECT_TRUE(contains(r.output, "line")) << r.output;
  EXPECT_FALSE(fs::exists(json));
  EXPECT_EQ(fileCount(dir), 1);
}

TEST(Cli, InspectUnknownJointTypeFails) {
  const fs::path dir = tempDir("cli-unknown-joint");
  std::string text = kTinyModel;
  for (std::size_t p; (p = text.find("PinJoint")) != std::string::npos;) text.replace(p, 8, "BallJoint");
  const fs::path model = dir / "ball.osim";
  writeText(model, text);
  const fs::path json = dir / "out.json";
  const RunResult r = runCli(dir, {"inspect", model.string(), "--json", json.string()});
  EXPECT_NE(r.exitCode, 0);
  EXPECT_TRUE(contains(r.output, model.string())) << r.output;
  EXPECT_TRUE(contains(r.output, "BallJoint")) << r.output;
  EXPECT_TRUE(contains(r.output, "JointSet")) << r.output;  // the element's path
  EXPECT_TRUE(contains(r.output, "line 15")) << r.output;   // and its line
  EXPECT_FALSE(fs::exists(json));
  EXPECT_EQ(fileCount(dir), 1);
}

TEST(Cli, InspectMissingFileFails) {
  const fs::path dir = tempDir("cli-missing");
  const fs::path model = dir / "no-such-model.osim";
  const fs::path json = dir / "out.json";
  const RunResult r = runCli(dir, {"inspect", model.string(), "--json", json.string()});
  EXPECT_NE(r.exitCode, 0);
  EXPECT_TRUE(contains(r.output, model.string())) << r.output;
  EXPECT_FALSE(fs::exists(json));
  EXPECT_EQ(fileCount(dir), 0);
}

TEST(Cli, InspectJsonOntoExistingFileFailsBeforeReading) {
  // Refused even for a model that would fail: the output check comes first, nothing is touched.
  const fs::path dir = tempDir("cli-existing-json");
  writeText(dir / "tiny.osim", kTinyModel);
  const fs::path json = dir / "exists.json";
  writeText(json, "{}");
  const RunResult r = runCli(dir, {"inspect", (dir / "tiny.osim").string(), "--json", json.string()});
  EXPECT_NE(r.exitCode, 0);
  EXPECT_TRUE(contains(r.output, json.string())) << r.output;
  EXPECT_EQ(readText(json), "{}");
  EXPECT_EQ(fileCount(dir), 2);
}

TEST(Cli, InspectDm) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const RunResult r = inspectData("dm/DM.osim", "cli-dm");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  // 44 muscles as readOsim gives them: the ForceSet's <defaults> template is not a muscle.
  EXPECT_EQ(countAfter(r.output, "muscles:"), 44);
  EXPECT_TRUE(contains(r.output, "44 Millard2012EquilibriumMuscle")) << r.output;
  EXPECT_EQ(countAfter(r.output, "ligaments:"), 149);
  EXPECT_EQ(countAfter(r.output, "contacts:"), 2);
  EXPECT_EQ(countAfter(r.output, "contact meshes:"), 3);
  EXPECT_EQ(countAfter(r.output, "springs:"), 11);
  EXPECT_EQ(countAfter(r.output, "markers:"), 64);
  EXPECT_EQ(countAfter(r.output, "coordinates:"), 52);
  EXPECT_TRUE(contains(r.output, "12 right")) << r.output;
  for (const char* c : {"knee_flex_r", "knee_add_r", "knee_rot_r", "knee_tx_r", "knee_ty_r", "knee_tz_r", "pf_flex_r",
                        "pf_rot_r", "pf_tilt_r", "pf_tx_r", "pf_ty_r", "pf_tz_r"})
    EXPECT_TRUE(contains(r.output, std::string("    ") + c + " ")) << c;
  EXPECT_TRUE(contains(r.output, "Patella.stl")) << "the missing display mesh is a warning";
  EXPECT_TRUE(contains(r.output, "40000"));
}

// Issue 15.10: GC5's 21 missing display meshes are one warning line, not 21; the log is on stderr.
TEST(Cli, InspectGroupsMissingDisplayMeshesInOneLine) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const fs::path dir = tempDir("cli-inspect-meshes");
  const RunResult r = runCli(dir, {"inspect", dataPath("ps/models/GC5.osim")});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find(": 21 display meshes not found beside the model or in its Geometry folder"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find(": display mesh '"), std::string::npos) << r.output;
  // Logs go to stderr: with stdout alone discarded, the warning of a run is still seen.
  const std::string cmd = std::string(MYOKNEE_CLI) + " id --model " + dataPath("ps/models/GC5.osim") + " --coordinates " +
                          dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot") + " --end 0.1 --out " + (dir / "id.sto").string() + " 2>" +
                          (dir / "err.txt").string() + " >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string err = readText(dir / "err.txt");
  EXPECT_NE(err.find("[info] wrote"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n') > 0, true);
}

TEST(Cli, InspectDmWithMarkersReservesAndJson) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const fs::path dir = tempDir("cli-dm-json");
  const fs::path json = dir / "dm.json";
  const RunResult r = runCli(dir, {"inspect", dataPath("dm/DM.osim"), "--markers", dataPath("dm/DM_markers.xml"),
                                   "--reserves", dataPath("dm/DM_reserve_actuators.xml"), "--json", json.string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(countAfter(r.output, "markers:"), 72);
  const auto j = nlohmann::json::parse(readText(json));
  EXPECT_EQ(j["markers"]["count"], 72);
  EXPECT_EQ(j["actuators"]["count"].get<int>(), countAfter(r.output, "actuators:"));
  EXPECT_GT(j["actuators"]["count"].get<int>(), 0);
  EXPECT_EQ(j["muscles"]["count"], 44);
  EXPECT_EQ(j["ligaments"]["count"], 149);
  EXPECT_EQ(j["contacts"]["count"], 2);
  EXPECT_EQ(j["coordinates"]["knee"]["right"], 12);
  EXPECT_NEAR(j["model"]["mass_kg"].get<double>(), 69.98, 0.01);
}

TEST(Cli, InspectDmBouncyLenhart) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const RunResult r = inspectData("dm-bouncy/model/P1_lenhart2015.osim", "cli-bouncy");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(countAfter(r.output, "muscles:"), 44);
  EXPECT_EQ(countAfter(r.output, "ligaments:"), 76);
  EXPECT_EQ(countAfter(r.output, "contacts:"), 3);
  EXPECT_EQ(countAfter(r.output, "contact meshes:"), 4);
  EXPECT_TRUE(contains(r.output, "(0 missing)")) << r.output;
  EXPECT_EQ(countAfter(r.output, "springs:"), 12);
  EXPECT_EQ(countAfter(r.output, "markers:"), 43);
  EXPECT_TRUE(contains(r.output, "12 right")) << r.output;
  for (const char* c : {"tf_contact_Med", "tf_contact_Lat", "pf_contact"}) EXPECT_TRUE(contains(r.output, c)) << c;
}

TEST(Cli, InspectJamWalkingReportsMissingFemurCartilage) {
  MYOKNEE_REQUIRE_DATA("jam-walking/model/lenhart2015.osim");
  const RunResult r = inspectData("jam-walking/model/lenhart2015.osim", "cli-jam");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(countAfter(r.output, "muscles:"), 44);
  EXPECT_EQ(countAfter(r.output, "ligaments:"), 76);
  EXPECT_EQ(countAfter(r.output, "contacts:"), 2);
  EXPECT_EQ(countAfter(r.output, "markers:"), 39);
  EXPECT_TRUE(contains(r.output, "12 right")) << r.output;
  // The missing mesh is listed as missing and warned about, naming the contacts that need it.
  EXPECT_TRUE(contains(r.output, "lenhart2015-R-femur-cartilage.stl [MISSING]")) << r.output;
  EXPECT_TRUE(contains(r.output, "[model] contact mesh 'femur_cartilage'")) << r.output;
  EXPECT_GE(countAfter(r.output, "warnings:"), 1);
}

TEST(Cli, InspectGc5Couplers) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const RunResult r = inspectData("ps/models/GC5.osim", "cli-gc5");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(countAfter(r.output, "muscles:"), 80);
  EXPECT_EQ(countAfter(r.output, "actuators:"), 19);
  EXPECT_EQ(countAfter(r.output, "coordinates:"), 25);
  EXPECT_EQ(countAfter(r.output, "constraints:"), 2);
  EXPECT_TRUE(contains(r.output, "knee_angle_r_beta = f(knee_angle_r)")) << r.output;
  EXPECT_TRUE(contains(r.output, "knee_angle_l_beta = f(knee_angle_l)")) << r.output;
  EXPECT_TRUE(contains(r.output, "30000"));
  // The dependent coordinates carry the coupled flag in the knee list.
  std::istringstream lines(r.output);
  int coupledBeta = 0;
  for (std::string line; std::getline(lines, line);)
    if (contains(line, "_beta ") && contains(line, "coupled") && !contains(line, "= f(")) ++coupledBeta;
  EXPECT_EQ(coupledBeta, 2) << r.output;
}

// ---- ik, id through the tool (the demo: test_cli_demo.cpp) ----

TEST(Cli, IdWithAMissingModelFailsWithoutOutput) {
  const fs::path dir = tempDir("cli-ik-id");
  ASSERT_EQ(runCli(dir, {"demo", "--out", (dir / "demo").string()}).exitCode, 0);
  const RunResult noModel = runCli(dir, {"id", "--model", (dir / "none.osim").string(), "--coordinates",
                                         (dir / "demo" / "demo_ik.mot").string(), "--out", (dir / "x.sto").string()});
  EXPECT_NE(noModel.exitCode, 0);
  EXPECT_NE(noModel.output.find("none.osim"), std::string::npos) << noModel.output;
  EXPECT_FALSE(fs::exists(dir / "x.sto"));
}

TEST(Cli, IdOnJamWalkingWritesOpenSimColumnsAndRejectsBadRanges) {
  MYOKNEE_REQUIRE_DATA("jam-walking/model/lenhart2015.osim");
  const fs::path dir = tempDir("cli-id-jam");
  const std::string model = dataPath("jam-walking/model/lenhart2015.osim");
  const std::string q = dataPath("jam-walking/reference/results/comak/walking_values.sto");
  const std::string loads = dataPath("jam-walking/motion/overground_17_ext_loads.xml");
  const fs::path out = dir / "id.sto";
  // Its femoral cartilage mesh is missing: inverse dynamics includes articular contact unless excluded.
  const RunResult noMesh = runCli(dir, {"id", "--model", model, "--coordinates", q, "--external-loads", loads, "--lowpass", "6",
                                        "--start", "1.26", "--end", "2.32", "--exclude", "Muscles", "--out", out.string()});
  EXPECT_EQ(noMesh.exitCode, 2) << noMesh.output;
  EXPECT_NE(noMesh.output.find("lenhart2015-R-femur-cartilage.stl"), std::string::npos) << noMesh.output;
  EXPECT_NE(noMesh.output.find("--exclude Contacts"), std::string::npos) << noMesh.output;
  EXPECT_FALSE(fs::exists(out));
  const RunResult r = runCli(dir, {"id", "--model", model, "--coordinates", q, "--external-loads", loads, "--lowpass", "6",
                                   "--start", "1.26", "--end", "2.32", "--exclude", "Muscles", "Contacts", "--out", out.string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string text = readText(out);
  EXPECT_NE(text.find("hip_flex_r_moment"), std::string::npos);
  EXPECT_NE(text.find("ankle_flex_l_force"), std::string::npos);  // Coupled in OpenSim 4: "_force"
  EXPECT_NE(text.find("nRows=107"), std::string::npos);

  const fs::path bad = dir / "bad.sto";
  const RunResult late = runCli(dir, {"id", "--model", model, "--coordinates", q, "--external-loads", loads,
                                      "--start", "9", "--end", "10", "--exclude", "Contacts", "--out", bad.string()});
  EXPECT_EQ(late.exitCode, 2) << late.output;
  EXPECT_NE(late.output.find("walking_values.sto"), std::string::npos) << late.output;
  EXPECT_FALSE(fs::exists(bad));
}

TEST(Cli, IkOnJamWalkingRejectsATimeRangeOutsideTheMarkers) {
  MYOKNEE_REQUIRE_DATA("jam-walking/model/lenhart2015.osim");
  const fs::path dir = tempDir("cli-ik-jam");
  const fs::path out = dir / "ik.mot";
  const RunResult r = runCli(dir, {"ik", "--model", dataPath("jam-walking/model/lenhart2015.osim"), "--markers",
                                   dataPath("jam-walking/motion/overground_17.trc"), "--start", "5", "--end", "6", "--out",
                                   out.string()});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("overground_17.trc"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, IdRejectsCoordinatesWithAMissingColumnOrNaN) {
  MYOKNEE_REQUIRE_DATA("jam-walking/model/lenhart2015.osim");
  const fs::path dir = tempDir("cli-id-bad");
  const std::string model = dataPath("jam-walking/model/lenhart2015.osim");
  const std::string text = readText(dataPath("jam-walking/reference/results/comak/walking_values.sto"));

  // A copy without the hip_flex_r column (header says 53 columns: fix it to 52).
  {
    std::istringstream in(text);
    std::ofstream out(dir / "missing.sto");
    bool body = false;
    int drop = -1;
    for (std::string line; std::getline(in, line);) {
      if (!body) {
        if (line.rfind("nColumns=", 0) == 0) line = "nColumns=52";
        out << line << "\n";
        if (line == "endheader") body = true;
        continue;
      }
      std::vector<std::string> f;
      std::stringstream ls(line);
      for (std::string x; std::getline(ls, x, '\t');) f.push_back(x);
      if (drop < 0) drop = static_cast<int>(std::find(f.begin(), f.end(), "hip_flex_r") - f.begin());
      f.erase(f.begin() + drop);
      for (size_t k = 0; k < f.size(); ++k) out << (k ? "\t" : "") << f[k];
      out << "\n";
    }
  }
  const RunResult missing = runCli(dir, {"id", "--model", model, "--coordinates", (dir / "missing.sto").string(),
                                         "--exclude", "Contacts", "--out", (dir / "a.sto").string()});
  EXPECT_EQ(missing.exitCode, 2) << missing.output;
  EXPECT_NE(missing.output.find("missing.sto"), std::string::npos) << missing.output;
  EXPECT_NE(missing.output.find("hip_flex_r"), std::string::npos) << missing.output;
  EXPECT_FALSE(fs::exists(dir / "a.sto"));

  // A copy with NaN in the 5th data row.
  {
    std::string nan = text;
    size_t pos = nan.find("endheader");
    for (int k = 0; k < 6; ++k) pos = nan.find('\n', pos + 1);
    const size_t tab = nan.find('\t', pos + 1);
    const size_t end = nan.find('\t', tab + 1);
    nan.replace(tab + 1, end - tab - 1, "NaN");
    std::ofstream(dir / "nan.sto") << nan;
  }
  const RunResult withNan = runCli(dir, {"id", "--model", model, "--coordinates", (dir / "nan.sto").string(), "--out",
                                         (dir / "b.sto").string()});
  EXPECT_EQ(withNan.exitCode, 2) << withNan.output;
  EXPECT_NE(withNan.output.find("nan.sto"), std::string::npos) << withNan.output;
  EXPECT_NE(withNan.output.find("line"), std::string::npos) << withNan.output;
  EXPECT_FALSE(fs::exists(dir / "b.sto"));
}

// ---- c3d-export ----

TEST(Cli, C3dExportWritesTrcGrfAndEmg) {
  MYOKNEE_REQUIRE_DATA("ps/c3d/PS_ngait_og_ss1.c3d");
  const fs::path dir = tempDir("cli-c3d");
  const std::string c3d = myoknee::test::dataPath("ps/c3d/PS_ngait_og_ss1.c3d");
  const RunResult r = runCli(dir, {"c3d-export", c3d, "--out", (dir / "out").string(), "--rotate=-x,z,y", "--emg-channels", "vasmed", "vaslat"});
  std::printf("%s", r.output.c_str());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  for (const char* f : {"PS_ngait_og_ss1.trc", "PS_ngait_og_ss1_grf.mot", "PS_ngait_og_ss1_emg.sto"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  EXPECT_NE(r.output.find("51 markers"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("3 force plates"), std::string::npos) << r.output;
  const auto emg = myoknee::io::readSto((dir / "out" / "PS_ngait_og_ss1_emg.sto").string());
  EXPECT_EQ(emg.labels, (std::vector<std::string>{"vasmed", "vaslat"}));
  EXPECT_EQ(emg.rows(), 1450);
  const RunResult again = runCli(dir, {"c3d-export", c3d, "--out", (dir / "out").string()});
  EXPECT_EQ(again.exitCode, 2);
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos) << again.output;
  const RunResult badRotation = runCli(dir, {"c3d-export", c3d, "--out", (dir / "bad").string(), "--rotate", "x,y,q"});
  EXPECT_EQ(badRotation.exitCode, 2);
  EXPECT_FALSE(fs::exists(dir / "bad")) << "nothing is written for bad input";
}

// OpenSim 4.5's readers load what c3d-export writes: the .trc's rows whose last marker is
// missing hold NaN, not empty fields (TRCFileAdapter refused line 84: 154 columns against 155),
// and the analog .sto's "load cell" channel is load_cell (Storage split it into two labels).
TEST(Cli, C3dExportFilesAreReadByOpenSimsReaders) {
  MYOKNEE_REQUIRE_DATA("ps/c3d/PS_ngait_og_ss1.c3d");
  const fs::path dir = tempDir("cli-c3d-opensim");
  const std::string c3d = myoknee::test::dataPath("ps/c3d/PS_ngait_og_ss1.c3d");
  const RunResult r = runCli(dir, {"c3d-export", c3d, "--out", (dir / "out").string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string trc = (dir / "out" / "PS_ngait_og_ss1.trc").string();
  EXPECT_EQ(myoknee::test::opensimTrcProblem(trc), "");
  EXPECT_NE(readText(trc).find("\tNaN"), std::string::npos) << "the trial has marker gaps";
  for (const char* f : {"PS_ngait_og_ss1_grf.mot", "PS_ngait_og_ss1_analog.sto"}) {
    EXPECT_EQ(myoknee::test::opensimStorageProblem((dir / "out" / f).string()), "") << f;
    EXPECT_EQ(myoknee::test::storageV1Problem((dir / "out" / f).string()), "") << f;  // and Storage: no NaN
  }
  // A NaN COP would stop Storage (ExternalLoads reads the .mot with it): refused.
  const RunResult nanCop = runCli(dir, {"c3d-export", c3d, "--out", (dir / "nan").string(), "--cop-unloaded", "nan"});
  EXPECT_EQ(nanCop.exitCode, 2) << nanCop.output;
  EXPECT_NE(nanCop.output.find("--cop-unloaded nan: OpenSim's Storage"), std::string::npos) << nanCop.output;
  EXPECT_FALSE(fs::exists(dir / "nan"));
  const auto analog = myoknee::io::readSto((dir / "out" / "PS_ngait_og_ss1_analog.sto").string());
  EXPECT_GE(analog.column("load_cell"), 0);
  EXPECT_NE(readText(dir / "out" / "PS_ngait_og_ss1_analog.sto").find("'load cell' as load_cell"), std::string::npos);
  // Our reader takes the NaN gaps back as gaps.
  const auto markers = myoknee::io::readTrc(trc);
  EXPECT_EQ(markers.markers.size(), 51u);
  EXPECT_TRUE(markers.xyz.array().isNaN().any());
}

// Issue 15.6: one time base — the summary's events in the files' time (t = 0 at c3d frame 611,
// the .trc's OrigDataStartFrame) with c3d's beside; an unloaded plate's samples are all zeros
// (no plate-centre COP, no noise force).
TEST(Cli, C3dExportOneTimeBaseAndUnloadedPlatesAreZeros) {
  MYOKNEE_REQUIRE_DATA("ps/c3d/PS_ngait_og_ss1.c3d");
  const fs::path dir = tempDir("cli-c3d-time");
  const RunResult r = runCli(dir, {"c3d-export", myoknee::test::dataPath("ps/c3d/PS_ngait_og_ss1.c3d"), "--out", (dir / "out").string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("event Left Foot Off at 0.7750 s (c3d time 5.8583 s, frame 1 at 0 s)"), std::string::npos) << r.output;
  EXPECT_EQ(myoknee::io::readTrc((dir / "out" / "PS_ngait_og_ss1.trc").string()).origDataStartFrame, 611);
  const auto grf = myoknee::io::readSto((dir / "out" / "PS_ngait_og_ss1_grf.mot").string());
  int unloaded = 0;
  for (int p = 1; p <= 3; ++p) {
    const int vz = grf.requireColumn(std::to_string(p) + "_ground_force_vz");
    for (Eigen::Index k = 0; k < grf.rows(); ++k) {
      if (std::abs(grf.data(k, vz)) >= 10) continue;
      ++unloaded;
      for (const char* c : {"_ground_force_vx", "_ground_force_vy", "_ground_force_vz", "_ground_force_px", "_ground_force_py",
                            "_ground_force_pz", "_ground_torque_x", "_ground_torque_y", "_ground_torque_z"})
        ASSERT_EQ(grf.data(k, grf.requireColumn(std::to_string(p) + c)), 0.0) << p << c << " row " << k;
    }
  }
  EXPECT_GT(unloaded, 1000);
  std::printf("ss1: %d unloaded plate samples, all zeros\n", unloaded);
}

// Issue 15.11: static optimisation on a 12-DoF knee whose secondary coordinates are free warns
// that the result is not meaningful and points to the alternatives; GC5 (1-DoF knees) does not.
TEST(Cli, StaticOptimizationWarnsOnFreeSecondaryKneeCoordinates) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const fs::path dir = tempDir("cli-so-12dof");
  const std::string trial = dataPath("dm-bouncy/trial/");
  const RunResult r = runCli(dir, {"so", "--model", dataPath("dm-bouncy/model/P1_lenhart2015.osim"), "--coordinates", trial + "DM_bouncy1_1_IK.mot",
                                   "--external-loads", trial + "DM_bouncy1_1_grf_Setup.xml", "--start", "0.3", "--end", "0.31", "--out",
                                   (dir / "so").string()});
  std::printf("%s", r.output.c_str());
  EXPECT_NE(r.output.find("static optimisation with 14 free secondary knee coordinates (pf_flex_r pf_rot_r pf_tilt_r pf_tx_r pf_ty_r "
                          "pf_tz_r knee_add_r knee_rot_r knee_tx_r knee_ty_r knee_tz_r pf_l_r3 pf_l_tx pf_l_ty)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("is not meaningful"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("myoknee comak"), std::string::npos) << r.output;
}

TEST(Cli, StaticOptimizationOnPsWritesActivationsForcesAndStatus) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const fs::path dir = tempDir("cli-so");
  const std::vector<std::string> base = {"so", "--model", dataPath("ps/models/GC5.osim"), "--coordinates",
                                         dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot"), "--external-loads",
                                         dataPath("ps/grf/PS_ngait_og_ss1_External_Forces.xml"), "--out",
                                         (dir / "ss1").string()};
  const RunResult r = runCli(dir, {base[0], base[1], base[2], base[3], base[4], base[5], base[6], base[7], base[8]});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string status = readText(dir / "ss1_StaticOptimization_status.sto");
  EXPECT_NE(status.find("max_moment_error"), std::string::npos);
  EXPECT_NE(readText(dir / "ss1_StaticOptimization_activation.sto").find("vasmed_l"), std::string::npos);
  EXPECT_NE(r.output.find("(132 frames, 0 not optimal)"), std::string::npos) << r.output;  // every frame optimal
  EXPECT_EQ(r.output.find("free secondary knee coordinates"), std::string::npos) << r.output;  // GC5's knees are 1-DoF
  EXPECT_NE(r.output.find("largest reserve force"), std::string::npos) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex("largest reserve force [0-9.e+-]+ (N|N·m) \\(")) ) << r.output;
  // Running again without --overwrite replaces nothing.
  const RunResult again = runCli(dir, {base[0], base[1], base[2], base[3], base[4], base[5], base[6], base[7], base[8]});
  EXPECT_EQ(again.exitCode, 2) << again.output;
}
