#include "prepare/Shading.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "common/Error.h"
#include "common/Parallel.h"
#include "prepare/Lighting.h"

namespace weft {

namespace {

constexpr float kLogFloor = 1e-4f;  // luminance below this is black: its log is clamped
constexpr int kMaxTexels = 384;     // the texture-space grid's longer side
constexpr int kPoissonIterations = 800;
constexpr double kBrightShare = 0.05;   // the brightest 5% of shading is scaled to 1
constexpr size_t kScaleSamples = 4096;  // garment pixels per frame kept for the clip-wide scale
constexpr int kScaleFrames = 16;  // frames a single-frame method takes the clip-wide scale from

using lighting::garmentPixels;
using lighting::inGarment;
using lighting::luminance;
using lighting::median;

// ---- single-frame estimates -------------------------------------------------------------------

Image smoothedLuminance(const ShadingFrame& f, bool bilateral) {
  const int w = f.linear.width, h = f.linear.height;
  const double sigma = 0.02 * std::max(w, h);
  cv::Mat lum(h, w, CV_32F), weight(h, w, CV_32F), smooth;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool in = inGarment(f.mask, x, y);
      lum.at<float>(y, x) = in ? luminance(f.linear, x, y) : 0;
      weight.at<float>(y, x) = in ? 1 : 0;
    }
  if (bilateral) {
    // On log luminance, so that the range term compares ratios (shading is multiplicative).
    cv::Mat logLum;
    cv::log(cv::max(lum, kLogFloor), logLum);
    cv::bilateralFilter(logLum, smooth, -1, 0.3, sigma);
    cv::exp(smooth, smooth);
  } else {
    // Normalised by the mask, so that the background does not darken the garment's edge; at a
    // reduced size where the blur is wide (the result is smooth at that scale anyway).
    const int factor = std::max(1, static_cast<int>(sigma / 4));
    const cv::Size small(std::max(1, w / factor), std::max(1, h / factor));
    cv::Mat l, m;
    cv::resize(lum, l, small, 0, 0, cv::INTER_AREA);
    cv::resize(weight, m, small, 0, 0, cv::INTER_AREA);
    cv::GaussianBlur(l, l, cv::Size(), sigma * small.width / w);
    cv::GaussianBlur(m, m, cv::Size(), sigma * small.width / w);
    cv::divide(l, m + 1e-6, smooth);
    if (factor > 1) cv::resize(smooth, smooth, cv::Size(w, h), 0, 0, cv::INTER_LINEAR);
  }
  Image s = Image::make(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (inGarment(f.mask, x, y)) s.at(x, y) = smooth.at<float>(y, x);
  return s;
}

// ---- Weiss in texture space -------------------------------------------------------------------

// One chart of the texture-space grid: texel (i, j) is centred at UV (u0, v0) + (i + 0.5, j + 0.5)
// texel.
struct TexelGrid {
  double u0 = 0, v0 = 0, texel = 1;
  int width = 0, height = 0;

  size_t size() const { return static_cast<size_t>(width) * height; }
  // Bilinear splat weights of a point at (u, v).
  template <typename Add>
  void splat(float u, float v, Add&& add) const {
    const double fu = (u - u0) / texel - 0.5, fv = (v - v0) / texel - 0.5;
    const int i = static_cast<int>(std::floor(fu)), j = static_cast<int>(std::floor(fv));
    const double au = fu - i, av = fv - j;
    for (int q = 0; q < 4; ++q) {
      const int ii = i + (q & 1), jj = j + (q >> 1);
      if (ii < 0 || jj < 0 || ii >= width || jj >= height) continue;
      add(static_cast<size_t>(jj) * width + ii, ((q & 1) ? au : 1 - au) * ((q >> 1) ? av : 1 - av));
    }
  }
};

struct Chart {
  std::array<double, 4> bounds{1e30, 1e30, -1e30, -1e30};  // u min, v min, u max, v max
  TexelGrid grid;
  std::vector<std::vector<float>> dx,
      dy;  // per texel: each frame's log-luminance difference to the next texel
  std::vector<uint8_t> covered;
  std::vector<double> logAlbedo;
};

int chartAt(const ShadingFrame& f, int x, int y) {
  if (!inGarment(f.mask, x, y) || f.uv->at(x, y, 3) < 0.5f) return -1;
  return static_cast<int>(f.uv->at(x, y, 2));
}

// Poisson: minimise sum over edges (A[k+1] - A[k] - g)^2 by conjugate gradients on the edge
// graph's Laplacian (Neumann at the domain's border), started at 0; A is fixed only up to a
// constant, which the clip-wide scale absorbs.
std::vector<double> solvePoisson(const TexelGrid& grid, const std::vector<float>& gx,
                                 const std::vector<float>& gy, const std::vector<uint8_t>& hasX,
                                 const std::vector<uint8_t>& hasY) {
  const size_t texels = grid.size();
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
  return A;
}

}  // namespace

struct ShadingEstimator::State {
  ShadingMethod method;
  std::unique_ptr<lighting::LightColor> light;
  std::vector<float> samples;  // unscaled shading of a subsample of garment pixels, all frames
  float scale = 1;
  bool finished = false;
  // texture-median
  std::map<int, Chart> charts;
  std::vector<float> uvSteps;
  struct TexelSample {
    float u, v, luminance;
    int chart;
  };
  std::vector<TexelSample> texelSamples;

