#include "prepare/SurfaceMetric.h"

#include <algorithm>
#include <cmath>

namespace weft {

namespace {

// Unit normals in the image frame on the garment; zero where there is none.
Image unitNormals(const Image& normals, const NormalConvention& convention, const Image& mask) {
  const auto sign = convention.toImageFrame();
  Image unit = Image::make(normals.width, normals.height, 3);
  for (int y = 0; y < normals.height; ++y)
    for (int x = 0; x < normals.width; ++x) {
      if (mask.at(x, y) < 0.5f) continue;
      float n[3];
      for (int c = 0; c < 3; ++c) n[c] = sign[c] * normals.at(x, y, c);
      const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (!(len >= 1e-6f)) continue;
      for (int c = 0; c < 3; ++c) unit.at(x, y, c) = n[c] / len;
    }
  return unit;
}

}  // namespace

Image surfaceMetric(const Image& normals, const NormalConvention& convention, const Image& mask) {
  const int w = normals.width, h = normals.height;
  const Image unit = unitNormals(normals, convention, mask);
  auto crease = [&](int x, int y) {
    const int neighbours[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (const auto& d : neighbours) {
      const int nx = x + d[0], ny = y + d[1];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h || mask.at(nx, ny) < 0.5f) continue;
      float dot = 0;
      for (int c = 0; c < 3; ++c) dot += unit.at(x, y, c) * unit.at(nx, ny, c);
      if (dot < kCreaseCos) return true;
    }
    return false;
  };
  Image metric = Image::make(w, h, 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float n[3] = {unit.at(x, y, 0), unit.at(x, y, 1), unit.at(x, y, 2)};
      if (std::abs(n[2]) < kMinNormalZ || crease(x, y)) continue;
      const float nz2 = n[2] * n[2];
      metric.at(x, y, 0) = 1 + n[0] * n[0] / nz2;
      metric.at(x, y, 1) = n[0] * n[1] / nz2;
      metric.at(x, y, 2) = 1 + n[1] * n[1] / nz2;
      metric.at(x, y, 3) = 1;
    }
  return metric;
}

Image foldLines(const Image& normals, const NormalConvention& convention, const Image& mask) {
  const int w = normals.width, h = normals.height;
  const Image unit = unitNormals(normals, convention, mask);
  auto has = [&](int x, int y) {
    return unit.at(x, y, 0) != 0 || unit.at(x, y, 1) != 0 || unit.at(x, y, 2) != 0;
  };
  Image folds = Image::make(w, h, 2);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!has(x, y)) continue;
      const int next[2][2] = {{x + 1, y}, {x, y + 1}};
      for (int c = 0; c < 2; ++c) {
        const int nx = next[c][0], ny = next[c][1];
        if (nx >= w || ny >= h || !has(nx, ny)) continue;
        float dot = 0;
        for (int k = 0; k < 3; ++k) dot += unit.at(x, y, k) * unit.at(nx, ny, k);
        if (dot < kCreaseCos) folds.at(x, y, c) = std::acos(std::clamp(dot, -1.0f, 1.0f));
      }
    }
  return folds;
}

Image clampedSurfaceMetric(const Image& normals, const NormalConvention& convention,
                           const Image& mask, double minNormalZ, NormalCounts* counts) {
  NormalCounts found;
  const auto sign = convention.toImageFrame();
  Image metric = Image::make(mask.width, mask.height, 4);
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x) {
      if (mask.at(x, y) < 0.5f) continue;
      double n[3];
      for (int c = 0; c < 3; ++c) n[c] = sign[c] * normals.at(x, y, c);
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (!(len > 1e-6)) {
        // No normal (zero or NaN): the flat metric at no weight, so that the losses, which divide
        // by the metric's determinant, stay finite there.
        metric.at(x, y, 0) = metric.at(x, y, 2) = 1;
        ++found.missing;
        continue;
      }
      for (double& c : n) c /= len;
      ++found.pixels;
      if (convention.facesAway(normals.at(x, y, 2))) ++found.facingAway;
      double nz = std::abs(n[2]);
      if (nz < minNormalZ) {
        ++found.clamped;
        nz = minNormalZ;
      }
      const double nz2 = nz * nz;
      metric.at(x, y, 0) = static_cast<float>(1 + n[0] * n[0] / nz2);
      metric.at(x, y, 1) = static_cast<float>(n[0] * n[1] / nz2);
      metric.at(x, y, 2) = static_cast<float>(1 + n[1] * n[1] / nz2);
      // Fades from 1 at |n_z| = 2 x the clamp to 0 at the clamp: edge-on pixels, whose E and G
      // are mostly error, do not get to dominate a loss that is quartic in J.
      const double fade = std::clamp((std::abs(n[2]) - minNormalZ) / minNormalZ, 0.0, 1.0);
      metric.at(x, y, 3) = static_cast<float>(fade * fade);
    }
  if (counts) *counts = found;
  return metric;
}

}  // namespace weft
