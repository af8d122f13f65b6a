// Every kind of file myoknee writes, read back the way OpenSim 4.5's own readers read it (issue 29
// item 5): each .sto/.mot with Storage's version=1 rules (tests/opensim_readers.h, storageV1Problem:
// no NaN, since Storage keeps one row and zeros from the first), and each written model with its
// meshes resolving from the folder it is written to.
#include "cli_runner.h"
#include "opensim_readers.h"
#include "shared_data.h"

#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using myoknee::test::dataPath;
using myoknee::test::readText;
using myoknee::test::RunResult;
using myoknee::test::runCliVector;
using myoknee::test::storageV1Problem;
using myoknee::test::tempDir;
using myoknee::test::writeText;

namespace {

/// Every .sto and .mot under `dir`, checked by storageV1Problem; returns how many were checked.
int expectStorageReadsEvery(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (ext != ".sto" && ext != ".mot") continue;
    EXPECT_EQ(storageV1Problem(e.path().string()), "") << e.path();
    const std::string text = readText(e.path());
    EXPECT_EQ(text.find("NaN", text.find("endheader")), std::string::npos) << e.path();
    ++n;
  }
  return n;
}

/// The reader's warnings of meshes it did not find.
long missingMeshes(const myoknee::model::ModelSpec& spec) {
  return std::count_if(spec.warnings.begin(), spec.warnings.end(), [](const std::string& w) { return w.find("not found") != std::string::npos; });
}

}  // namespace

// The rule itself: what writeSto writes passes; a NaN token, an inf, a blank-separated row, a
// missing version=1 and a row count that lies each fail, naming the line.
TEST(StorageV1, ReadsWhatWriteStoWritesAndRefusesNaN) {
  const fs::path dir = tempDir("storage-v1");
  myoknee::io::Table t;
  t.name = "t";
  t.labels = {"a", "b"};
  t.time = {0, 0.5};
  t.data.resize(2, 2);
  t.data << 1, -2.5e-300, 3, 4;
  myoknee::io::writeSto(t, (dir / "good.sto").string());
  EXPECT_EQ(storageV1Problem((dir / "good.sto").string()), "");
  const std::string header = "t\nversion=1\nnRows=2\nnColumns=3\ninDegrees=no\nendheader\ntime\ta\tb\n";
  writeText(dir / "nan.sto", header + "0\t1\t2\n0.5\tnan\t4\n");
  EXPECT_EQ(storageV1Problem((dir / "nan.sto").string()), "line 9: field 'nan' is not a finite number");
  writeText(dir / "inf.sto", header + "0\t1\t2\n0.5\tinf\t4\n");
  EXPECT_EQ(storageV1Problem((dir / "inf.sto").string()), "line 9: field 'inf' is not a finite number");
  writeText(dir / "blank.sto", header + "0 1 2\n0.5\t3\t4\n");
  EXPECT_EQ(storageV1Problem((dir / "blank.sto").string()), "line 8: 1 fields, nColumns=3");
  writeText(dir / "noversion.sto", "t\nnRows=1\nnColumns=2\ninDegrees=no\nendheader\ntime\ta\n0\t1\n");
  EXPECT_EQ(storageV1Problem((dir / "noversion.sto").string()), "no version=1 line");
  writeText(dir / "rows.sto", header + "0\t1\t2\n");
  EXPECT_EQ(storageV1Problem((dir / "rows.sto").string()), "1 rows, nRows=2");
}

// contact and COMAK write the contact of regions that touch nothing: their centres of pressure
// and proximity are undefined (NaN inside) and written 0, with max_pressure 0 flagging them and
// the header saying so; every file reads with Storage.
TEST(OpenSimReadBack, ContactAndComakWriteNoNaNWhereNothingTouches) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const fs::path dir = tempDir("read-back-contact");
  const std::string model = dataPath("dm-bouncy/model/P1_lenhart2015.osim"), q = dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot");
  RunResult r = runCliVector(dir, {"contact", "--model", model, "--coordinates", q, "--out", (dir / "contact").string(), "--prefix", "c"});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = runCliVector(dir, {"comak", "--model", model, "--coordinates", q, "--start", "0", "--end", "0.02", "--out", (dir / "comak").string()});
  ASSERT_TRUE(r.exitCode == 0 || r.exitCode == 1) << r.output;  // 1: a frame not converged (reported per frame)
  EXPECT_GE(expectStorageReadsEvery(dir / "contact"), 1);
  EXPECT_GE(expectStorageReadsEvery(dir / "comak"), 6);
  int flagged = 0, checkedFiles = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find("contact") == std::string::npos || e.path().extension() != ".sto") continue;
    const myoknee::io::Table c = myoknee::io::readSto(e.path().string());
    if (c.column(c.labels.front()) < 0 || c.labels.front().find(".num_contacting_triangles") == std::string::npos) continue;
    ++checkedFiles;
    EXPECT_NE(readText(e.path()).find("center_of_pressure and center_of_proximity are 0 where undefined"), std::string::npos) << e.path();
    for (const std::string& label : c.labels) {
      const auto at = label.find("max_pressure");
      if (at == std::string::npos) continue;
      const std::string cop = label.substr(0, at) + "center_of_pressure" + label.substr(at + 12);
      for (Eigen::Index row = 0; row < c.rows(); ++row)
        if (c.data(row, c.column(label)) == 0) {
          ++flagged;
          for (const char* axis : {"_x", "_y", "_z"}) EXPECT_EQ(c.data(row, c.requireColumn(cop + axis)), 0.0) << label;
        }
    }
  }
  EXPECT_GE(checkedFiles, 2);
  EXPECT_GE(flagged, 500) << "the run has regions without pressure (the case the rule is for; 538 here)";
  std::printf("contact/comak: %d region-frames without pressure, centres written 0\n", flagged);
}

