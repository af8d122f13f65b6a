// io::OutputSet: all-or-nothing output sets, stale temporaries, the commit journal, checks before computing.
#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/output_set.h"
#include "myoknee/io/table.h"
#include "shared_data.h"
#include "cli_runner.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <limits>
#include <set>

namespace fs = std::filesystem;
using myoknee::InputError;
using myoknee::io::OutputSet;
using myoknee::test::expectInputError;
using myoknee::test::readText;
using myoknee::test::tempDir;
using myoknee::test::writeText;

namespace {

std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) out.insert(fs::relative(e.path(), dir).string());
  return out;
}

/// The pid of a process that has exited (fork, exit, reap), for "temporaries of a dead process".
pid_t deadPid() {
  const pid_t p = ::fork();
  if (p == 0) ::_exit(0);
  int status = 0;
  ::waitpid(p, &status, 0);
  return p;
}

TEST(OutputSet, CommitsEveryFileTogetherWithTheirFinalNames) {
  const fs::path dir = tempDir("output_set_commit");
  OutputSet out(false);
  out.folder((dir / "new" / "deeper").string());
  const std::string a = (dir / "new" / "deeper" / "a.sto").string(), b = (dir / "b.txt").string();
  out.add(a);
  out.add(b);
  EXPECT_FALSE(fs::exists(dir / "new")) << "nothing is created before staging";
  const std::string sa = out.stage(a);
  EXPECT_EQ(fs::path(sa).filename(), "a.sto") << "the staged file keeps its name (writers record it)";
  EXPECT_NE(sa, a);
  std::ofstream(sa) << "A";
  std::ofstream(out.stage(b)) << "B";
  EXPECT_FALSE(fs::exists(a));
  EXPECT_FALSE(fs::exists(b));
  out.commit();
  EXPECT_EQ(readText(a), "A");
  EXPECT_EQ(readText(b), "B");
  EXPECT_EQ(listing(dir), (std::set<std::string>{"b.txt", "new", "new/deeper", "new/deeper/a.sto"}));
}

TEST(OutputSet, AFailureBeforeCommitLeavesNothingNotEvenTheFolders) {
  const fs::path dir = tempDir("output_set_failure");
  {
    OutputSet out(false);
    out.folder((dir / "made").string());
    const std::string a = (dir / "made" / "a.sto").string(), b = (dir / "made" / "b.sto").string();
    out.add(a);
    out.add(b);
    std::ofstream(out.stage(a)) << "A";
    // b is never written: the run failed in between; commit refuses an incomplete set
    expectInputError([&] { out.commit(); }, {b, "was not written"});
  }
  EXPECT_TRUE(listing(dir).empty());
}

// Without --overwrite nothing is replaced at the commit either: a file another run wrote while this
// one computed (issue 29: a second run into one folder replaced the first's outputs) stops the
// commit, and this run's files are not renamed over it.
TEST(OutputSet, CommitReplacesNoFileWrittenMeanwhile) {
  const fs::path dir = tempDir("output_set_meanwhile");
  OutputSet out(false);
  out.add((dir / "a.sto").string());
  out.add((dir / "b.sto").string());
  std::ofstream(out.stage((dir / "a.sto").string())) << "mine a";
  std::ofstream(out.stage((dir / "b.sto").string())) << "mine b";
  writeText(dir / "b.sto", "the other run's");  // written after the checks of add()
  expectInputError([&] { out.commit(); }, {(dir / "b.sto").string() + ": was written by another run while this one computed"});
  EXPECT_EQ(readText(dir / "b.sto"), "the other run's");
  EXPECT_FALSE(fs::exists(dir / "a.sto"));
}