  bool textureSpace() const { return method == ShadingMethod::TextureMedian; }

  Image unscaled(const ShadingFrame& f, Image storage = {}) const {
    if (method == ShadingMethod::Normals) return lighting::fitLighting(f, -1, std::move(storage));
    if (method == ShadingMethod::BlurredLuminance || method == ShadingMethod::Bilateral)
      return smoothedLuminance(f, method == ShadingMethod::Bilateral);
    if (method == ShadingMethod::Constant) {
      Image s = Image::make(f.mask.width, f.mask.height, 1);
      for (size_t p = 0; p < s.pixels.size(); ++p)
        s.pixels[p] = f.mask.pixels[p] >= 0.5f ? 1.0f : 0.0f;
      return s;
    }
    return textureShading(f);
  }

  float logAlbedoAt(const Chart& chart, float u, float v, bool& seen) const {
    double sum = 0, weight = 0;
    chart.grid.splat(u, v, [&](size_t k, double w) {
      if (chart.covered[k]) sum += w * chart.logAlbedo[k], weight += w;
    });
    seen = weight > 0;
    return seen ? static_cast<float>(sum / weight) : 0.0f;
  }

  Image textureShading(const ShadingFrame& f) const {
    Image s = Image::make(f.linear.width, f.linear.height, 1);
    for (int y = 0; y < s.height; ++y)
      for (int x = 0; x < s.width; ++x) {
        const auto chart = charts.find(chartAt(f, x, y));
        if (chart == charts.end()) continue;
        bool seen = false;
        const float logAlbedo =
            logAlbedoAt(chart->second, f.uv->at(x, y, 0), f.uv->at(x, y, 1), seen);
        if (seen) s.at(x, y) = std::max(luminance(f.linear, x, y), kLogFloor) / std::exp(logAlbedo);
      }
    return s;
  }

  // Pass 0: the charts' extent in UV and the maps' typical step.
  void measureCharts(const ShadingFrame& f) {
    for (int y = 0; y < f.uv->height; ++y)
      for (int x = 0; x < f.uv->width; ++x) {
        const int chart = chartAt(f, x, y);
        if (chart < 0) continue;
        auto& b = charts[chart].bounds;
        const float u = f.uv->at(x, y, 0), v = f.uv->at(x, y, 1);
        b[0] = std::min<double>(b[0], u), b[1] = std::min<double>(b[1], v);
        b[2] = std::max<double>(b[2], u), b[3] = std::max<double>(b[3], v);
      }
    uvSteps.push_back(typicalUvStep(*f.uv));
  }

  // Texels of about 1.5 typical UV steps: each frame's pixels then cover their texels without
  // holes, so that neighbouring texels are seen together and the edge graph stays connected.
  void layOutGrids() {
    const double step = std::max(1e-6f, median(uvSteps));
    for (auto& [id, chart] : charts) {
      const auto& b = chart.bounds;
      TexelGrid& grid = chart.grid;
      grid.texel = std::max({1.5 * step, (b[2] - b[0]) / kMaxTexels, (b[3] - b[1]) / kMaxTexels});
      grid.u0 = b[0] - grid.texel, grid.v0 = b[1] - grid.texel;
      grid.width = static_cast<int>((b[2] - b[0]) / grid.texel) + 3;
      grid.height = static_cast<int>((b[3] - b[1]) / grid.texel) + 3;
      chart.dx.assign(grid.size(), {});
      chart.dy.assign(grid.size(), {});
      chart.covered.assign(grid.size(), 0);
    }
  }

