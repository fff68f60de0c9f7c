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

Image compositeWeight(const Image& mask, const Image* holdout, const UvMap& uv,
                      double featherPixels) {
  const int w = mask.width, h = mask.height;
  if (!uv.sameSize(mask) || (holdout && !holdout->sameSize(mask)))
    throw Error("the UV map, mask and holdout of a frame differ in size");
  const Image distance = insideDistance(mask, uv);
  Image weight = Image::make(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (distance.at(x, y) <= 0) continue;
      // A pixel next to the edge is 1 px from it: it gets 1 / (feather + 1) rather than 0.
      float a =
          featherPixels > 0 ? std::min(1.0f, distance.at(x, y) / float(featherPixels + 1)) : 1.0f;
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
                        const Image& weight, const FabricTexture& texture, double cmPerPixel) {
  if (!linear.sameSize(uv) || !shading.sameSize(uv) || !weight.sameSize(uv))
    throw Error("the frame, shading, UV map and weight to re-texture differ in size");
  Image out = linear;
  const float maxStep = seamStep(uv);
  for (int y = 0; y < uv.height; ++y)
    for (int x = 0; x < uv.width; ++x) {
      const float a = weight.at(x, y);
      if (a <= 0) continue;
      float rgba[4];
      placedTexture(uv, x, y, maxStep, texture, cmPerPixel, rgba);
      const float s = shading.at(x, y);
      for (int c = 0; c < 3; ++c) {
        const float original = linear.at(x, y, c);
        const float fabric =
            s * rgba[c] + (1 - rgba[3]) * original;  // premultiplied over the cloth
        out.at(x, y, c) = (1 - a) * original + a * fabric;
      }
    }
  return out;
}

}  // namespace weft
