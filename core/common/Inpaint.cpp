#include "common/Inpaint.h"

#include <opencv2/photo.hpp>

namespace weft {

void inpaintTelea(const cv::Mat& image, const cv::Mat& holes, cv::Mat& out, double radius) {
  CV_Assert(image.type() == CV_32F && holes.type() == CV_8U && image.size() == holes.size());
  double low = 0, high = 0;
  cv::minMaxLoc(image, &low, &high, nullptr, nullptr, holes == 0);
  const double scale = high > low ? 65535.0 / (high - low) : 1.0;
  cv::Mat fixed, filled;
  image.convertTo(fixed, CV_16U, scale, -low * scale);
  cv::inpaint(fixed, holes, filled, radius, cv::INPAINT_TELEA);
  filled.convertTo(out, CV_32F, 1.0 / scale, low);
  image.copyTo(out, holes == 0);  // known values exactly as they were
}

}  // namespace weft
