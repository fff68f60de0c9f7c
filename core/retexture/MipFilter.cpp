#include "retexture/MipFilter.h"

#include <algorithm>
#include <cmath>

#include "common/Error.h"

namespace weft {

namespace {
constexpr float kHalfPi = 1.57079632679489661923f;

// Texel x of a row (or column) n texels long, wrapped; false where it is outside a black border.
inline bool wrapTexel(TextureWrap wrap, int& x, int n) {
  if (x >= 0 && x < n) return true;  // most texels: no wrap to pay for
  switch (wrap) {
    case TextureWrap::Periodic:
      x %= n;
      if (x < 0) x += n;
      return true;
    case TextureWrap::Clamp:
      x = std::clamp(x, 0, n - 1);
      return true;
    case TextureWrap::Black:
      return x >= 0 && x < n;
  }
  return false;
}

// Texels a and a + 1 of a row n texels long, wrapped (wrapTexel). A fabric spans many repeats of
// its texture, so most periodic pairs wrap: the second follows from the first, with one division.
inline void wrapPair(TextureWrap wrap, int& a, int& b, int n, bool& inA, bool& inB) {
  if (wrap == TextureWrap::Periodic && !(a >= 0 && b < n)) {
    a %= n;
    if (a < 0) a += n;
    b = a + 1 == n ? 0 : a + 1;
    inA = inB = true;
    return;
  }
  inA = wrapTexel(wrap, a, n);
  inB = wrapTexel(wrap, b, n);
}

// Adds weight times the bilinear interpolation of `level` at (s, t) (0-1 across it) to sum.
inline void addBilinear(const Image& level, TextureWrap wrap, float s, float t, float weight,
                        float sum[4]) {
  float x = s * float(level.width) - 0.5f, y = t * float(level.height) - 0.5f;
  // Beyond 2^30 texels a float no longer tells texels apart (and an int would overflow): far
  // positions are brought back within the image's repeats or to its edge first.
  constexpr float kFar = 1073741824.0f;
  const bool periodic = wrap == TextureWrap::Periodic;
  if (!(std::abs(x) < kFar))
    x = periodic ? std::fmod(x, float(level.width)) : std::copysign(kFar, x);
  if (!(std::abs(y) < kFar))
    y = periodic ? std::fmod(y, float(level.height)) : std::copysign(kFar, y);
  const float fx = std::floor(x), fy = std::floor(y);
  const float ax = x - fx, ay = y - fy;
  int x0 = int(fx), x1 = x0 + 1, y0 = int(fy), y1 = y0 + 1;
  bool in[4];
  wrapPair(wrap, x0, x1, level.width, in[0], in[1]);
  wrapPair(wrap, y0, y1, level.height, in[2], in[3]);
  static constexpr float kZero[4] = {0, 0, 0, 0};
  const auto texel = [&](bool valid, int tx, int ty) {
    return valid ? &level.pixels[(size_t(ty) * level.width + tx) * 4] : kZero;
  };
  const float *a = texel(in[0] && in[2], x0, y0), *b = texel(in[1] && in[2], x1, y0),
              *c = texel(in[0] && in[3], x0, y1), *d = texel(in[1] && in[3], x1, y1);
  for (int k = 0; k < 4; ++k) {
    const float top = (1 - ax) * a[k] + ax * b[k], bottom = (1 - ax) * c[k] + ax * d[k];
    sum[k] += weight * ((1 - ay) * top + ay * bottom);
  }
}
}  // namespace

MipFilter::MipFilter(std::vector<Image> levels) : levels_(std::move(levels)) {
  if (levels_.empty()) throw Error("a MIP-mapped texture needs at least one level");
  for (const Image& level : levels_)
    if (level.channels != 4 || level.width < 1 || level.height < 1)
      throw Error("a MIP level must be RGBA and not empty");
}

void MipFilter::lookup(TextureWrap wrap, float s, float t, float dsdx, float dtdx, float dsdy,
                       float dtdy, float rgba[4]) const {
  std::fill(rgba, rgba + 4, 0.0f);
  if (!std::isfinite(s) || !std::isfinite(t)) return;  // no position: nothing to show
  if (!std::isfinite(dsdx + dtdx + dsdy + dtdy)) dsdx = dtdx = dsdy = dtdy = 0;  // a point
  // A footprint with no extent in a direction gets a tiny one there, as OIIO gives it.
  constexpr float eps = 1e-8f, eps2 = eps * eps;
  const float dx2 = dsdx * dsdx + dtdx * dtdx, dy2 = dsdy * dsdy + dtdy * dtdy;
  if (dx2 < eps2 && dy2 < eps2) {
    dsdx = eps, dtdx = 0, dsdy = 0, dtdy = eps;
  } else if (dx2 < eps2) {
    const float k = eps / std::sqrt(dy2);
    dsdx = dtdy * k, dtdx = -dsdy * k;
  } else if (dy2 < eps2) {
    const float k = eps / std::sqrt(dx2);
    dsdy = -dtdx * k, dtdy = dsdx * k;
  }
  // The footprint's ellipse: its axes' lengths (in double where OIIO takes them so, so that the
  // same levels and probe counts come out) and the major axis's direction.
  const double A = dtdx * dtdx + dtdy * dtdy, B = -2.0 * (dsdx * dtdx + dsdy * dtdy),
               C = dsdx * dsdx + dsdy * dsdy;
  const double root = std::sqrt((A - C) * (A - C) + B * B);
  float major = std::min(std::sqrt(std::max(0.0f, float((A + C + root) * 0.5))), 1000.0f),
        minor = std::min(std::sqrt(std::max(0.0f, float((A + C - root) * 0.5))), 1000.0f);
  float aspect = minor > 0 ? std::max(1.0f, major / minor) : 1e6f;

  // The finest level on which the minor axis is at most a texel, blended with the one before.
  const int n = static_cast<int>(levels_.size());
  int level[2] = {n - 1, n - 1};
  float levelWeight[2] = {1, 0};
  for (int m = 0; m < n; ++m) {
    const float width = minor * float(std::min(levels_[m].width, levels_[m].height));
    if (width <= 1.0f) {
      const float blend = std::clamp(2.0f * width - 1.0f, 0.0f, 1.0f);
      if (m == 0) {
        level[0] = level[1] = 0;
        levelWeight[0] = 1, levelWeight[1] = 0;
        // Finer than the finest texel: the probes need not be closer than half of one.
        const float finest = float(std::max(levels_[0].width, levels_[0].height));
        if (minor * finest < 0.5f) aspect = std::clamp(major * finest * 2.0f, 1.0f, 32.0f);
      } else {
        level[0] = m - 1, level[1] = m;
        levelWeight[0] = 1 - blend, levelWeight[1] = blend;
      }
      break;
    }
  }

  // Probes along the major axis, Gaussian-weighted when there are more than two.
  constexpr int kMaxProbes = 64;
  const int probes = std::clamp(int(2.0f * aspect - 1.0f), 1, kMaxProbes);
  const float span = 2.0f * (major - minor);
  float position[kMaxProbes], weight[kMaxProbes], ds = 0, dt = 0;
  if (probes == 1) {  // the centre alone (most lookups): the axis's direction is not needed
    position[0] = 0, weight[0] = 1;
  } else {
    const float theta = std::atan2(float(B), float(A - C)) * 0.5f + kHalfPi;
    ds = std::cos(theta) * span * 0.5f, dt = std::sin(theta) * span * 0.5f;
  }
  if (probes == 2) {
    position[0] = -0.5f, position[1] = 0.5f, weight[0] = weight[1] = 0.5f;
  } else if (probes > 2) {
    const float scale = major / span, step = 1.0f / float(probes);
    float total = 0;
    for (int i = 0; i < probes; ++i) {
      position[i] = 2.0f * (float(i) + 0.5f) * step - 1.0f;
      const float x = position[i] * scale;
      total += weight[i] = std::exp(-2.0f * x * x);
    }
    for (int i = 0; i < probes; ++i) weight[i] /= total;
  }

  for (int l = 0; l < 2; ++l) {
    if (levelWeight[l] == 0) continue;
    float sum[4] = {0, 0, 0, 0};
    for (int i = 0; i < probes; ++i)
      addBilinear(levels_[level[l]], wrap, s + position[i] * ds, t + position[i] * dt, weight[i],
                  sum);
    for (int k = 0; k < 4; ++k) rgba[k] += levelWeight[l] * sum[k];
  }
}

}  // namespace weft
