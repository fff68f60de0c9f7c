#include "retexture/Retexture.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "common/Error.h"
#include "retexture/FabricTexture.h"

namespace weft {

Image insideDistance(const Image& mask, const UvMap& uv) {
  const int w = mask.width, h = mask.height;
  if (!uv.sameSize(mask)) throw Error("the UV map and mask of a frame differ in size");
  cv::Mat inside(h, w, CV_8U), distance;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      inside.at<uint8_t>(y, x) = mask.at(x, y) >= 0.5f && uv.at(x, y, 3) > 0.5f ? 255 : 0;
  cv::distanceTransform(inside, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  Image out = Image::make(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      out.at(x, y) = inside.at<uint8_t>(y, x) ? distance.at<float>(y, x) : 0.0f;
  return out;
}

namespace {
// For each pixel, the index of the nearest pixel of `set` (row-major), from OpenCV's labelled
// distance transform (labels number the zero pixels in scan order); -1 where `set` is empty.
std::vector<int> nearestOf(const cv::Mat& set) {
  cv::Mat notSet = set == 0, distance, labels;
  cv::distanceTransform(notSet, distance, labels, cv::DIST_L2, cv::DIST_MASK_5,
                        cv::DIST_LABEL_PIXEL);
  std::vector<int> ofLabel(1, -1);
  for (int y = 0; y < set.rows; ++y)
    for (int x = 0; x < set.cols; ++x)
      if (set.at<uint8_t>(y, x)) ofLabel.push_back(y * set.cols + x);
  std::vector<int> nearest(size_t(set.rows) * set.cols, -1);
  if (ofLabel.size() == 1) return nearest;
  for (int y = 0; y < set.rows; ++y)
    for (int x = 0; x < set.cols; ++x) {
      const int label = labels.at<int>(y, x);
      if (label > 0 && label < int(ofLabel.size()))
        nearest[size_t(y) * set.cols + x] = ofLabel[label];
    }
  return nearest;
}
}  // namespace

Image garmentEdge(const Image& linear, const Image& stored, const Image& inside) {
  const int w = inside.width, h = inside.height;
  if (!linear.sameSize(inside) || !stored.sameSize(inside) || stored.channels < 3)
    throw Error("the frame and mask of a frame differ in size");
  cv::Mat outside(h, w, CV_8U), outsideDistance;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) outside.at<uint8_t>(y, x) = inside.at(x, y) > 0 ? 0 : 255;
  cv::distanceTransform(outside, outsideDistance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::Mat background(h, w, CV_8U), cloth(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      background.at<uint8_t>(y, x) = outsideDistance.at<float>(y, x) >= 2 ? 255 : 0;
      cloth.at<uint8_t>(y, x) = inside.at(x, y) >= kEdgePixels ? 255 : 0;
    }
  const std::vector<int> nearestBackground = nearestOf(background), nearestCloth = nearestOf(cloth);
  Image edge = Image::make(w, h, 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      for (int c = 0; c < 3; ++c) edge.at(x, y, c) = linear.at(x, y, c);
      const float d = inside.at(x, y);
      if (d <= 0 || d >= kEdgePixels || nearestBackground[i] < 0 || nearestCloth[i] < 0) continue;
      const size_t bi = size_t(nearestBackground[i]), oi = size_t(nearestCloth[i]);
      const int n = stored.channels;
      double along = 0, length = 0;
      for (int c = 0; c < 3; ++c) {
        const double b = stored.pixels[bi * n + c], o = stored.pixels[oi * n + c];
        along += (stored.at(x, y, c) - b) * (o - b);
        length += (o - b) * (o - b);
        edge.at(x, y, c) = linear.pixels[bi * 3 + c];
      }
      // Cloth and background closer than 5% of white: no colour tells them apart.
      if (length > 0.05 * 0.05) edge.at(x, y, 3) = float(std::clamp(along / length, 0.0, 1.0));
    }
  return edge;
}

Image compositeWeight(const Image& mask, const Image* holdout, const UvMap& uv,
                      double featherPixels, const Image* edge) {
  const int w = mask.width, h = mask.height;
  if (!uv.sameSize(mask) || (holdout && !holdout->sameSize(mask)) ||
      (edge && !edge->sameSize(mask)))
    throw Error("the UV map, mask, holdout and edge of a frame differ in size");
  const Image distance = insideDistance(mask, uv);
  Image weight = Image::make(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (distance.at(x, y) <= 0) continue;
      // A pixel next to the edge is 1 px from it: it gets 1 / (feather + 1) rather than 0.
      float a =
          featherPixels > 0 ? std::min(1.0f, distance.at(x, y) / float(featherPixels + 1)) : 1.0f;
      if (edge) a = std::max(a, edge->at(x, y, 3));
      if (holdout) a *= 1.0f - std::clamp(holdout->at(x, y), 0.0f, 1.0f);
      weight.at(x, y) = a;
    }
  return weight;
}

void placedTexture(const UvMap& uv, int x, int y, float maxStep, const FabricTexture& texture,
                   double cmPerPixel, float rgba[4]) {
  const float k = static_cast<float>(cmPerPixel);
  float J[4] = {0, 0, 0, 0};
  uvJacobian(uv, x, y, maxStep, J);  // no footprint where it has no neighbours: point sample
  texture.lookup(k * uv.at(x, y, 0), k * uv.at(x, y, 1), k * J[0], k * J[2], k * J[1], k * J[3],
                 rgba);
}

Image uvFootprints(const UvMap& uv) {
  Image out = Image::make(uv.width, uv.height, 4);
  const float maxStep = seamStep(uv);
  for (int y = 0; y < uv.height; ++y)
    for (int x = 0; x < uv.width; ++x) {
      float J[4] = {0, 0, 0, 0};
      uvJacobian(uv, x, y, maxStep, J);
      for (int c = 0; c < 4; ++c) out.at(x, y, c) = J[c];
    }
  return out;
}

Image retexturedGarment(const Image& linear, const Image& shading, const UvMap& uv,
                        const Image& weight, const FabricTexture& texture, double cmPerPixel,
                        const Image* edge) {
  if (!linear.sameSize(uv) || !shading.sameSize(uv) || !weight.sameSize(uv))
    throw Error("the frame, shading, UV map and weight to re-texture differ in size");
  if (edge && !edge->sameSize(uv)) throw Error("the edge to re-texture with differs in size");
  if (shading.channels != 1 && shading.channels != 3)
    throw Error("the shading to re-texture with must have 1 or 3 channels");
  Image out = linear;
  const float maxStep = seamStep(uv);
  for (int y = 0; y < uv.height; ++y)
    for (int x = 0; x < uv.width; ++x) {
      const float a = weight.at(x, y);
      if (a <= 0) continue;
      float rgba[4];
      placedTexture(uv, x, y, maxStep, texture, cmPerPixel, rgba);
      for (int c = 0; c < 3; ++c) {
        const float s = shading.at(x, y, shading.channels == 3 ? c : 0);
        const float original = linear.at(x, y, c);
        const float fabric =
            s * rgba[c] + (1 - rgba[3]) * original;  // premultiplied over the cloth
        const float behind = edge ? edge->at(x, y, c) : original;
        out.at(x, y, c) = (1 - a) * behind + a * fabric;
      }
    }
  return out;
}

}  // namespace weft
