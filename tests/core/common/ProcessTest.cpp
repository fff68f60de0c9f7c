// runProgram: what a program said, how it ended and how much memory it took.
#include <gtest/gtest.h>

#include "common/Process.h"

using namespace weft;

TEST(Process, ItCollectsTheOutputAndTheExitStatus) {
  const std::vector<std::string> script{"sh", "-c", "echo said; echo complained >&2; exit 3"};
  const ProgramRun quiet = runProgram(script);
  EXPECT_TRUE(quiet.started);
  EXPECT_EQ(quiet.status, 3);
  EXPECT_EQ(quiet.output, "said\n");
  EXPECT_EQ(runProgram(script, true).output, "said\ncomplained\n");
  EXPECT_EQ(runProgram({"sh", "-c", "kill -9 $$"}).status, -1);
  EXPECT_FALSE(runProgram({"weft-no-such-program"}).started);
}

// The program's own peak, not the caller's (this test process holds LibTorch, over 100 MB): one
// that touches 300 MB reports it, one that touches nothing reports far less.
TEST(Process, ItReportsTheProgramsPeakMemory) {
  const ProgramRun big = runProgram({"python3", "-c",
                                     "import time; b = bytearray(300 * 1024 * 1024); "
                                     "b[::4096] = b'x' * len(b[::4096]); time.sleep(0.3)"});
  ASSERT_EQ(big.status, 0);
  EXPECT_GT(big.peakMemoryKiB, 300 * 1024);
  const ProgramRun small = runProgram({"python3", "-c", "import time; time.sleep(0.3)"});
  ASSERT_EQ(small.status, 0);
  EXPECT_GT(small.peakMemoryKiB, 0);
  EXPECT_LT(small.peakMemoryKiB, 50 * 1024);
}
