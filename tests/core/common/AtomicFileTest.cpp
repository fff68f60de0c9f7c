#include <gtest/gtest.h>

#include "ExpectError.h"
#include "TempDir.h"
#include "common/AtomicFile.h"
#include "common/Error.h"

using namespace weft;

TEST(AtomicFile, ReplacesTheTargetAndLeavesNoTemporary) {
  test::TempDir dir;
  writeTextAtomically(dir / "a.txt", "old");
  writeTextAtomically(dir / "a.txt", "new");
  EXPECT_EQ(readTextFile(dir / "a.txt"), "new");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
}

TEST(AtomicFile, AFailedWriteKeepsThePreviousVersion) {
  test::TempDir dir;
  writeTextAtomically(dir / "a.txt", "old");
  EXPECT_THROW(writeAtomically(dir / "a.txt",
                               [](const std::filesystem::path& tmp) {
                                 writeTextAtomically(tmp, "half");
                                 throw Error("disk full");
                               }),
               Error);
  EXPECT_EQ(readTextFile(dir / "a.txt"), "old");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
}

TEST(AtomicFile, ReadingAMissingFileNamesIt) {
  test::expectError([] { readTextFile("/nonexistent/weft.txt"); }, "/nonexistent/weft.txt");
}

// A folder replaced whole: the new version takes the old one's place on commit, and without a
// commit nothing changes; a staging folder left by a killed process goes with the next job there.
TEST(AtomicFile, AStagedFolderReplacesTheOldOneWholeOrNotAtAll) {
  namespace fs = std::filesystem;
  test::TempDir dir;
  writeTextAtomically(dir / "uv/a.txt", "old a");
  writeTextAtomically(dir / "uv/b.txt", "old b");
  {
    StagedFolder unfinished(dir / "uv");
    writeTextAtomically(unfinished.path() / "a.txt", "new a");
  }  // dropped without a commit: an error on the way
  EXPECT_EQ(readTextFile(dir / "uv/b.txt"), "old b");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), {}), 1);
  {
    StagedFolder next(dir / "uv");
    writeTextAtomically(next.path() / "a.txt", "new a");
    next.commit();
  }
  EXPECT_EQ(readTextFile(dir / "uv/a.txt"), "new a");
  EXPECT_FALSE(fs::exists(dir / "uv/b.txt"));  // the old version's files went with it
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), {}), 1);
  // A staging folder of a process that is gone (no process has number 999999999) is removed.
  fs::create_directories(dir / ".uv.tmp999999999-0");
  writeTextAtomically(dir / ".uv.tmp999999999-0/a.txt", "left by a kill");
  removeStaleTemporaries(dir.path());
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), {}), 1);
}
