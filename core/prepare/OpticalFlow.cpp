#include "prepare/OpticalFlow.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/video/tracking.hpp>

namespace weft {

namespace {
cv::Mat grey8(const Image& colour) {
  cv::Mat m(colour.height, colour.width, CV_8U);
  for (int y = 0; y < colour.height; ++y)
    for (int x = 0; x < colour.width; ++x) {
      const float v =
          0.299f * colour.at(x, y, 0) + 0.587f * colour.at(x, y, 1) + 0.114f * colour.at(x, y, 2);
      m.at<uint8_t>(y, x) = static_cast<uint8_t>(std::clamp(v, 0.0f, 1.0f) * 255 + 0.5f);
    }
  return m;
}
}  // namespace

Image disFlow(const Image& from, const Image& to) {
  static thread_local cv::Ptr<cv::DISOpticalFlow> dis =
      cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_MEDIUM);
  cv::Mat flow;
  dis->calc(grey8(from), grey8(to), flow);
  Image out = Image::make(flow.cols, flow.rows, 2);
  std::memcpy(out.pixels.data(), flow.ptr<float>(), out.pixels.size() * sizeof(float));
  return out;
}

// Following the forward flow and then the backward flow must come back near the start.
Image flowConsistency(const Image& forward, const Image& backward, const Image& mask) {
  Image valid = Image::make(forward.width, forward.height, 1);
  for (int y = 0; y < forward.height; ++y)
    for (int x = 0; x < forward.width; ++x) {
      if (mask.at(x, y) < 0.5f) continue;
      const float fx = forward.at(x, y, 0), fy = forward.at(x, y, 1);
      const int tx = static_cast<int>(std::lround(x + fx)),
                ty = static_cast<int>(std::lround(y + fy));
      if (tx < 0 || ty < 0 || tx >= forward.width || ty >= forward.height) continue;
      const float bx = backward.at(tx, ty, 0), by = backward.at(tx, ty, 1);
      const float gap = (fx + bx) * (fx + bx) + (fy + by) * (fy + by);
      const float limit = 0.01f * (fx * fx + fy * fy + bx * bx + by * by) + 0.5f;
      valid.at(x, y) = gap <= limit ? 1.0f : 0.0f;
    }
  return valid;
}

}  // namespace weft