// ik, id, so, jcf and emg on a short window: every table reads with Storage.
TEST(OpenSimReadBack, IkIdSoJcfEmgOutputsReadWithStorage) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_emg.sto");
  const fs::path dir = tempDir("read-back-gc5");
  fs::create_directories(dir / "out");
  const std::string model = dataPath("ps/models/GC5.osim"), q = dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot");
  const std::string loads = dataPath("ps/grf/PS_ngait_og_ss1_External_Forces.xml"), grf = dataPath("ps/grf/PS_ngait_og_ss1_kinetics.mot");
  RunResult r = runCliVector(dir, {"ik", "--model", model, "--markers", dataPath("ps/trc/PS_ngait_og_ss1.trc"), "--start", "0", "--end", "0.05",
                                   "--out", (dir / "out" / "ik.mot").string()});
  EXPECT_TRUE(r.exitCode == 0 || r.exitCode == 1) << r.output;
  r = runCliVector(dir, {"id", "--model", model, "--coordinates", q, "--external-loads", loads, "--grf", grf, "--out", (dir / "out" / "id.sto").string()});
  EXPECT_EQ(r.exitCode, 0) << r.output;
  r = runCliVector(dir, {"so", "--model", model, "--coordinates", q, "--external-loads", loads, "--grf", grf, "--start", "0.5", "--end", "0.55",
                         "--out", (dir / "out" / "so").string()});
  EXPECT_TRUE(r.exitCode == 0 || r.exitCode == 1) << r.output;
  std::string forces;
  for (const auto& e : fs::recursive_directory_iterator(dir / "out"))
    if (e.path().filename().string().find("force") != std::string::npos) forces = e.path().string();
  ASSERT_FALSE(forces.empty());
  r = runCliVector(dir, {"jcf", "--model", model, "--coordinates", q, "--forces", forces, "--external-loads", loads, "--grf", grf,
                         "--out", (dir / "out" / "jcf").string()});
  EXPECT_EQ(r.exitCode, 0) << r.output;
  r = runCliVector(dir, {"emg", "--emg", dataPath("dm-bouncy/trial/DM_bouncy1_1_emg.sto"), "--map", dataPath("dm-bouncy/trial/emg_to_muscle_map.csv"),
                         "--envelope", "--out", (dir / "out" / "emg.sto").string()});
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_GE(expectStorageReadsEvery(dir / "out"), 6);
  EXPECT_NE(readText(dir / "out" / "ik_ik_marker_errors.sto").find("\tmarkers_present\n"), std::string::npos);
}

// A model written to another folder than its source loads with every mesh its source loads: the
// 12-DoF calibration's writer (calibration_12dof/calibrated.osim failed in OpenSim: "Couldn't find
// file 'Femoral_Component.stl'") and couple-knee's.
TEST(OpenSimReadBack, WrittenModelsFindTheirMeshesFromWhereTheyAreWritten) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const fs::path dir = tempDir("read-back-meshes");
  const std::string source = dataPath("dm-bouncy/model/P1_lenhart2015.osim");
  const myoknee::model::ModelSpec original = myoknee::io::readOsim(source);
  fs::create_directories(dir / "calibration_12dof");
  const std::string written = (dir / "calibration_12dof" / "calibrated.osim").string();
  myoknee::io::writeOsimWithMuscleValues(source, {}, "read-back test", written);
  const myoknee::model::ModelSpec back = myoknee::io::readOsim(written);
  ASSERT_EQ(back.contactMeshes.size(), original.contactMeshes.size());
  int meshes = 0;
  for (const auto& m : back.contactMeshes) {
    EXPECT_TRUE(m.meshFound) << m.name << ": " << m.meshFile;
    if (!m.meshBackFile.empty()) EXPECT_TRUE(m.meshBackFound) << m.name << ": " << m.meshBackFile;
    meshes += 1 + !m.meshBackFile.empty();
  }
  EXPECT_EQ(missingMeshes(back), missingMeshes(original));
  EXPECT_GE(meshes, 5);  // DM P1: 5 mesh files of its contact meshes
  const std::string text = readText(written);
  EXPECT_EQ(text.find("<mesh_file>Femoral_Component.stl</mesh_file>"), std::string::npos) << "a bare name would not resolve from " << dir;
  std::printf("%d contact mesh files resolve from %s; display meshes missing: %ld (the source: %ld)\n", meshes,
              (dir / "calibration_12dof").c_str(), missingMeshes(back), missingMeshes(original));
}
