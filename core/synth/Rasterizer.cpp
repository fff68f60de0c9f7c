#include "synth/Rasterizer.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace weft::synth {

namespace {
constexpr float kPi = 3.14159265358979f;
constexpr float kNone = -std::numeric_limits<float>::infinity();
}  // namespace

MeshRaster rasterizeMesh(const std::vector<Vec3>& positions,
                         const std::vector<std::array<int, 3>>& triangles,
                         const OrthoCamera& camera) {
  const size_t n = static_cast<size_t>(camera.width) * camera.height;
  MeshRaster raster{std::vector<int>(n, -1), std::vector<std::array<float, 3>>(n),
                    std::vector<float>(n, kNone)};
  for (size_t t = 0; t < triangles.size(); ++t) {
    float cx[3], cy[3], cz[3];
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = positions[triangles[t][k]];
      cx[k] = camera.column(p);
      cy[k] = camera.row(p);
      cz[k] = p.z;
    }
    const float area = (cx[1] - cx[0]) * (cy[2] - cy[0]) - (cx[2] - cx[0]) * (cy[1] - cy[0]);
    if (std::abs(area) < 1e-9f) continue;  // seen edge-on
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({cx[0], cx[1], cx[2]}))));
    const int x1 =
        std::min(camera.width - 1, static_cast<int>(std::ceil(std::max({cx[0], cx[1], cx[2]}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({cy[0], cy[1], cy[2]}))));
    const int y1 =
        std::min(camera.height - 1, static_cast<int>(std::ceil(std::max({cy[0], cy[1], cy[2]}))));
    for (int y = y0; y <= y1; ++y) {
      const float py = y + 0.5f;
      for (int x = x0; x <= x1; ++x) {
        const float px = x + 0.5f;
        float w[3];
        for (int k = 0; k < 3; ++k) {
          const int a = (k + 1) % 3, b = (k + 2) % 3;
          w[k] = ((cx[b] - cx[a]) * (py - cy[a]) - (px - cx[a]) * (cy[b] - cy[a])) / area;
        }
        if (w[0] < -1e-6f || w[1] < -1e-6f || w[2] < -1e-6f) continue;
        const float z = w[0] * cz[0] + w[1] * cz[1] + w[2] * cz[2];
        const size_t i = static_cast<size_t>(y) * camera.width + x;
        if (z <= raster.depth[i]) continue;
        raster.depth[i] = z;
        raster.triangle[i] = static_cast<int>(t);
        raster.weights[i] = {w[0], w[1], w[2]};
      }
    }
  }
  return raster;
}

namespace {

// Nearest hit (largest z) of the ray through (x, y) along z with a capsule; false if it misses.
bool hitCapsule(const Capsule& c, float x, float y, float& z) {
  bool hit = false;
  z = kNone;
  for (const Vec3& centre : {c.a, c.b}) {
    const float d2 = (x - centre.x) * (x - centre.x) + (y - centre.y) * (y - centre.y);
    if (d2 <= c.radius * c.radius) {
      z = std::max(z, centre.z + std::sqrt(c.radius * c.radius - d2));
      hit = true;
    }
  }
  const Vec3 axis = c.b - c.a;
  const float length = axis.length();
  if (length > 1e-6f) {
    const Vec3 u = axis * (1.0f / length);
    const Vec3 w0{x - c.a.x, y - c.a.y, -c.a.z};
    const float A = 1 - u.z * u.z;
    if (A > 1e-6f) {
      const float wu = w0.dot(u);
      const float B = 2 * (w0.z - wu * u.z);
      const float C = w0.dot(w0) - wu * wu - c.radius * c.radius;
      const float disc = B * B - 4 * A * C;
      if (disc >= 0) {
        const float root = (-B + std::sqrt(disc)) / (2 * A);
        const float s = wu + root * u.z;
        if (s >= 0 && s <= length && root > z) {
          z = root;
          hit = true;
        }
      }
    }
  }
  return hit;
}

}  // namespace

BodyRaster rasterizeBody(const Body& body, const OrthoCamera& camera) {
  const size_t n = static_cast<size_t>(camera.width) * camera.height;
  BodyRaster raster{std::vector<float>(n, kNone), std::vector<unsigned char>(n, 0),
                    std::vector<float>(n, 0.0f), std::vector<float>(n, 0.0f), std::vector<Vec3>(n)};
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const float wx = camera.worldX(x), wy = camera.worldY(y);
      const size_t i = static_cast<size_t>(y) * camera.width + x;
      for (const Capsule& c : body) {
        float z;
        if (!hitCapsule(c, wx, wy, z) || z <= raster.depth[i]) continue;
        const Vec3 p{wx, wy, z};
        const Vec3 q = closestOnSegment(p, c.a, c.b);
        const Vec3 normal = (p - q).normalized();
        raster.depth[i] = z;
        raster.normal[i] = normal;
        // DensePose chart: U goes round the chart axis (0.5 facing the camera, the seam at the
        // back), V along it, continuing smoothly over the rounded ends.
        const Vec3 axis = c.chartB - c.chartA;
        const float length = axis.length();
        float angle, along;
        if (length > 1e-6f) {
          const Vec3 u = axis * (1.0f / length);
          Vec3 side = u.cross(Vec3{0, 0, 1});
          if (side.length() < 1e-3f) side = {1, 0, 0};
          side = side.normalized();
          const Vec3 radial = (p - closestOnSegment(p, c.chartA, c.chartB)).normalized();
          angle = std::atan2(radial.dot(side), radial.dot(side.cross(u)));
          const Vec3 middle = (c.chartA + c.chartB) * 0.5f;
          along = std::clamp(0.5f + (p - middle).dot(u) / (length + 4 * c.radius), 0.0f, 1.0f);
        } else {
          angle = std::atan2(normal.x, normal.z);
          along = 0.5f * (1 - normal.y);
        }
        raster.u[i] = 0.5f * (angle / kPi + 1);
        raster.v[i] = along;
        raster.part[i] = static_cast<unsigned char>(
            c.splitLeftRight ? (wx < c.a.x ? c.frontPart : c.backPart)
                             : (normal.z >= 0 ? c.frontPart : c.backPart));
      }
    }
  }
  return raster;
}

}  // namespace weft::synth
