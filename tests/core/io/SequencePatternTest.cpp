#include <gtest/gtest.h>

#include "io/SequencePattern.h"

using namespace weft;

TEST(SequencePattern, HashesAndPrintfFields) {
  auto hashes = SequencePattern::parse("out/shot.####.exr");
  ASSERT_TRUE(hashes);
  EXPECT_EQ(hashes->path(1001), "out/shot.1001.exr");
  EXPECT_EQ(hashes->path(7), "out/shot.0007.exr");
  EXPECT_EQ(hashes->path(123456), "out/shot.123456.exr");
  auto printf = SequencePattern::parse("f_%06d.png");
  ASSERT_TRUE(printf);
  EXPECT_EQ(printf->path(12), "f_000012.png");
  EXPECT_EQ(printf->padding(), 6);
}

TEST(SequencePattern, OnlyTheFileNameHoldsTheNumber) {
  auto pattern = SequencePattern::parse("renders/v#1/frame.##.png");
  ASSERT_TRUE(pattern);
  EXPECT_EQ(pattern->path(5), "renders/v#1/frame.05.png");
  EXPECT_FALSE(SequencePattern::parse("renders/v##/frame.png"));
  EXPECT_FALSE(SequencePattern::parse("out.mp4"));
}
