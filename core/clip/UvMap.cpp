#include "clip/UvMap.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>

#include "clip/Clip.h"
#include "common/Error.h"
#include "common/Parallel.h"
#include "io/ImageIO.h"

namespace fs = std::filesystem;

namespace weft {

namespace {
bool usable(const UvMap& uv, int x, int y, float chart) {
  return x >= 0 && y >= 0 && x < uv.width && y < uv.height && uv.at(x, y, 3) > 0.5f &&
         uv.at(x, y, 2) == chart;
}
}  // namespace

UvMap readUvMap(const fs::path& folder, const Clip& clip, int i, UvMap storage) {
  const fs::path path = folder / frameFileName(clip.frameNumber(i), ".exr");
  UvMap map = readImage(path, std::move(storage));
  if (map.width != clip.width() || map.height != clip.height())
    throw Error(path.string() + ": is " + std::to_string(map.width) + "x" +
                std::to_string(map.height) + ", but the clip's frames are " +
                std::to_string(clip.width()) + "x" + std::to_string(clip.height()));
  if (map.channels == 3 || map.channels == 2) {  // no chart / valid channels: one chart, all valid
    UvMap full = Image::make(map.width, map.height, 4);
    for (size_t p = 0; p < static_cast<size_t>(map.width) * map.height; ++p) {
      full.pixels[4 * p] = map.pixels[p * map.channels];
      full.pixels[4 * p + 1] = map.pixels[p * map.channels + 1];
      full.pixels[4 * p + 3] = 1;
    }
    map = full;
  }
  if (map.channels != 4) throw Error(path.string() + ": a UV map needs R = u, G = v and A = valid");
  // A NaN coordinate or chart would reach the texture lookup's float-to-integer conversions.
  std::atomic<bool> finite{true};
  parallelRows(map.height, [&](int first, int last) {
    for (size_t p = size_t(first) * map.width; p < size_t(last) * map.width; ++p) {
      const float* uvc = &map.pixels[4 * p];
      if (uvc[3] > 0.5f &&
          !(std::isfinite(uvc[0]) && std::isfinite(uvc[1]) && std::isfinite(uvc[2])))
        finite = false;
    }
  });
  if (!finite) throw Error(path.string() + ": holds NaN or infinite UV coordinates or charts");
  return map;
}

std::vector<UvMap> readUvMaps(const fs::path& folder, const Clip& clip) {
  std::vector<UvMap> maps;
  for (int i = 0; i < clip.frameCount(); ++i) maps.push_back(readUvMap(folder, clip, i));
  return maps;
}

void writeUvMaps(const fs::path& folder, const Clip& clip, const std::vector<UvMap>& maps) {
  parallelFor(clip.frameCount(), [&](int i) {
    // Zero outside the garment: the file holds the box around it.
    writeImageCropped(folder / frameFileName(clip.frameNumber(i), ".exr"), maps.at(i),
                      PixelType::Float, ColorLabel::data());
  });
}

std::vector<UvMap> identityUvMaps(const Clip& clip) {
  std::vector<UvMap> maps;
  for (int i = 0; i < clip.frameCount(); ++i) {
    const Image mask = clip.mask(i);
    UvMap uv = Image::make(clip.width(), clip.height(), 4);
    for (int y = 0; y < uv.height; ++y)
      for (int x = 0; x < uv.width; ++x)
        if (mask.at(x, y) >= 0.5f) {
          uv.at(x, y, 0) = x + 0.5f;
          uv.at(x, y, 1) = y + 0.5f;
          uv.at(x, y, 3) = 1;
        }
    maps.push_back(std::move(uv));
  }
  return maps;
}

float typicalUvStep(const UvMap& uv) {
  // Gathered by bands of rows in any order: the median is the same whatever order they come in.
  std::vector<float> steps;
  std::mutex gather;
  parallelRows(uv.height, [&](int first, int last) {
    std::vector<float> band;
    for (int y = first; y < last; ++y)
      for (int x = 0; x + 1 < uv.width; ++x)
        if (uv.at(x, y, 3) > 0.5f && uv.at(x + 1, y, 3) > 0.5f &&
            uv.at(x, y, 2) == uv.at(x + 1, y, 2))
          band.push_back(
              std::hypot(uv.at(x + 1, y, 0) - uv.at(x, y, 0), uv.at(x + 1, y, 1) - uv.at(x, y, 1)));
    const std::lock_guard<std::mutex> lock(gather);
    steps.insert(steps.end(), band.begin(), band.end());
  });
  if (steps.empty()) return 1.0f;
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  return std::max(steps[steps.size() / 2], 1e-6f);
}

bool uvJacobian(const UvMap& uv, int x, int y, float maxStep, float J[4]) {
  const float chart = uv.at(x, y, 2);
  if (!usable(uv, x, y, chart)) return false;
  const double limit = double(maxStep) * maxStep;
  auto near = [&](int nx, int ny) {
    if (!usable(uv, nx, ny, chart)) return false;
    const float du = uv.at(nx, ny, 0) - uv.at(x, y, 0), dv = uv.at(nx, ny, 1) - uv.at(x, y, 1);
    // The square settles all but a hair's breadth of cases, hypot (slow) those: the same answer.
    const double square = double(du) * du + double(dv) * dv;
    if (square <= limit * (1 - 1e-5)) return true;
    if (square >= limit * (1 + 1e-5)) return false;
    return std::hypot(du, dv) <= maxStep;
  };
  for (int axis = 0; axis < 2; ++axis) {
    const int dx = axis == 0 ? 1 : 0, dy = 1 - dx;
    const bool next = near(x + dx, y + dy), prev = near(x - dx, y - dy);
    if (!next && !prev) return false;
    const int x1 = next ? x + dx : x, y1 = next ? y + dy : y;
    const int x0 = prev ? x - dx : x, y0 = prev ? y - dy : y;
    const float step = (next && prev) ? 2.0f : 1.0f;
    J[axis] = (uv.at(x1, y1, 0) - uv.at(x0, y0, 0)) / step;      // du/dx, du/dy
    J[2 + axis] = (uv.at(x1, y1, 1) - uv.at(x0, y0, 1)) / step;  // dv/dx, dv/dy
  }
  return true;
}

bool sampleUv(const UvMap& uv, float px, float py, int chart, float out[2]) {
  const float fx = px - 0.5f, fy = py - 0.5f;
  const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
  const float ax = fx - x0, ay = fy - y0;
  out[0] = out[1] = 0;
  for (int k = 0; k < 4; ++k) {
    const int x = x0 + (k & 1), y = y0 + (k >> 1);
    if (!usable(uv, x, y, static_cast<float>(chart))) return false;
    const float w = ((k & 1) ? ax : 1 - ax) * ((k >> 1) ? ay : 1 - ay);
    out[0] += w * uv.at(x, y, 0);
    out[1] += w * uv.at(x, y, 1);
  }
  return true;
}

}  // namespace weft