  // Pass 1: the frame's log luminance per texel (splatted), then its differences to the next texel.
  void splatFrame(const ShadingFrame& f) {
    if (!charts.empty() && charts.begin()->second.covered.empty()) layOutGrids();
    constexpr double kMinWeight = 0.05;  // a texel needs this much splat weight to count as seen
    for (auto& [id, chart] : charts) {
      const TexelGrid& grid = chart.grid;
      std::vector<double> sum(grid.size(), 0), weight(grid.size(), 0);
      for (int y = 0; y < f.uv->height; ++y)
        for (int x = 0; x < f.uv->width; ++x) {
          if (chartAt(f, x, y) != id) continue;
          const double value = std::log(std::max(luminance(f.linear, x, y), kLogFloor));
          grid.splat(f.uv->at(x, y, 0), f.uv->at(x, y, 1), [&](size_t k, double w) {
            sum[k] += w * value;
            weight[k] += w;
          });
        }
      for (int j = 0; j < grid.height; ++j)
        for (int i = 0; i < grid.width; ++i) {
          const size_t k = static_cast<size_t>(j) * grid.width + i;
          if (weight[k] < kMinWeight) continue;
          chart.covered[k] = 1;
          const double here = sum[k] / weight[k];
          if (i + 1 < grid.width && weight[k + 1] >= kMinWeight)
            chart.dx[k].push_back(static_cast<float>(sum[k + 1] / weight[k + 1] - here));
          if (j + 1 < grid.height && weight[k + grid.width] >= kMinWeight)
            chart.dy[k].push_back(
                static_cast<float>(sum[k + grid.width] / weight[k + grid.width] - here));
        }
    }
    const size_t stride = std::max<size_t>(1, garmentPixels(f.mask) / kScaleSamples);
    size_t k = 0;
    for (int y = 0; y < f.uv->height; ++y)
      for (int x = 0; x < f.uv->width; ++x) {
        const int chart = chartAt(f, x, y);
        if (chart >= 0 && k++ % stride == 0)
          texelSamples.push_back(
              {f.uv->at(x, y, 0), f.uv->at(x, y, 1), luminance(f.linear, x, y), chart});
      }
  }

