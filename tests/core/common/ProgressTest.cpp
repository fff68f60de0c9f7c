#include <gtest/gtest.h>

#include "common/Progress.h"

using namespace weft;

TEST(Progress, ASinkThatSaysStopCancels) {
  EXPECT_NO_THROW(reportProgress(nullptr, 0.5, "no sink"));
  EXPECT_NO_THROW(reportProgress([](double, const std::string&) { return true; }, 0.5, "go"));
  EXPECT_THROW(reportProgress([](double, const std::string&) { return false; }, 0.5, "stop"),
               Cancelled);
}

TEST(Progress, EtaFormatting) {
  EXPECT_EQ(EtaClock::format(-1), "--");
  EXPECT_EQ(EtaClock::format(5.4), "5s");
  EXPECT_EQ(EtaClock::format(65), "1m 05s");
  EXPECT_EQ(EtaClock::format(3725), "1h 02m");
  EtaClock clock;
  EXPECT_LT(clock.remaining(0.0), 0.0);  // unknown until some work is done
  EXPECT_GE(clock.remaining(0.5), 0.0);
}

// A fit resumed at 60% prepares for 10 s (0-5%), jumps to 60% and then does 1% a second: the
// time left is 38 s at 62%, not the 8 s that the average since the start would say.
TEST(Progress, TheTimeLeftAfterAResumeFollowsTheWorkStillToDo) {
  EtaClock clock;
  for (int s = 1; s <= 10; ++s) clock.remainingAt(0.005 * s, s);
  EXPECT_LT(clock.remainingAt(0.60, 10.5), 0.0);  // not known yet from where it resumed
  EXPECT_NEAR(clock.remainingAt(0.62, 12.5), 38.0, 0.01);
  // Reports a tenth apart at an even pace are work done, not skipped.
  EtaClock even;
  for (int s = 1; s <= 4; ++s) even.remainingAt(0.2 * s, 10.0 * s);
  EXPECT_NEAR(even.remainingAt(0.9, 45), 5.0, 0.01);
}
