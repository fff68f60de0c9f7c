#include "retexture/Shading.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "common/Error.h"

namespace weft {

namespace {

constexpr float kLogFloor = 1e-4f;     // luminance below this is black: its log is clamped
constexpr int kMaxTexels = 384;        // the texture-space grid's longer side
constexpr int kPoissonIterations = 800;
constexpr double kBrightShare = 0.05;  // the brightest 5% of shading is scaled to 1

float luminance(const Image& linear, int x, int y) {
  return 0.2126f * linear.at(x, y, 0) + 0.7152f * linear.at(x, y, 1) + 0.0722f * linear.at(x, y, 2);
}

bool inside(const Image& mask, int x, int y) { return mask.at(x, y) >= 0.5f; }

// Scales the shading so that its brightest kBrightShare of garment pixels sit at 1.
void normalise(std::vector<Image>& shading, const std::vector<Image>& masks) {
  std::vector<float> values;
  for (size_t t = 0; t < shading.size(); ++t)
    for (size_t p = 0; p < shading[t].pixels.size(); ++p)
      if (masks[t].pixels[p] >= 0.5f) values.push_back(shading[t].pixels[p]);
  if (values.empty()) return;
  const size_t k = static_cast<size_t>((1 - kBrightShare) * (values.size() - 1));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  const float scale = values[k] > 0 ? 1.0f / values[k] : 1.0f;
  for (Image& s : shading)
    for (float& v : s.pixels) v *= scale;
}

std::vector<Image> smoothedLuminance(const std::vector<Image>& frames, const std::vector<Image>& masks, bool bilateral) {
  std::vector<Image> out;
  for (size_t t = 0; t < frames.size(); ++t) {
    const Image& f = frames[t];
    const int w = f.width, h = f.height;
    const double sigma = 0.02 * std::max(w, h);
    cv::Mat lum(h, w, CV_32F), weight(h, w, CV_32F), smooth;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const bool in = inside(masks[t], x, y);
        lum.at<float>(y, x) = in ? luminance(f, x, y) : 0;
        weight.at<float>(y, x) = in ? 1 : 0;
      }
    if (bilateral) {
      // On log luminance, so that the range term compares ratios (shading is multiplicative).
      cv::Mat logLum;
      cv::log(cv::max(lum, kLogFloor), logLum);
      cv::bilateralFilter(logLum, smooth, -1, 0.3, sigma);
      cv::exp(smooth, smooth);
    } else {
      // Normalised by the mask, so that the background does not darken the garment's edge.
      cv::Mat blurred, blurredWeight;
      cv::GaussianBlur(lum, blurred, cv::Size(), sigma);
      cv::GaussianBlur(weight, blurredWeight, cv::Size(), sigma);
      cv::divide(blurred, blurredWeight + 1e-6, smooth);
    }
    Image s = Image::make(w, h, 1);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (inside(masks[t], x, y)) s.at(x, y) = smooth.at<float>(y, x);
    out.push_back(std::move(s));
  }
  return out;
}

// One chart of the texture-space grid: texel (i, j) is centred at UV (u0, v0) + (i + 0.5, j + 0.5) texel.
struct TexelGrid {
  double u0 = 0, v0 = 0, texel = 1;
  int width = 0, height = 0;
};

float median(std::vector<float>& values) {
  const size_t k = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

// Weiss in texture space, one chart at a time.
std::vector<Image> textureMedianShading(const std::vector<Image>& frames, const std::vector<Image>& masks,
                                        const std::vector<UvMap>& uv, const ProgressSink& progress) {
  const size_t n = frames.size();
  std::vector<Image> shading;
  for (size_t t = 0; t < n; ++t) shading.push_back(Image::make(frames[t].width, frames[t].height, 1));
  // The charts and their UV bounds.
  std::map<int, std::array<double, 4>> bounds;
  for (size_t t = 0; t < n; ++t)
    for (int y = 0; y < uv[t].height; ++y)
      for (int x = 0; x < uv[t].width; ++x) {
        if (!inside(masks[t], x, y) || uv[t].at(x, y, 3) < 0.5f) continue;
        auto [it, fresh] = bounds.try_emplace(static_cast<int>(uv[t].at(x, y, 2)), std::array<double, 4>{1e30, 1e30, -1e30, -1e30});
        auto& b = it->second;
        b[0] = std::min<double>(b[0], uv[t].at(x, y, 0)), b[1] = std::min<double>(b[1], uv[t].at(x, y, 1));
        b[2] = std::max<double>(b[2], uv[t].at(x, y, 0)), b[3] = std::max<double>(b[3], uv[t].at(x, y, 1));
      }
  // Texels of about 1.5 typical UV steps: each frame's pixels then cover their texels without
  // holes, so that neighbouring texels are seen together and the edge graph stays connected.
  std::vector<float> steps;
  for (const UvMap& map : uv) steps.push_back(typicalUvStep(map));
  const double step = std::max(1e-6f, median(steps));
  int chartsDone = 0;
  for (const auto& [chart, b] : bounds) {
    TexelGrid grid;
    grid.texel = std::max({1.5 * step, (b[2] - b[0]) / kMaxTexels, (b[3] - b[1]) / kMaxTexels});
    grid.u0 = b[0] - grid.texel, grid.v0 = b[1] - grid.texel;
    grid.width = static_cast<int>((b[2] - b[0]) / grid.texel) + 3;
    grid.height = static_cast<int>((b[3] - b[1]) / grid.texel) + 3;
    const size_t texels = static_cast<size_t>(grid.width) * grid.height;
    // Bilinear splat weights of a pixel at (u, v): texel centres at u0 + (i + 0.5) texel.
    auto splat = [&](float u, float v, auto&& add) {
      const double fu = (u - grid.u0) / grid.texel - 0.5, fv = (v - grid.v0) / grid.texel - 0.5;
      const int i = static_cast<int>(std::floor(fu)), j = static_cast<int>(std::floor(fv));
      const double au = fu - i, av = fv - j;
      for (int q = 0; q < 4; ++q) {
        const int ii = i + (q & 1), jj = j + (q >> 1);
        if (ii < 0 || jj < 0 || ii >= grid.width || jj >= grid.height) continue;
        add(static_cast<size_t>(jj) * grid.width + ii, ((q & 1) ? au : 1 - au) * ((q >> 1) ? av : 1 - av));
      }
    };
    auto onChart = [&](size_t t, int x, int y) {
      return inside(masks[t], x, y) && uv[t].at(x, y, 3) > 0.5f && static_cast<int>(uv[t].at(x, y, 2)) == chart;
    };
    // Per frame: log luminance per texel (splatted), then its differences to the next texel.
    std::vector<std::vector<float>> dx(texels), dy(texels);
    std::vector<uint8_t> covered(texels, 0);
    constexpr double kMinWeight = 0.05;  // a texel needs this much splat weight to count as seen
    for (size_t t = 0; t < n; ++t) {
      std::vector<double> sum(texels, 0), weight(texels, 0);
      for (int y = 0; y < uv[t].height; ++y)
        for (int x = 0; x < uv[t].width; ++x) {
          if (!onChart(t, x, y)) continue;
          const double value = std::log(std::max(luminance(frames[t], x, y), kLogFloor));
          splat(uv[t].at(x, y, 0), uv[t].at(x, y, 1), [&](size_t k, double w) {
            sum[k] += w * value;
            weight[k] += w;
          });
        }
      for (int j = 0; j < grid.height; ++j)
        for (int i = 0; i < grid.width; ++i) {
          const size_t k = static_cast<size_t>(j) * grid.width + i;
          if (weight[k] < kMinWeight) continue;
          covered[k] = 1;
          const double here = sum[k] / weight[k];
          if (i + 1 < grid.width && weight[k + 1] >= kMinWeight) dx[k].push_back(float(sum[k + 1] / weight[k + 1] - here));
          if (j + 1 < grid.height && weight[k + grid.width] >= kMinWeight)
            dy[k].push_back(float(sum[k + grid.width] / weight[k + grid.width] - here));
        }
    }
    // The log-albedo's gradient: the median over time; edges seen in no frame drop out.
    std::vector<float> gx(texels, 0), gy(texels, 0);
    std::vector<uint8_t> hasX(texels, 0), hasY(texels, 0);
    for (size_t k = 0; k < texels; ++k) {
      if (!dx[k].empty()) gx[k] = median(dx[k]), hasX[k] = 1;
      if (!dy[k].empty()) gy[k] = median(dy[k]), hasY[k] = 1;
    }
    // Poisson: minimise sum over edges (A[k+1] - A[k] - g)^2 by conjugate gradients on the
    // edge graph's Laplacian (Neumann at the domain's border), started at 0; A is fixed only up to
    // a constant, which the normalisation of the shading absorbs.
    std::vector<double> A(texels, 0), r(texels, 0), p, Ap(texels, 0);
    auto applyLaplacian = [&](const std::vector<double>& v, std::vector<double>& out) {
      std::fill(out.begin(), out.end(), 0.0);
      for (size_t k = 0; k < texels; ++k) {
        if (hasX[k]) {
          const double d = v[k + 1] - v[k];
          out[k] -= d, out[k + 1] += d;
        }
        if (hasY[k]) {
          const double d = v[k + grid.width] - v[k];
          out[k] -= d, out[k + grid.width] += d;
        }
      }
    };
    for (size_t k = 0; k < texels; ++k) {  // r = b - L A with A = 0: b = divergence of g
      if (hasX[k]) r[k] -= gx[k], r[k + 1] += gx[k];
      if (hasY[k]) r[k] -= gy[k], r[k + grid.width] += gy[k];
    }
    p = r;
    double rr = 0;
    for (double v : r) rr += v * v;
    for (int it = 0; it < kPoissonIterations && rr > 1e-12; ++it) {
      applyLaplacian(p, Ap);
      double pAp = 0;
      for (size_t k = 0; k < texels; ++k) pAp += p[k] * Ap[k];
      if (pAp <= 0) break;
      const double alpha = rr / pAp;
      double next = 0;
      for (size_t k = 0; k < texels; ++k) {
        A[k] += alpha * p[k];
        r[k] -= alpha * Ap[k];
        next += r[k] * r[k];
      }
      for (size_t k = 0; k < texels; ++k) p[k] = r[k] + (next / rr) * p[k];
      rr = next;
    }
    // Each frame's shading: luminance / albedo at g(x), the albedo interpolated from seen texels.
    for (size_t t = 0; t < n; ++t)
      for (int y = 0; y < uv[t].height; ++y)
        for (int x = 0; x < uv[t].width; ++x) {
          if (!onChart(t, x, y)) continue;
          double logAlbedo = 0, weight = 0;
          splat(uv[t].at(x, y, 0), uv[t].at(x, y, 1), [&](size_t k, double w) {
            if (covered[k]) logAlbedo += w * A[k], weight += w;
          });
          if (weight <= 0) continue;
          shading[t].at(x, y) =
              std::max(luminance(frames[t], x, y), kLogFloor) / static_cast<float>(std::exp(logAlbedo / weight));
        }
    reportProgress(progress, double(++chartsDone) / bounds.size(), "texture-space shading");
  }
  return shading;
}

}  // namespace

std::vector<Image> estimateShading(const std::vector<Image>& linearFrames, const std::vector<Image>& masks,
                                   const std::vector<UvMap>& uv, const std::string& method,
                                   const ProgressSink& progress) {
  if (masks.size() != linearFrames.size() || (method == "texture-median" && uv.size() != linearFrames.size()))
    throw Error("shading: frames, masks and UV maps differ in number");
  std::vector<Image> shading;
  if (method == "texture-median") {
    shading = textureMedianShading(linearFrames, masks, uv, progress);
  } else if (method == "bilateral" || method == "blurred-luminance") {
    shading = smoothedLuminance(linearFrames, masks, method == "bilateral");
  } else if (method == "constant") {
    for (size_t t = 0; t < masks.size(); ++t) {
      Image s = Image::make(masks[t].width, masks[t].height, 1);
      for (size_t p = 0; p < s.pixels.size(); ++p) s.pixels[p] = masks[t].pixels[p] >= 0.5f ? 1.0f : 0.0f;
      shading.push_back(std::move(s));
    }
  } else {
    throw Error("shading method '" + method + "' is unknown (use texture-median, bilateral, blurred-luminance or constant)");
  }
  normalise(shading, masks);
  return shading;
}

double shadingError(const std::vector<Image>& estimate, const std::vector<Image>& truth,
                    const std::vector<Image>& masks) {
  double st = 0, ss = 0;
  for (size_t t = 0; t < estimate.size(); ++t)
    for (size_t p = 0; p < estimate[t].pixels.size(); ++p)
      if (masks[t].pixels[p] >= 0.5f) st += estimate[t].pixels[p] * truth[t].pixels[p], ss += estimate[t].pixels[p] * estimate[t].pixels[p];
  const double scale = ss > 0 ? st / ss : 1;
  double sum = 0;
  size_t count = 0;
  for (size_t t = 0; t < estimate.size(); ++t)
    for (size_t p = 0; p < estimate[t].pixels.size(); ++p)
      if (masks[t].pixels[p] >= 0.5f) sum += std::abs(scale * estimate[t].pixels[p] - truth[t].pixels[p]), ++count;
  return count ? sum / count : 0;
}

}  // namespace weft