  // The log-albedo's gradient is the median over time of the frames' differences; edges seen in no
  // frame drop out of the Poisson problem.
  void solveAlbedo() {
    for (auto& [id, chart] : charts) {
      const size_t texels = chart.grid.size();
      std::vector<float> gx(texels, 0), gy(texels, 0);
      std::vector<uint8_t> hasX(texels, 0), hasY(texels, 0);
      for (size_t k = 0; k < texels; ++k) {
        if (!chart.dx[k].empty()) gx[k] = median(chart.dx[k]), hasX[k] = 1;
        if (!chart.dy[k].empty()) gy[k] = median(chart.dy[k]), hasY[k] = 1;
      }
      chart.dx.clear(), chart.dy.clear();
      chart.logAlbedo = solvePoisson(chart.grid, gx, gy, hasX, hasY);
    }
    for (const TexelSample& s : texelSamples) {
      bool seen = false;
      const float logAlbedo = logAlbedoAt(charts.at(s.chart), s.u, s.v, seen);
      if (seen) samples.push_back(std::max(s.luminance, kLogFloor) / std::exp(logAlbedo));
    }
    texelSamples.clear();
  }
};

ShadingEstimator::ShadingEstimator(ShadingMethod method, ShadingColor color,
                                   const std::array<double, 3>& garmentColor)
    : state_(std::make_unique<State>()) {
  if (method == ShadingMethod::Auto)
    throw Error("shading method 'auto' must be resolved for a clip first (shadingMethodFor)");
  state_->method = method;
  state_->light = std::make_unique<lighting::LightColor>(color, garmentColor);
}

ShadingEstimator::~ShadingEstimator() = default;

const std::vector<ShadingMethod>& ShadingEstimator::methods() {
  static const std::vector<ShadingMethod> all{ShadingMethod::Normals, ShadingMethod::TextureMedian,
                                              ShadingMethod::BlurredLuminance,
                                              ShadingMethod::Bilateral, ShadingMethod::Constant};
  return all;
}

bool ShadingEstimator::needsUv() const {
  return state_->textureSpace();
}
bool ShadingEstimator::needsNormals() const {
  return state_->method == ShadingMethod::Normals;
}
int ShadingEstimator::passes() const {
  return state_->textureSpace() ? 2 : 1;
}

std::vector<int> ShadingEstimator::framesToObserve(int frameCount) const {
  const int count = state_->textureSpace() ? frameCount : std::min(frameCount, kScaleFrames);
  std::vector<int> frames;
  for (int k = 0; k < count; ++k)
    frames.push_back(static_cast<int>(static_cast<long>(k) * frameCount / count));
  return frames;
}

void ShadingEstimator::observe(int pass, const ShadingFrame& frame) {
  if (needsUv() && !frame.uv)
    throw Error("shading '" + std::string(nameOf(state_->method)) + "' needs the UV maps");
  if (needsNormals() && !frame.normals)
    throw Error("shading 'normals' needs the clip's normal maps");
  const auto differs = [&](const Image& image) {
    return image.width != frame.linear.width || image.height != frame.linear.height;
  };
  if (differs(frame.mask) || (frame.uv && differs(*frame.uv)) ||
      (frame.normals && differs(*frame.normals)))
    throw Error("shading: a frame's mask, UV map or normals differ from the frame in size");
  if (pass == 0) state_->light->observe(frame);
  if (state_->textureSpace()) {
    if (pass == 0)
      state_->measureCharts(frame);
    else
      state_->splatFrame(frame);
    return;
  }
  const Image s = state_->unscaled(frame);
  for (size_t p : lighting::garmentSample(frame.mask, kScaleSamples))
    state_->samples.push_back(s.pixels[p]);
}

void ShadingEstimator::finish(const ProgressSink& progress) {
  if (state_->textureSpace()) {
    reportProgress(progress, 0.0, "texture-space albedo");
    state_->solveAlbedo();
  }
  std::vector<float>& values = state_->samples;
  if (!values.empty()) {
    const size_t k = static_cast<size_t>((1 - kBrightShare) * (values.size() - 1));
    std::nth_element(values.begin(), values.begin() + k, values.end());
    state_->scale = values[k] > 0 ? 1.0f / values[k] : 1.0f;
  }
  values.clear();
  state_->light->finish();
  state_->finished = true;
  reportProgress(progress, 1.0, "shading ready");
}

Image ShadingEstimator::shading(const ShadingFrame& frame, Image storage) const {
  if (!state_->finished) throw Error("shading: finish() must come before shading()");
  Image s = state_->unscaled(frame, std::move(storage));
  const size_t rowValues = size_t(s.width) * s.channels;
  parallelRows(s.height, [&](int first, int last) {
    for (size_t i = first * rowValues; i < last * rowValues; ++i) s.pixels[i] *= state_->scale;
  });
  return state_->light->apply(std::move(s), frame);
}

const std::array<double, 3>& ShadingEstimator::lightColor() const {
  return state_->light->mean();
}

std::vector<Image> estimateShading(const std::vector<Image>& linearFrames,
                                   const std::vector<Image>& masks, const std::vector<UvMap>& uv,
                                   const std::vector<Image>& normals, ShadingMethod method,
                                   const ProgressSink& progress) {
  ShadingEstimator estimator(method);
  const size_t n = linearFrames.size();
  if (masks.size() != n || (estimator.needsUv() && uv.size() != n) ||
      (estimator.needsNormals() && normals.size() != n))
    throw Error("shading: frames, masks, UV maps and normals differ in number");
  auto frame = [&](size_t t) {
    return ShadingFrame{linearFrames[t], masks[t], uv.empty() ? nullptr : &uv[t],
                        normals.empty() ? nullptr : &normals[t]};
  };
  const std::vector<int> observed = estimator.framesToObserve(static_cast<int>(n));
  for (int pass = 0; pass < estimator.passes(); ++pass)
    for (int t : observed) estimator.observe(pass, frame(t));
  estimator.finish(nullptr);
  std::vector<Image> shading(n);
  parallelFor(
      static_cast<int>(n), [&](int t) { shading[t] = estimator.shading(frame(t)); },
      [&](int done) { reportProgress(progress, double(done) / n, "shading"); });
  return shading;
}

double shadingError(const std::vector<Image>& estimate, const std::vector<Image>& truth,
                    const std::vector<Image>& masks) {
  double st = 0, ss = 0;
  for (size_t t = 0; t < estimate.size(); ++t)
    for (size_t p = 0; p < estimate[t].pixels.size(); ++p)
      if (masks[t].pixels[p] >= 0.5f)
        st += estimate[t].pixels[p] * truth[t].pixels[p],
            ss += estimate[t].pixels[p] * estimate[t].pixels[p];
  const double scale = ss > 0 ? st / ss : 1;
  double sum = 0;
  size_t count = 0;
  for (size_t t = 0; t < estimate.size(); ++t)
    for (size_t p = 0; p < estimate[t].pixels.size(); ++p)
      if (masks[t].pixels[p] >= 0.5f)
        sum += std::abs(scale * estimate[t].pixels[p] - truth[t].pixels[p]), ++count;
  return count ? sum / count : 0;
}

}  // namespace weft
