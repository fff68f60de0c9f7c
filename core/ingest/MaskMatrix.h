#pragma once

// Masks as OpenCV matrices, for the mask code of core/ingest (it brings in OpenCV, so it stays out
// of the headers the UI includes).

#include <opencv2/core.hpp>

#include "io/Image.h"

namespace weft {

//! 255 where the mask (its first channel) is garment (>= 0.5), else 0: CV_8U.
cv::Mat maskMatrix(const Image& mask);
//! A one-channel mask, stored as 8 bits, from a CV_8U matrix (255 is 1).
Image maskImage(const cv::Mat& matrix);
//! Each pixel's distance in pixels to the edge of `inside` (CV_8U, non-zero inside): positive
//! inside, negative outside.
cv::Mat signedEdgeDistance(const cv::Mat& inside);

}  // namespace weft
