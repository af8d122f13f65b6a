// One writer per output folder (io/folder_lock.h): a second exclusive lock is refused naming the
// holder, the shards of one study share the folder, two runs of one shard do not; the lock goes
// with its holder. flock locks belong to an open file, so two locks in one process conflict as two
// processes do.
#include "myoknee/io/folder_lock.h"

#include "myoknee/error.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>
#include <unistd.h>

using myoknee::io::FolderLock;

TEST(FolderLock, ASecondWriterIsRefusedUntilTheFirstEnds) {
  const auto dir = myoknee::test::tempDir("folder-lock") / "out";
  {
    const FolderLock first(dir.string());
    EXPECT_TRUE(std::filesystem::is_directory(dir));
    myoknee::test::expectInputError([&] { FolderLock second(dir.string()); },
                                    {dir.string() + ": another myoknee run (process " + std::to_string(::getpid()) + ")",
                                     "is writing this output folder", "choose another --out"});
    myoknee::test::expectInputError([&] { FolderLock shard(dir.string(), true, "shard-0-of-2"); }, {"is writing this output folder"});
  }
  const FolderLock again(dir.string());  // released with its holder
}

TEST(FolderLock, ShardsShareTheFolderButNotAShard) {
  const auto dir = myoknee::test::tempDir("folder-lock-shards") / "out";
  const FolderLock a(dir.string(), true, "shard-0-of-2");
  const FolderLock b(dir.string(), true, "shard-1-of-2");
  myoknee::test::expectInputError([&] { FolderLock c(dir.string(), true, "shard-1-of-2"); }, {"is writing this output folder"});
  myoknee::test::expectInputError([&] { FolderLock whole(dir.string()); }, {"is writing this output folder"});
}
