// The tool's output sets (issue 14): a write failure leaves no file of the set, a stale temporary of
// a dead run is cleaned, and two runs of every subcommand give byte-identical files.
#include "cli_runner.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using myoknee::test::dataPath;
namespace mt = myoknee::test;
using myoknee::test::readText;
using myoknee::test::RunResult;
using myoknee::test::runCliVector;
using myoknee::test::tempDir;

namespace {

std::map<std::string, std::string> contents(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = readText(e.path());
  return out;
}

/// `myoknee <args>` with the file size limited to `kib` KiB and SIGXFSZ ignored, so that writing
/// past the limit fails as a full disk does (EFBIG), and the command's exit code.
RunResult runWithFileSizeLimit(const fs::path& dir, int kib, const std::vector<std::string>& args) {
  std::string command = "trap '' XFSZ; ulimit -f " + std::to_string(kib) + "; exec " + mt::quoted(MYOKNEE_CLI);
  for (const auto& a : args) command += " " + mt::quoted(a);
  const fs::path log = dir / "limited-output.txt";
  const std::string shell = "bash -c " + mt::quoted(command) + " > " + mt::quoted(log.string()) + " 2>&1";
  const int status = std::system(shell.c_str());
  RunResult r;
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = readText(log);
  fs::remove(log);
  return r;
}

TEST(CliOutputSets, AWriteFailureLeavesNoFileOfTheSet) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const fs::path dir = tempDir("cli-output-sets-disk-full");
  const std::vector<std::string> args = {"so", "--model", dataPath("ps/models/GC5.osim"), "--coordinates",
                                         dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot"), "--external-loads",
                                         dataPath("ps/grf/PS_ngait_og_ss1_External_Forces.xml"), "--start", "0.3", "--end", "0.45",
                                         "--out", (dir / "so").string()};
  // 16 KiB: the status file fits, the activation and force files do not.
  const RunResult r = runWithFileSizeLimit(dir, 16, args);
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("myoknee so: error: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("write failed"), std::string::npos) << r.output;
  EXPECT_TRUE(contents(dir).empty()) << "a file of the set was left behind";
  EXPECT_TRUE(fs::is_empty(dir)) << "a staging folder was left behind";
  // Without the limit the same run writes all three.
  const RunResult ok = runCliVector(dir, args);
  EXPECT_LE(ok.exitCode, 1) << ok.output;
  EXPECT_EQ(contents(dir).size(), 3u);
}

TEST(CliOutputSets, AStaleStagingFolderOfADeadRunIsRemovedNotCommitted) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const fs::path dir = tempDir("cli-output-sets-stale");
  const pid_t p = ::fork();
  if (p == 0) ::_exit(0);
  int status = 0;
  ::waitpid(p, &status, 0);
  const fs::path staging = dir / "jcf" / (".myoknee-tmp-" + std::to_string(p));
  fs::create_directories(staging);
  myoknee::test::writeText(staging / "knee_contact_forces.sto", "half a file");
  myoknee::test::writeText(dir / "jcf" / ("knee_contact_forces.sto.tmp-" + std::to_string(p)), "half a file");
  const RunResult r =
      runCliVector(dir, {"jcf", "--model", dataPath("ps/models/GC5.osim"), "--coordinates", dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot"),
                         "--forces", dataPath("ps/reference-opensim/PS_ngait_og_ss1_StaticOptimization_force.sto"), "--external-loads",
                         dataPath("ps/grf/PS_ngait_og_ss1_External_Forces.xml"), "--body-weight-from-model", "--out", (dir / "jcf").string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir / "jcf")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"JointReaction_ReactionLoads.sto", "knee_contact_forces.sto"}));
  EXPECT_NE(readText(dir / "jcf" / "knee_contact_forces.sto"), "half a file");
}

