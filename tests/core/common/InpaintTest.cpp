#include <gtest/gtest.h>

#include "common/Inpaint.h"

using namespace weft;

// The workaround for OpenCV 4.6's float Telea (opencv/opencv#25404): a smooth field is continued.
TEST(Inpaint, FillsAFloatFieldWithoutOpenCVsRoundingOffset) {
  cv::Mat field(60, 60, CV_32F), holes(60, 60, CV_8U, cv::Scalar(0));
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 60; ++x) field.at<float>(y, x) = 0.9f + 0.01f * x;
  holes(cv::Rect(25, 25, 8, 8)).setTo(255);
  cv::Mat damaged = field.clone(), out;
  damaged.setTo(0, holes);
  inpaintTelea(damaged, holes, out, 3);
  for (int y = 25; y < 33; ++y)
    for (int x = 25; x < 33; ++x)
      EXPECT_NEAR(out.at<float>(y, x), field.at<float>(y, x), 0.03f) << x << "," << y;
  EXPECT_EQ(out.at<float>(5, 5), field.at<float>(5, 5));
}
