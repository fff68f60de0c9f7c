#include "ingest/SnapCut.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "ingest/MaskMatrix.h"
#include "prepare/OpticalFlow.h"

namespace weft {

namespace {

// Distance of every pixel to the mask's edge (to the nearest pixel on the other side).
cv::Mat edgeDistance(const cv::Mat& inside) {
  return cv::abs(signedEdgeDistance(inside));
}

// One window: its centre in each frame, its colour model and how far its shape prior reaches.
struct Window {
  cv::Point2f from, to;
  std::array<float, kColourBins> garment{}, around{};  // smoothed colour histograms, normalised
  float shapeSigma = 0;
};

}  // namespace

Image snapCutMask(const Image& mask, const Image& from, const Image& to) {
  const int w = mask.width, h = mask.height;
  const cv::Mat inside = maskMatrix(mask);
  if (cv::countNonZero(inside) == 0) return Image::make(w, h, 1);
  // Windows scale with the garment: a 256 px garment gets 25 px windows, 8 px apart.
  const cv::Rect box = cv::boundingRect(inside);
  const int half =
      std::max(6, static_cast<int>(std::lround(std::max(box.width, box.height) / 20.0)));
  const float spacing = 2.0f * half / 3;

  // The shape prior: the garment's pixels moved forward along their own flow. Carrying the mask
  // backwards instead (each pixel of `to` taking the mask where its flow says it was) lets the
  // background the garment uncovers keep the garment's smooth flow, and the mask then drags it
  // along frame after frame.
  const Image forward = disFlow(from, to);
  cv::Mat carried(h, w, CV_8U, cv::Scalar(0));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!inside.at<uint8_t>(y, x)) continue;
      const int tx = static_cast<int>(std::lround(x + forward.at(x, y, 0))),
                ty = static_cast<int>(std::lround(y + forward.at(x, y, 1)));
      if (tx >= 0 && ty >= 0 && tx < w && ty < h) carried.at<uint8_t>(ty, tx) = 255;
    }
  // Where the cloth stretches, its pixels land apart: close the gaps (symmetrically, so that the
  // mask does not creep a little each frame).
  cv::morphologyEx(carried, carried, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
  const cv::Mat carriedDistance = edgeDistance(carried), fromDistance = edgeDistance(inside);

  // The whole frame's colour model. A window's model, learnt from a few hundred pixels, may call
  // wallpaper like the garment garment; where it grows the mask it must agree with the frame's
  // model, so that such a leak cannot start and then feed its own model frame after frame.
  std::vector<float> globalGarment(kColourBins, 0.1f), globalAround(kColourBins, 0.1f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (fromDistance.at<float>(y, x) >= 2)
        (inside.at<uint8_t>(y, x) ? globalGarment : globalAround)[colourBin(from, x, y)] += 1;
  {
    float g = 0, a = 0;
    for (int b = 0; b < kColourBins; ++b) g += globalGarment[b], a += globalAround[b];
    for (int b = 0; b < kColourBins; ++b) globalGarment[b] /= g, globalAround[b] /= a;
  }

  // Windows along the edge of `mask`, one every `spacing` px of each contour.
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(inside.clone(), contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  std::vector<Window> windows;
  for (const auto& contour : contours) {
    float run = spacing;
    for (size_t k = 0; k < contour.size(); ++k, run += 1) {
      if (run < spacing) continue;
      run = 0;
      Window win;
      win.from = contour[k];
      const float fx = forward.at(contour[k].x, contour[k].y, 0),
                  fy = forward.at(contour[k].x, contour[k].y, 1);
      win.to = {contour[k].x + fx, contour[k].y + fy};
      windows.push_back(win);
    }
  }

  // Each window's colour model from `from`, and how well it reproduces the mask it came from
  // (SnapCut's colour confidence f_c), which decides how far its shape prior reaches.
  for (Window& win : windows) {
    const int cx = static_cast<int>(win.from.x), cy = static_cast<int>(win.from.y);
    float garmentTotal = 0, aroundTotal = 0;
    for (int y = std::max(0, cy - half); y <= std::min(h - 1, cy + half); ++y)
      for (int x = std::max(0, cx - half); x <= std::min(w - 1, cx + half); ++x) {
        if (fromDistance.at<float>(y, x) < 2) continue;  // the edge itself is mixed
        const bool in = inside.at<uint8_t>(y, x) != 0;
        (in ? win.garment : win.around)[colourBin(from, x, y)] += 1;
        (in ? garmentTotal : aroundTotal) += 1;
      }
    for (int b = 0; b < kColourBins;
         ++b) {  // smoothed: an unseen colour is unknown, not impossible
      win.garment[b] = (win.garment[b] + 0.1f) / (garmentTotal + 0.1f * kColourBins);
      win.around[b] = (win.around[b] + 0.1f) / (aroundTotal + 0.1f * kColourBins);
    }
    // The edge band is left out here too: a mask a pixel off there is not a colour model's fault,
    // and counting it would shrink the colour's reach just where it should correct the mask.
    double error = 0, weight = 0;
    for (int y = std::max(0, cy - half); y <= std::min(h - 1, cy + half); ++y)
      for (int x = std::max(0, cx - half); x <= std::min(w - 1, cx + half); ++x) {
        const float d = fromDistance.at<float>(y, x);
        if (d < 2) continue;
        const int b = colourBin(from, x, y);
        const float pc = win.garment[b] / (win.garment[b] + win.around[b]);
        const double wgt = std::exp(-d * d / (half * half));
        error += wgt * std::abs((inside.at<uint8_t>(y, x) ? 1.0f : 0.0f) - pc);
        weight += wgt;
      }
    const double confidence = weight > 0 ? 1 - error / weight : 0;
    // SnapCut's rule: below a confidence of 0.85 the shape rules, above it colour takes over
    // more of the window.
    const double minSigma = 2, maxSigma = half, cutoff = 0.85;
    win.shapeSigma = static_cast<float>(
        confidence > cutoff
            ? minSigma + (maxSigma - minSigma) * std::pow((confidence - cutoff) / (1 - cutoff), 2)
            : minSigma);
  }

  // In `to`: each window's probability, blended by nearness to the windows' centres.
  cv::Mat probability(h, w, CV_32F, cv::Scalar(0)), weights(h, w, CV_32F, cv::Scalar(0));
  for (const Window& win : windows) {
    const int cx = static_cast<int>(std::lround(win.to.x)),
              cy = static_cast<int>(std::lround(win.to.y));
    for (int y = std::max(0, cy - half); y <= std::min(h - 1, cy + half); ++y)
      for (int x = std::max(0, cx - half); x <= std::min(w - 1, cx + half); ++x) {
        const int b = colourBin(to, x, y);
        float pc = win.garment[b] / (win.garment[b] + win.around[b]);
        const float pg = globalGarment[b] / (globalGarment[b] + globalAround[b]);
        if (!carried.at<uint8_t>(y, x)) pc = std::min(pc, pg);
        const float d = carriedDistance.at<float>(y, x);
        const float shape = 1 - std::exp(-d * d / (win.shapeSigma * win.shapeSigma));
        const float prior = carried.at<uint8_t>(y, x) ? 1.0f : 0.0f;
        const float p = shape * prior + (1 - shape) * pc;
        const float wgt = 1.0f / (std::hypot(x - win.to.x, y - win.to.y) + 0.1f);
        probability.at<float>(y, x) += wgt * p;
        weights.at<float>(y, x) += wgt;
      }
  }
  Image out = Image::make(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float wgt = weights.at<float>(y, x);
      const float p =
          wgt > 0 ? probability.at<float>(y, x) / wgt : (carried.at<uint8_t>(y, x) ? 1.0f : 0.0f);
      out.at(x, y) = p >= 0.5f ? 1.0f : 0.0f;
    }
  return out;
}

}  // namespace weft