/// Every subcommand, run twice into two folders: the files must be equal byte for byte.
TEST(CliOutputSets, TwoRunsOfEverySubcommandGiveIdenticalFiles) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const std::string gc5 = dataPath("ps/models/GC5.osim"), psq = dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot"),
                    psLoads = dataPath("ps/grf/PS_ngait_og_ss1_External_Forces.xml"), p1 = dataPath("dm-bouncy/model/P1_lenhart2015.osim"),
                    dmq = dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot"), emg = dataPath("dm-bouncy/trial/DM_bouncy1_1_emg.sto"),
                    map = dataPath("dm-bouncy/trial/emg_to_muscle_map.csv");
  // {subcommand arguments with OUT where the output goes}; OUT is a folder or a prefix in it.
  const std::vector<std::vector<std::string>> runs = {
      {"inspect", gc5, "--json", "OUT/inspect.json"},
      {"ik", "--model", gc5, "--markers", dataPath("ps/trc/PS_ngait_og_ss1.trc"), "--start", "0.3", "--end", "0.35", "--out", "OUT/ik.mot"},
      {"id", "--model", gc5, "--coordinates", psq, "--external-loads", psLoads, "--out", "OUT/id.sto"},
      {"so", "--model", gc5, "--coordinates", psq, "--external-loads", psLoads, "--start", "0.3", "--end", "0.4", "--out", "OUT/so"},
      {"jcf", "--model", gc5, "--coordinates", psq, "--forces", dataPath("ps/reference-opensim/PS_ngait_og_ss1_StaticOptimization_force.sto"),
       "--external-loads", psLoads, "--body-weight-from-model", "--out", "OUT/jcf"},
      {"muscles", "--model", gc5, "--coordinates", psq, "--out", "OUT/muscles"},
      {"emg", "--emg", emg, "--map", map, "--envelope", "--out", "OUT/emg.sto"},
      {"c3d-export", dataPath("ps/c3d/PS_ngait_og_ss1.c3d"), "--out", "OUT/c3d"},
      {"score", "--estimate", psq, "--reference", psq, "--columns", "knee_angle_l", "--out", "OUT/score.csv"},
      {"contact", "--model", p1, "--coordinates", dmq, "--out", "OUT/contact", "--vtp"},
      {"emg-assisted", "--model", p1, "--coordinates", dmq, "--emg", emg, "--map", map, "--start", "0.3", "--end", "0.33", "--out",
       "OUT/ea"},
      {"passive-flexion", "--model", dataPath("dm/DM.osim"), "--start", "20", "--end", "25", "--step", "5", "--out", "OUT/pf"},
      {"graft-knee", "--template", dataPath("dm/DM.osim"), "--into", dataPath("dm/DM.osim"), "--side", "right", "--femoral-component",
       dataPath("dm/Geometry/Femoral Component contact.stl"), "--femoral-pose", "0.0080013199999999993", "-0.41800500000000002",
       "-0.0039984", "-3.1241397700000002", "-9.8833538399999995e-06", "-3.0595644200000001", "--tibial-insert",
       dataPath("dm/Geometry/Tibial Insert contact.stl"), "--tibial-pose", "0.010000999999999999", "-0.040007399999999999",
       "0.0039994799999999997", "-3.0893624900000001", "0.0036259999999999999", "-3.0718722299999999", "--out", "OUT/dm_graft.osim"},
      {"couple-knee", "--model", dataPath("jam-walking/model/lenhart2015.osim"), "--functions",
       dataPath("jam-walking/reference/results/comak-inverse-kinematics/secondary_coordinate_constraint_functions.xml"), "--out",
       "OUT/lenhart2015_1dof.osim"},
      {"comak", "--settings", dataPath("dm-bouncy/reference-comak/inputs/comak_settings.xml"), "--model", p1, "--coordinates", dmq,
       "--external-loads", dataPath("dm-bouncy/trial/DM_bouncy1_1_grf_Setup.xml"), "--reserves",
       dataPath("dm-bouncy/model/lenhart2015_reserve_actuators.xml"), "--end", "0.05", "--out", "OUT/comak"},
      {"demo", "--out", "OUT/demo"},
  };
  const fs::path dir = tempDir("cli-output-sets-determinism");
  for (const auto& run : runs) {
    std::map<std::string, std::string> first;
    for (int k = 0; k < 2; ++k) {
      const fs::path out = dir / (run[0] + "-" + std::to_string(k));
      fs::create_directories(out);
      std::vector<std::string> args;
      for (const auto& a : run) args.push_back(a.rfind("OUT", 0) == 0 ? out.string() + a.substr(3) : a);
      const RunResult r = runCliVector(dir, args);
      ASSERT_LE(r.exitCode, 1) << run[0] << ":\n" << r.output;
      std::map<std::string, std::string> files = contents(out);
      ASSERT_FALSE(files.empty()) << run[0];
      if (k == 0) {
        first = files;
        continue;
      }
      ASSERT_EQ(files.size(), first.size()) << run[0];
      for (const auto& [name, bytes] : files) {
        std::string expected = first[name];
        // The outputs name their own folder (e.g. a comment with the --out path): the two runs'
        // folders differ by design, nothing else may.
        const std::string a = (dir / (run[0] + "-0")).string(), b = (dir / (run[0] + "-1")).string();
        for (size_t at = expected.find(a); at != std::string::npos; at = expected.find(a, at + b.size())) expected.replace(at, a.size(), b);
        EXPECT_TRUE(bytes == expected) << run[0] << ": " << name << " differs between two runs";
      }
    }
  }
}

}  // namespace
