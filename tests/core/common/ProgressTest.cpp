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
