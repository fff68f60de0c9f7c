#include "uvfit/LocalGlobalWindows.h"

#include <unistd.h>

#include <array>
#include <cmath>

namespace weft::uvfit {

double localGlobalBytes(double pixels) {
  return 1300.0 * pixels;
}

std::vector<FrameWindow> planWindows(const std::vector<size_t>& pixels, int windowFrames,
                                     double budgetBytes) {
  const int n = static_cast<int>(pixels.size());
  double all = 0;
  for (size_t p : pixels) all += double(p);
  if (windowFrames == 0 && localGlobalBytes(all) <= budgetBytes) windowFrames = n;
  std::vector<FrameWindow> windows;
  for (int first = 0; first < n;) {
    FrameWindow w{first, 0, first > 0};
    double inside = 0;
    while (first + w.count < n) {
      const double more = inside + double(pixels[first + w.count]);
      const bool room = windowFrames > 0 ? w.count < windowFrames
                                         : w.count < 2 || localGlobalBytes(more) <= budgetBytes;
      if (!room) break;
      inside = more, ++w.count;
    }
    windows.push_back(w);
    if (first + w.count >= n) break;
    // The next window solves this one's last quarter again, from a frame held before it, so
    // that the frames where they meet see the frames after them too.
    first += w.count - 1 - (w.count - 2) / 4;
  }
  return windows;
}

std::vector<int> garmentPixels(const PreparedFrame& frame) {
  std::vector<int> pixels;
  const int w = frame.mask.width;
  for (int y = 0; y < frame.mask.height; ++y)
    for (int x = 0; x < w; ++x)
      if (frame.mask.at(x, y) >= 0.5f) pixels.push_back(y * w + x);
  return pixels;
}

void Placement::apply(UvValues& values) const {
  const double c = std::cos(turn), s = std::sin(turn);
  for (Eigen::Index k = 0; k < values.rows(); ++k) {
    const double u = values(k, 0), v = values(k, 1);
    values(k, 0) = c * u - s * v + shiftU;
    values(k, 1) = s * u + c * v + shiftV;
  }
}

Placement placeOnHeld(const PreparedFrame& held, const UvValues& heldValues,
                      const PreparedFrame& next, double flip) {
  const std::vector<int> pixels = garmentPixels(held);
  const int w = held.mask.width;
  const std::vector<int> nextPixels = garmentPixels(next);
  const UvValues proxy = proxyValues(next, nextPixels, flip);
  std::vector<int> index(size_t(w) * w, -1);
  for (size_t k = 0; k < nextPixels.size(); ++k) index[size_t(nextPixels[k])] = int(k);
  // Pairs (the next frame's proxy where the flow lands, the held value), weighted.
  std::vector<std::array<double, 5>> pairs;
  for (size_t k = 0; k < pixels.size() && !held.flow.empty(); ++k) {
    const int x = pixels[k] % w, y = pixels[k] / w;
    if (!(held.flowValid.at(x, y) > 0)) continue;
    int to[4];
    double mix[4], u = 0, v = 0;
    if (!landOnGarment(index, w, x + held.flow.at(x, y, 0), y + held.flow.at(x, y, 1), to, mix))
      continue;
    for (int j = 0; j < 4; ++j)
      if (to[j] >= 0) u += mix[j] * proxy(to[j], 0), v += mix[j] * proxy(to[j], 1);
    pairs.push_back({u, v, heldValues(k, 0), heldValues(k, 1), double(held.flowValid.at(x, y))});
  }
  Placement placement;
  double weight = 0, pu = 0, pv = 0, qu = 0, qv = 0;
  for (const auto& a : pairs)
    weight += a[4], pu += a[4] * a[0], pv += a[4] * a[1], qu += a[4] * a[2], qv += a[4] * a[3];
  if (!(weight > 0)) return placement;
  pu /= weight, pv /= weight, qu /= weight, qv /= weight;
  double dot = 0, cross = 0;  // of the centred pairs: the turn that best aligns them
  for (const auto& a : pairs) {
    const double au = a[0] - pu, av = a[1] - pv, bu = a[2] - qu, bv = a[3] - qv;
    dot += a[4] * (au * bu + av * bv), cross += a[4] * (au * bv - av * bu);
  }
  placement.turn = std::atan2(cross, dot);
  const double c = std::cos(placement.turn), s = std::sin(placement.turn);
  placement.shiftU = qu - (c * pu - s * pv);
  placement.shiftV = qv - (s * pu + c * pv);
  return placement;
}

UvValues proxyValues(const PreparedFrame& frame, const std::vector<int>& pixels, double flip) {
  const int w = frame.mask.width;
  UvValues values(pixels.size(), 2);
  for (size_t k = 0; k < pixels.size(); ++k) {
    const int x = pixels[k] % w, y = pixels[k] / w;
    values(k, 0) = frame.proxy.at(x, y, 0);
    values(k, 1) = flip * frame.proxy.at(x, y, 1);
  }
  return values;
}

bool landOnGarment(const std::vector<int>& index, int w, double px, double py, int to[4],
                   double mix[4]) {
  const int x0 = static_cast<int>(std::floor(px)), y0 = static_cast<int>(std::floor(py));
  const double ax = px - x0, ay = py - y0;
  const double corner[4] = {(1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay, ax * ay};
  double total = 0;
  for (int j = 0; j < 4; ++j) {
    to[j] = -1, mix[j] = 0;
    const int cx = x0 + (j & 1), cy = y0 + (j >> 1);
    if (cx < 0 || cy < 0 || cx >= w || cy >= w) continue;
    const int i = index[size_t(cy) * w + cx];
    if (i < 0) continue;
    to[j] = i, mix[j] = corner[j], total += corner[j];
  }
  if (total < 0.5) return false;
  for (int j = 0; j < 4; ++j) mix[j] /= total;
  return true;
}

double machineMemoryBytes() {
  const double memory = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  return memory > 0 ? memory : 0;
}

}  // namespace weft::uvfit
