// The one rule for names that become file or folder names (io/path_names.h): what it refuses, each
// with its reason, what it lets through, and the case-folded key of names that share a folder.
#include "myoknee/io/path_names.h"

#include "myoknee/error.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

using myoknee::io::folderKey;
using myoknee::io::pathNameMessage;
using myoknee::io::pathNameProblem;

TEST(PathNames, RefusesEveryWayOutOfTheFolder) {
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"", "empty"},
      {".", "'.' or '..'"},
      {"..", "'.' or '..'"},
      {"../x", "path separator"},
      {"a/b", "path separator"},
      {"/etc", "path separator"},
      {"..\\x", "path separator"},
      {"C:x", "':'"},
      {std::string("a\nb"), "control character"},
      {std::string("a\tb"), "control character"},
      {std::string("a\0b", 3), "control character"},
      {std::string("a\x7f"), "control character"},
      {"a*b", "not allowed in names on Windows"},
      {"a?", "not allowed in names on Windows"},
      {" a", "space"},
      {"a ", "space"},
      {".hidden", "starts with '.'"},
      {".myoknee-tmp-12", "starts with '.'"},
      {"so.tmp-123", "'.tmp-'"},
      {std::string(201, 'a'), "longer than 200 bytes"},
  };
  for (const auto& [name, why] : refused) {
    const std::string p = pathNameProblem(name);
    EXPECT_NE(p.find(why), std::string::npos) << "'" << name << "': " << p;
  }
}

TEST(PathNames, LetsOrdinaryNamesThrough) {
  for (const char* name : {"so_1dof", "emg_assisted_12dof", "P1_lenhart2015", "Rajagopal_no_arms-scaled_x0.6_kneeFiso", "trial 1",
                           "ss1", "x.y", "Müller", "a..b", "v1.2"})
    EXPECT_EQ(pathNameProblem(name), "") << name;
  EXPECT_EQ(pathNameProblem(std::string(200, 'a')), "");
}

TEST(PathNames, MessageNamesWhatAndShowsControlBytes) {
  EXPECT_EQ(pathNameMessage("ok", "variant name"), "");
  EXPECT_EQ(pathNameMessage("a\tb", "trial name"),
            "trial name 'a\\x09b' cannot be a file or folder name: it holds a control character (a line end, tab or other byte below 0x20)");
  myoknee::test::expectInputError([] { myoknee::io::requirePathName("../../x", "--prefix"); },
                                  {"--prefix '../../x' cannot be a file or folder name", "path separator"});
  myoknee::test::expectInputError([] { myoknee::io::requirePathName("..", "model name", "m.osim", "Model"); },
                                  {"m.osim: Model: model name '..' cannot be a file or folder name"});
}

TEST(PathNames, FolderKeyFoldsAsciiCase) {
  EXPECT_EQ(folderKey("Bouncy1"), folderKey("bouncy1"));
  EXPECT_NE(folderKey("bouncy1"), folderKey("bouncy2"));
  EXPECT_EQ(folderKey("SO_1DOF"), "so_1dof");
}
