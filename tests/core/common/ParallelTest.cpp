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

TEST(ParallelTest, CountsBeforeRowsAreTheRunningTotals) {
  const std::vector<size_t> before = countsBeforeRows(1000, [](int y) { return size_t(y % 7); });
  ASSERT_EQ(before.size(), 1001u);
  size_t total = 0;
  for (int y = 0; y < 1000; ++y) {
    EXPECT_EQ(before[y], total) << y;
    total += y % 7;
  }
  EXPECT_EQ(before[1000], total);
  EXPECT_EQ(countsBeforeRows(0, [](int) { return size_t(1); }), std::vector<size_t>{0});
}