// Messages about a file being written name its final path, never the hidden temporary.
TEST(OutputSet, FinalNamesOfTemporaries) {
  using myoknee::io::finalName;
  EXPECT_EQ(finalName("/o/jcf/.myoknee-tmp-32721/knee_contact_forces.sto"), "/o/jcf/knee_contact_forces.sto");
  EXPECT_EQ(finalName("/o/s/dm/t/so.tmp-77/scores.csv"), "/o/s/dm/t/so/scores.csv");
  EXPECT_EQ(finalName("/o/runs.csv.tmp-12"), "/o/runs.csv");
  EXPECT_EQ(finalName("/o/a.tmp-x/b.sto"), "/o/a.tmp-x/b.sto");
  EXPECT_EQ(finalName("/o/plain.sto"), "/o/plain.sto");
  // writeSto's own message on a staged file.
  const fs::path dir = tempDir("output_set_final_names");
  OutputSet out(false);
  out.add((dir / "t.sto").string());
  myoknee::io::Table t;
  t.labels = {"x"};
  t.time = {0};
  t.data = Eigen::MatrixXd::Constant(1, 1, std::numeric_limits<double>::infinity());
  expectInputError([&] { myoknee::io::writeSto(t, out.stage((dir / "t.sto").string())); },
                   {(dir / "t.sto").string() + ": infinite value in row 1, column 'x'", "are the inputs' magnitudes right?"});
}

TEST(OutputSet, ChecksExistingFilesAndUnwritableFoldersBeforeComputing) {
  const fs::path dir = tempDir("output_set_checks");
  writeText(dir / "old.sto", "old");
  writeText(dir / "a-file", "x");
  OutputSet out(false);
  expectInputError([&] { out.add((dir / "old.sto").string()); }, {"old.sto", "output exists; pass --overwrite"});
  expectInputError([&] { out.add((dir / "missing" / "x.sto").string()); }, {"output folder", "does not exist"});
  expectInputError([&] { out.folder((dir / "a-file" / "sub").string()); }, {"is not a folder"});
  expectInputError([&] { out.folder((dir / "a-file").string()); }, {"the output folder is a file"});
  OutputSet replace(true);
  replace.add((dir / "old.sto").string());
  std::ofstream(replace.stage((dir / "old.sto").string())) << "new";
  replace.commit();
  EXPECT_EQ(readText(dir / "old.sto"), "new");
}

TEST(OutputSet, RemovesTheTemporariesOfDeadProcessesAndKeepsThoseOfLiveOnes) {
  const fs::path dir = tempDir("output_set_stale");
  const std::string dead = std::to_string(deadPid());
  writeText(dir / ("a.sto.tmp-" + dead), "partial");
  fs::create_directories(dir / (".myoknee-tmp-" + dead));
  writeText(dir / (".myoknee-tmp-" + dead) / "a.sto", "staged, never committed");
  const std::string live = std::to_string(::getppid());  // our parent runs
  writeText(dir / ("a.sto.tmp-" + live), "another run's");
  OutputSet out(false);
  out.add((dir / "a.sto").string());
  EXPECT_EQ(listing(dir), (std::set<std::string>{"a.sto.tmp-" + live}));
}

TEST(OutputSet, FinishesTheCommitOfAKilledRun) {
  const fs::path dir = tempDir("output_set_journal");
  const std::string dead = std::to_string(deadPid());
  const fs::path staging = dir / (".myoknee-tmp-" + dead);
  fs::create_directories(staging);
  // Killed after renaming a.sto: b.sto is still staged; the journal lists both.
  writeText(dir / "a.sto", "new A");
  writeText(staging / "b.sto", "new B");
  writeText(dir / "b.sto", "old B");
  writeText(dir / (".myoknee-commit-" + dead),
            (staging / "a.sto").string() + "\t" + (dir / "a.sto").string() + "\n" + (staging / "b.sto").string() + "\t" +
                (dir / "b.sto").string() + "\n");
  OutputSet out(true);
  out.add((dir / "b.sto").string());
  EXPECT_EQ(readText(dir / "a.sto"), "new A");
  EXPECT_EQ(readText(dir / "b.sto"), "new B") << "the killed run's set is made whole before this one starts";
  EXPECT_EQ(listing(dir), (std::set<std::string>{"a.sto", "b.sto"}));
}

}  // namespace
