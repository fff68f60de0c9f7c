#include "retexture/Retexture.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <opencv2/imgproc.hpp>

#include "common/Error.h"
#include "common/Parallel.h"
#include "retexture/FabricTexture.h"

namespace weft {

namespace {
// The box around the pixels (x, y) of a w x h frame where `in(x, y)`, grown by `margin` pixels
// and clipped to the frame; empty when there are none. The distance transforms run on such a box
// around the garment alone: it is often a small part of a 1080p frame.
template <typename In>
cv::Rect boxAround(int w, int h, int margin, In in) {
  int x0 = w, y0 = h, x1 = -1, y1 = -1;
  std::mutex merge;
  parallelRows(h, [&](int first, int last) {
    int bx0 = w, by0 = h, bx1 = -1, by1 = -1;
    for (int y = first; y < last; ++y)
      for (int x = 0; x < w; ++x)
        if (in(x, y))
          bx0 = std::min(bx0, x), bx1 = std::max(bx1, x), by0 = std::min(by0, y),
          by1 = std::max(by1, y);
    const std::lock_guard<std::mutex> lock(merge);
    x0 = std::min(x0, bx0), x1 = std::max(x1, bx1), y0 = std::min(y0, by0), y1 = std::max(y1, by1);
  });
  if (x1 < 0) return {};
  return cv::Rect(x0 - margin, y0 - margin, x1 - x0 + 1 + 2 * margin, y1 - y0 + 1 + 2 * margin) &
         cv::Rect(0, 0, w, h);
}

}  // namespace

Image insideDistance(const Image& mask, const UvMap& uv, Image storage) {
  const int w = mask.width, h = mask.height;
  if (!uv.sameSize(mask)) throw Error("the UV map and mask of a frame differ in size");
  Image out = Image::reusing(std::move(storage), w, h, 1);
  const auto garment = [&](int x, int y) { return mask.at(x, y) >= 0.5f && uv.at(x, y, 3) > 0.5f; };
  // One pixel around the garment is outside it: the nearest outside pixel of each garment pixel
  // is as near within the box as in the frame.
  const cv::Rect box = boxAround(w, h, 1, garment);
  clearOutside(out, box.x, box.y, box.width, box.height);  // the box is written below
  if (box.empty()) return out;
  cv::Mat inside(box.height, box.width, CV_8U), distance;
  parallelRows(box.height, [&](int first, int last) {
    for (int y = first; y < last; ++y)
      for (int x = 0; x < box.width; ++x)
        inside.at<uint8_t>(y, x) = garment(box.x + x, box.y + y) ? 255 : 0;
  });
  cv::distanceTransform(inside, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  parallelRows(box.height, [&](int first, int last) {
    for (int y = first; y < last; ++y)
      for (int x = 0; x < box.width; ++x)
        out.at(box.x + x, box.y + y) = inside.at<uint8_t>(y, x) ? distance.at<float>(y, x) : 0.0f;
  });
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

namespace {
// The edge pixels of `edge` (garmentEdge) within `box` of the frame: all the edge's pixels when
// the box holds the garment and a margin around it.
void edgeWithin(const cv::Rect& box, const Image& linear, const Image& stored, const Image& inside,
                Image& edge) {
  const int w = box.width, h = box.height;
  const auto d = [&](int x, int y) { return inside.at(box.x + x, box.y + y); };
  cv::Mat garment(h, w, CV_8U), near, background, cloth(h, w, CV_8U);
  parallelRows(h, [&](int first, int last) {
    for (int y = first; y < last; ++y)
      for (int x = 0; x < w; ++x) {
        garment.at<uint8_t>(y, x) = d(x, y) > 0 ? 255 : 0;
        cloth.at<uint8_t>(y, x) = d(x, y) >= kEdgePixels ? 255 : 0;
      }
  });
  // The background is at least 2 px from the garment: the pixels closer to it (1 and 1.41 px,
  // the next distance on the grid being 2) are its 3x3 neighbourhood.
  cv::dilate(garment, near, cv::Mat());
  background = near == 0;
  std::vector<int> nearestBackground, nearestCloth;
  parallelFor(2, [&](int which) {
    (which == 0 ? nearestBackground : nearestCloth) = nearestOf(which == 0 ? background : cloth);
  });
  // A pixel of the box (its index there) in the frame.
  const auto inFrame = [&](int i) {
    return stored.index(box.x + i % w, box.y + i / w) / stored.channels;
  };
  parallelRows(h, [&](int first, int last) {
    for (int y = first; y < last; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t i = size_t(y) * w + x;
        const float distance = d(x, y);
        if (distance <= 0 || distance >= kEdgePixels || nearestBackground[i] < 0 ||
            nearestCloth[i] < 0)
          continue;
        const size_t bi = inFrame(nearestBackground[i]), oi = inFrame(nearestCloth[i]);
        const int n = stored.channels, fx = box.x + x, fy = box.y + y;
        double along = 0, length = 0;
        for (int c = 0; c < 3; ++c) {
          const double b = stored.pixels[bi * n + c], o = stored.pixels[oi * n + c];
          along += (stored.at(fx, fy, c) - b) * (o - b);
          length += (o - b) * (o - b);
          edge.at(fx, fy, c) = linear.pixels[bi * linear.channels + c];
        }
        // Cloth and background closer than 5% of white: no colour tells them apart.
        if (length > 0.05 * 0.05) edge.at(fx, fy, 3) = float(std::clamp(along / length, 0.0, 1.0));
      }
  });
}

}  // namespace

Image garmentEdge(const Image& linear, const Image& stored, const Image& inside, Image storage) {
  if (!linear.sameSize(inside) || !stored.sameSize(inside) || stored.channels < 3)
    throw Error("the frame and mask of a frame differ in size");
  Image edge = Image::reusing(std::move(storage), inside.width, inside.height, 4);
  parallelRows(inside.height, [&](int first, int last) {
    for (size_t p = size_t(first) * inside.width; p < size_t(last) * inside.width; ++p) {
      std::copy_n(&linear.pixels[linear.channels * p], 3, &edge.pixels[4 * p]);
      edge.pixels[4 * p + 3] = 0;
    }
  });
  // The edge's pixels find their background within a few pixels of the garment and their cloth
  // inside it: a box this much larger than the garment holds both.
  const cv::Rect box = boxAround(inside.width, inside.height, 4 * kEdgePixels,
                                 [&](int x, int y) { return inside.at(x, y) > 0; });
  if (box.empty()) return edge;
  edgeWithin(box, linear, stored, inside, edge);
  return edge;
}

Image compositeWeight(const Image& inside, const Image* holdout, double featherPixels,
                      const Image* edge, Image storage) {
  const int w = inside.width, h = inside.height;
  if ((holdout && !holdout->sameSize(inside)) || (edge && !edge->sameSize(inside)))
    throw Error("the mask, holdout and edge of a frame differ in size");
  Image weight = Image::reusing(std::move(storage), w, h, 1);
  parallelRows(h, [&](int first, int last) {
    for (int y = first; y < last; ++y)
      for (int x = 0; x < w; ++x) {
        if (inside.at(x, y) <= 0) {
          weight.at(x, y) = 0;
          continue;
        }
        // A pixel next to the edge is 1 px from it: it gets 1 / (feather + 1) rather than 0.
        float a =
            featherPixels > 0 ? std::min(1.0f, inside.at(x, y) / float(featherPixels + 1)) : 1.0f;
        if (edge) a = std::max(a, edge->at(x, y, 3));
        if (holdout) a *= 1.0f - std::clamp(holdout->at(x, y), 0.0f, 1.0f);
        weight.at(x, y) = a;
      }
  });
  return weight;
}

void placedTexture(const UvMap& uv, int x, int y, float maxStep,
                   const FabricTexture::Sampler& texture, double cmPerPixel, float rgba[4]) {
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

Image newCloth(const Image& linear, const Image& shading, const UvMap& uv, const Image& weight,
               const FabricTexture& texture, double cmPerPixel, Image storage) {
  if (!linear.sameSize(uv) || !shading.sameSize(uv) || !weight.sameSize(uv))
    throw Error("the frame, shading, UV map and weight to re-texture differ in size");
  if (shading.channels != 1 && shading.channels != 3)
    throw Error("the shading to re-texture with must have 1 or 3 channels");
  Image out = Image::reusing(std::move(storage), uv.width, uv.height, 4);
  const float maxStep = seamStep(uv);
  parallelRows(uv.height, [&](int first, int last) {
    const FabricTexture::Sampler sampler(texture);
    for (int y = first; y < last; ++y)
      for (int x = 0; x < uv.width; ++x) {
        const float a = weight.at(x, y);
        if (a <= 0) {
          std::fill_n(&out.at(x, y), 4, 0.0f);
          continue;
        }
        float rgba[4];
        placedTexture(uv, x, y, maxStep, sampler, cmPerPixel, rgba);
        for (int c = 0; c < 3; ++c) {
          const float s = shading.at(x, y, shading.channels == 3 ? c : 0);
          // The texture is premultiplied: a decal's alpha lets the old cloth through.
          out.at(x, y, c) = a * (s * rgba[c] + (1 - rgba[3]) * linear.at(x, y, c));
        }
        out.at(x, y, 3) = a;
      }
  });
  return out;
}

void clothOverAt(const Image& cloth, const Image& linear, const Image* edge, size_t p, float* out) {
  const float* over = &cloth.pixels[4 * p];
  const float* frame = &linear.pixels[size_t(linear.channels) * p];
  const float* behind = edge ? &edge->pixels[4 * p] : frame;
  for (int c = 0; c < 3; ++c) out[c] = over[c] + (1 - over[3]) * behind[c];
  std::copy(frame + 3, frame + linear.channels, out + 3);
}

Image clothOver(const Image& cloth, const Image& linear, const Image* edge) {
  if (!cloth.sameSize(linear) || (edge && !edge->sameSize(linear)))
    throw Error("the cloth, frame and edge to composite differ in size");
  Image out = linear;
  parallelRows(linear.height, [&](int first, int last) {
    for (size_t p = size_t(first) * linear.width; p < size_t(last) * linear.width; ++p)
      if (cloth.pixels[4 * p + 3] > 0)
        clothOverAt(cloth, linear, edge, p, &out.pixels[size_t(out.channels) * p]);
  });
  return out;
}

Image retexturedGarment(const Image& linear, const Image& shading, const UvMap& uv,
                        const Image& weight, const FabricTexture& texture, double cmPerPixel,
                        const Image* edge) {
  return clothOver(newCloth(linear, shading, uv, weight, texture, cmPerPixel), linear, edge);
}

namespace {
// Where the cloth at pixel (x, y) of `at` lies in `other`: false where no point of the same UV
// and chart is found within kMaxMotion px.
constexpr float kMaxMotion = 64;
bool samePointIn(const UvMap& at, const UvMap& other, float maxStep, int x, int y, float& px,
                 float& py) {
  const float u = at.at(x, y, 0), v = at.at(x, y, 1), chart = at.at(x, y, 2);
  px = float(x), py = float(y);
  for (int step = 0; step < 8; ++step) {
    const int qx = int(std::lround(px)), qy = int(std::lround(py));
    if (qx < 0 || qy < 0 || qx >= other.width || qy >= other.height) return false;
    if (other.at(qx, qy, 3) <= 0.5f || other.at(qx, qy, 2) != chart) return false;
    float J[4];
    if (!uvJacobian(other, qx, qy, maxStep, J)) return false;
    const float det = J[0] * J[3] - J[1] * J[2];
    if (std::abs(det) < 1e-6f) return false;
    const float ru = u - other.at(qx, qy, 0), rv = v - other.at(qx, qy, 1);
    const float dx = (J[3] * ru - J[1] * rv) / det, dy = (-J[2] * ru + J[0] * rv) / det;
    px = float(qx) + dx, py = float(qy) + dy;
    if (std::hypot(px - float(x), py - float(y)) > kMaxMotion) return false;
    if (std::abs(dx) <= 0.5f && std::abs(dy) <= 0.5f) return true;  // inside the pixel it began at
  }
  return false;
}
}  // namespace

Image clothMotion(const UvMap* previous, const UvMap& at, const UvMap* next) {
  if ((previous && !previous->sameSize(at)) || (next && !next->sameSize(at)))
    throw Error("the UV maps of neighbouring frames differ in size");
  const float maxStep = seamStep(at);
  Image out = Image::make(at.width, at.height, 3);
  for (int y = 0; y < at.height; ++y)
    for (int x = 0; x < at.width; ++x) {
      if (at.at(x, y, 3) <= 0.5f) continue;
      float fx, fy, bx, by;
      const bool forward = next && samePointIn(at, *next, maxStep, x, y, fx, fy);
      const bool backward = previous && samePointIn(at, *previous, maxStep, x, y, bx, by);
      if (forward && backward) {
        out.at(x, y, 0) = 0.5f * (fx - bx), out.at(x, y, 1) = 0.5f * (fy - by);
      } else if (forward) {
        out.at(x, y, 0) = fx - float(x), out.at(x, y, 1) = fy - float(y);
      } else if (backward) {
        out.at(x, y, 0) = float(x) - bx, out.at(x, y, 1) = float(y) - by;
      }
      out.at(x, y, 2) = forward || backward ? 1.0f : 0.0f;
    }
  return out;
}

Image garmentMotion(const Image& motion, const Image& inside) {
  const int w = inside.width, h = inside.height;
  if (!motion.sameSize(inside) || motion.channels != 3)
    throw Error("the motion and mask of a frame differ in size");
  // A normalised convolution: the garment's motion alone, where it was found, is averaged.
  cv::Mat weighted(h, w, CV_32FC3, cv::Scalar::all(0)), garment(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool in = inside.at(x, y) > 0;
      garment.at<uint8_t>(y, x) = in ? 255 : 0;
      if (in && motion.at(x, y, 2) > 0)
        weighted.at<cv::Vec3f>(y, x) = {motion.at(x, y, 0), motion.at(x, y, 1), 1.0f};
    }
  cv::GaussianBlur(weighted, weighted, cv::Size(0, 0), 3.0);
  const std::vector<int> nearest = nearestOf(garment);
  Image out = Image::make(w, h, 2);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int i = nearest[size_t(y) * w + x];
      if (i < 0) continue;
      const cv::Vec3f v = weighted.at<cv::Vec3f>(i / w, i % w);
      if (v[2] <= 0) continue;
      out.at(x, y, 0) = v[0] / v[2];
      out.at(x, y, 1) = v[1] / v[2];
    }
  return out;
}

Image motionBlurred(const Image& layer, const Image& motion, double shutter) {
  if (!layer.sameSize(motion) || motion.channels != 2)
    throw Error("the layer to blur and its motion differ in size");
  if (shutter <= 0) return layer;
  const int w = layer.width, h = layer.height, n = layer.channels;
  Image out = layer;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float vx = motion.at(x, y, 0), vy = motion.at(x, y, 1);
      const float length = float(shutter) * std::hypot(vx, vy);
      if (length < 1) continue;
      const int taps = std::min(33, int(std::ceil(length)) + 1);
      float* o = &out.at(x, y, 0);
      std::fill(o, o + n, 0.0f);
      for (int k = 0; k < taps; ++k) {
        // The point at x at time tau was at x - tau v when the frame was taken.
        const float tau = float(shutter) * (float(k) / float(taps - 1) - 0.5f);
        const int qx = std::clamp(int(std::lround(x - tau * vx)), 0, w - 1),
                  qy = std::clamp(int(std::lround(y - tau * vy)), 0, h - 1);
        for (int c = 0; c < n; ++c) o[c] += layer.at(qx, qy, c) / float(taps);
      }
    }
  return out;
}

}  // namespace weft
