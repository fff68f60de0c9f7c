#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/Parallel.h"

using namespace weft;

TEST(ParallelTest, EveryItemRunsOnceAndProgressComesInOrder) {
  std::vector<std::atomic<int>> runs(37);
  std::vector<int> reports;
  parallelFor(
      37, [&](int i) { ++runs[i]; }, [&](int done) { reports.push_back(done); });
  for (const auto& r : runs) EXPECT_EQ(r.load(), 1);
  ASSERT_FALSE(reports.empty());
  EXPECT_EQ(reports.back(), 37);
  for (size_t k = 1; k < reports.size(); ++k) EXPECT_GT(reports[k], reports[k - 1]);
}

TEST(ParallelTest, TheLowestFailingItemsErrorComesBack) {
  std::atomic<int> ran{0};
  try {
    parallelFor(4, [&](int i) {
      ++ran;
      if (i >= 1) throw std::runtime_error("item " + std::to_string(i));
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "item 1");
  }
  EXPECT_EQ(ran.load(), 4);  // the others of its few still ran: nothing is left half-done
}

TEST(ParallelTest, ACancelBetweenItemsStopsTheRest) {
  std::atomic<int> ran{0};
  struct Stop {};
  EXPECT_THROW(parallelFor(
                   1000, [&](int) { ++ran; }, [&](int) { throw Stop{}; }),
               Stop);
  EXPECT_LT(ran.load(), 1000);
}
