// CEINMS file readers: data tables, subject XML, excitation generator; bad input.
#include "myoknee/io/ceinms.h"

#include <gtest/gtest.h>

#include <fstream>

#include "myoknee/error.h"
#include "cli_runner.h"
#include "shared_data.h"

using namespace myoknee;

namespace {
std::string write(const std::string& name, const std::string& text) {
  const auto path = (test::tempDir("io-ceinms-" + name) / name).string();
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST(IoCeinms, ReadsTableWithHeader) {
  const auto t = io::readCeinmsTable(write("a.txt", "datacolumns 3\ndatarows 2\ntime\tm1\tm2\n0\t1\t2\n0.5\t3\t4\n"));
  ASSERT_EQ(t.time.size(), 2u);
  ASSERT_EQ(t.labels.size(), 2u);
  EXPECT_EQ(t.labels[1], "m2");
  EXPECT_DOUBLE_EQ(t.data(1, 0), 3);
  EXPECT_EQ(t.column("m1"), 0);
  EXPECT_EQ(t.column("x"), -1);
}

TEST(IoCeinms, BadTablesAreClearErrors) {
  EXPECT_THROW(io::readCeinmsTable(write("b.txt", "datacolumns 3\ndatarows 1\ntime\tm1\tm2\n0\t1\n")), InputError);
  EXPECT_THROW(io::readCeinmsTable(write("c.txt", "datacolumns 2\ndatarows 1\ntime\tm1\n0\tnan\n")), InputError);
  EXPECT_THROW(io::readCeinmsTable(write("d.txt", "datacolumns 2\ndatarows 3\ntime\tm1\n0\t1\n")), InputError);
  EXPECT_THROW(io::readCeinmsTable(write("e.txt", "1 2 3\n")), InputError);
}

TEST(IoCeinms, ReadsTheSharedSubjectAndGenerator) {
  MYOKNEE_REQUIRE_DATA("ceinms/TestData/unix/uncalibratedSubject.xml");
  const auto s = io::readCeinmsSubject(test::dataPath("ceinms/TestData/unix/uncalibratedSubject.xml"), true);
  ASSERT_EQ(s.mtus.size(), 34u);
  EXPECT_EQ(s.curves.size(), 4u);
  EXPECT_EQ(s.dofs.size(), 4u);
  EXPECT_EQ(s.mtus[1].name, "addlong_r");
  EXPECT_NEAR(s.mtus[1].pennationAngle, 6 * 3.14159265358979323846 / 180, 1e-15);
  const auto g = io::readCeinmsExcitationMap(test::dataPath("ceinms/TestCfg/emgGenerator/emgGenerator-16To34.xml"));
  EXPECT_EQ(g.inputs.size(), 16u);
  ASSERT_EQ(g.outputs.size(), 34u);
  std::size_t empty = 0;
  for (const auto& t : g.terms) empty += t.empty();
  EXPECT_EQ(empty, 2u);  // illiacus_r, psoas_r
  const auto lmt = io::readCeinmsTable(test::dataPath("ceinms/TestData/unix/_Running1_/lmt.txt"));
  EXPECT_EQ(lmt.time.size(), 78u);
  EXPECT_EQ(lmt.labels.size(), 34u);
}

namespace {
std::string referenceSubject() { return test::readText(test::dataPath("ceinms/reference-calibration/uncalibratedSubject.xml")); }
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}
}  // namespace

// Parameters outside their physical ranges are refused when read (issue 29: a negative tendon slack
// length was calibrated and written back).
TEST(IoCeinms, SubjectParametersOutsideTheirPhysicalRangesAreRefused) {
  MYOKNEE_REQUIRE_DATA("ceinms/reference-calibration/uncalibratedSubject.xml");
  const std::string s = referenceSubject();
  const std::string lts = s.substr(s.find("<tendonSlackLength>"), s.find("</tendonSlackLength>") - s.find("<tendonSlackLength>"));
  const std::string c1 = s.substr(s.find("<c1>"), s.find("</c1>") - s.find("<c1>"));
  const std::string l0 = s.substr(s.find("<optimalFibreLength>"), s.find("</optimalFibreLength>") - s.find("<optimalFibreLength>"));
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {replaced(s, lts, "<tendonSlackLength>-0.25"), {"<tendonSlackLength>", "-0.25: expected a length > 0 m"}},
      {replaced(s, c1, "<c1>1.5"), {"<c1>", "1.5: expected -1 < c1 < 1"}},
      {replaced(s, l0, "<optimalFibreLength>0"), {"<optimalFibreLength>", "expected a length > 0 m"}},
  };
  for (const auto& [text, pieces] : cases) {
    const auto path = write("subject.xml", text);
    std::vector<std::string> all = pieces;
    all.push_back("subject.xml");
    test::expectInputError([&] { io::readCeinmsSubject(path); }, all);
  }
}

// Nesting past any real file's is refused when read (issue 29: a subject 10,000 deep, copied into
// the calibrated subject with its growing indentation, wrote 51 GB in 120 s).
TEST(IoCeinms, DeepNestingIsRefusedWhenRead) {
  std::string deep = "<subject>";
  for (int i = 0; i < 5000; ++i) deep += "<a>";
  for (int i = 0; i < 5000; ++i) deep += "</a>";
  deep += "</subject>\n";
  const auto path = write("deep.xml", deep);
  test::expectInputError([&] { io::readCeinmsSubject(path); }, {"deep.xml: line 1: elements nested more than 100 deep"});
}
