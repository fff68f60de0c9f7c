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
