#pragma once

#include <opencv2/core.hpp>

namespace weft {

//! OpenCV's Telea inpainting of a one-channel float image where `holes` is non-zero, by way of a
//! 16-bit copy spanning the known values' range. OpenCV before 4.10 (Debian 12 has 4.6) adds its
//! integer rounding offset of 0.5 to float results, and the error grows into the hole (a constant
//! 0.9 came back as 1.4 to 2.7; opencv/opencv#25404); at 16 bits the offset is half a step.
//! Known pixels keep their exact values.
void inpaintTelea(const cv::Mat& image, const cv::Mat& holes, cv::Mat& out, double radius);

}  // namespace weft
