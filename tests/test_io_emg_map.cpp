// The EMG-channel → muscle map reader: the dm-bouncy map and bad files.
#include "myoknee/error.h"
#include "myoknee/io/emg_map.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <fstream>

using myoknee::InputError;
using myoknee::io::readEmgMap;
using myoknee::test::dataPath;
using myoknee::test::tempDir;

namespace {

std::string writeFile(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  const auto p = (dir / name).string();
  std::ofstream(p) << text;
  return p;
}

std::string errorOf(const std::string& path) {
  try {
    readEmgMap(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(EmgMap, ReadsTheDmBouncyMap) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/emg_to_muscle_map.csv");
  const auto map = readEmgMap(dataPath("dm-bouncy/trial/emg_to_muscle_map.csv"));
  EXPECT_EQ(map.entries.size(), 23u);
  EXPECT_EQ(map.channels().size(), 15u);
  EXPECT_EQ(map.entries[1].channel, "bifem");
  EXPECT_EQ(map.entries[1].muscle, "bfsh_r");
  EXPECT_EQ(map.entries[1].line, 3);
}

TEST(EmgMap, ToleratesSpacesCommentsAndCrLf) {
  const auto dir = tempDir("emg-map-ok");
  const auto map = readEmgMap(writeFile(dir, "m.csv", "# map\r\nemg_channel, muscle\r\n\r\n gmax , glmax1_r\r\ngmax,glmax2_r\r\n"));
  ASSERT_EQ(map.entries.size(), 2u);
  EXPECT_EQ(map.entries[0].channel, "gmax");
  EXPECT_EQ(map.entries[0].muscle, "glmax1_r");
  EXPECT_EQ(map.channels(), std::vector<std::string>{"gmax"});
}

// A CSV saved by Excel starts with a UTF-8 byte-order mark: accepted (issue 29: "expected the
// header 'emg_channel,muscle'" where the shown header looked identical); a header that differs
// shows its invisible bytes.
TEST(EmgMap, AByteOrderMarkIsAcceptedAndAWrongHeaderIsShownAsItIs) {
  const auto dir = tempDir("emg-map-bom");
  const auto map = readEmgMap(writeFile(dir, "bom.csv", "\xEF\xBB\xBF" "emg_channel,muscle\ngmax,glmax1_r\n"));
  ASSERT_EQ(map.entries.size(), 1u);
  EXPECT_EQ(map.entries[0].line, 2);
  const std::string e = errorOf(writeFile(dir, "nbsp.csv", "emg_channel,\xC2\xA0muscle\ngmax,glmax1_r\n"));
  EXPECT_NE(e.find("line 1: expected the header 'emg_channel,muscle' or 'emg_channel,muscle,weight', found 'emg_channel,\\xc2\\xa0muscle'"),
            std::string::npos) << e;
}

TEST(EmgMap, BadFilesNameTheLine) {
  const auto dir = tempDir("emg-map-bad");
  EXPECT_NE(errorOf(writeFile(dir, "h.csv", "channel,muscle\na,b\n")).find("h.csv: line 1"), std::string::npos);
  EXPECT_NE(errorOf(writeFile(dir, "f.csv", "emg_channel,muscle\na,b,c\n")).find("f.csv: line 2"), std::string::npos);
  EXPECT_NE(errorOf(writeFile(dir, "e.csv", "emg_channel,muscle\na,\n")).find("e.csv: line 2"), std::string::npos);
  const std::string dup = errorOf(writeFile(dir, "d.csv", "emg_channel,muscle\na,m\nb,m\n"));
  EXPECT_NE(dup.find("d.csv: line 3"), std::string::npos) << dup;
  EXPECT_NE(dup.find("line 2"), std::string::npos) << dup;
  EXPECT_NE(errorOf(writeFile(dir, "n.csv", "emg_channel,muscle\n")).find("no channel"), std::string::npos);
  EXPECT_THROW(readEmgMap((dir / "absent.csv").string()), InputError);
}

// Issue 15.3: a muscle may take several channels, weighted (CEINMS's excitation generator):
// vasint = 0.5 vaslat + 0.5 vasmed; a channel still drives several muscles.
TEST(EmgMap, WeightedChannelsSumIntoOneMuscle) {
  const auto dir = tempDir("emg-map-weighted");
  const auto map = readEmgMap(writeFile(dir, "w.csv",
                                        "emg_channel,muscle,weight\nvaslat,vaslat_r,1\nvasmed,vasmed_r,1\n"
                                        "vaslat,vasint_r,0.5\nvasmed,vasint_r,0.5\n"));
  ASSERT_EQ(map.entries.size(), 4u);
  EXPECT_EQ(map.muscles(), (std::vector<std::string>{"vaslat_r", "vasmed_r", "vasint_r"}));
  EXPECT_EQ(map.entries[2].weight, 0.5);
  myoknee::io::Table ch;
  ch.time = {0, 1};
  ch.labels = {"vasmed", "vaslat"};
  ch.data.resize(2, 2);
  ch.data << 0.2, 0.6, 0.4, 0.8;
  const auto ex = myoknee::io::excitationsPerMuscle(map, ch);
  ASSERT_EQ(ex.labels, map.muscles());
  EXPECT_DOUBLE_EQ(ex.data(0, 2), 0.5 * 0.6 + 0.5 * 0.2);
  EXPECT_DOUBLE_EQ(ex.data(1, 2), 0.5 * 0.8 + 0.5 * 0.4);
  EXPECT_DOUBLE_EQ(ex.data(1, 0), 0.8);
  // Bad weights and a channel mapped twice to one muscle name their line.
  EXPECT_NE(errorOf(writeFile(dir, "z.csv", "emg_channel,muscle,weight\na,m,0\n")).find("z.csv: line 2"), std::string::npos);
  EXPECT_NE(errorOf(writeFile(dir, "x.csv", "emg_channel,muscle,weight\na,m,x\n")).find("weight > 0"), std::string::npos);
  EXPECT_NE(errorOf(writeFile(dir, "t.csv", "emg_channel,muscle,weight\na,m,1\na,m,1\n")).find("t.csv: line 3"), std::string::npos);
  EXPECT_NE(errorOf(writeFile(dir, "u.csv", "emg_channel,muscle\na,m\nb,m\n")).find("a weight column"), std::string::npos);
}
