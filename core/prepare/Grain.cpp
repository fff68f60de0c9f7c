#include "prepare/Grain.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "clip/Clip.h"

namespace weft {

namespace {
constexpr int kBlock = 8;
// The median of the quieter half of 8 x 8 blocks of white noise, as a share of its spread (the
// distribution's 25th percentile; measured on 400 x 400 px of noise of spread 0.01-0.05).
constexpr double kQuieterHalfMedian = 0.91;
// Applied to white noise of spread s, the kernel [1 -2 1; -2 4 -2; 1 -2 1] gives spread 6 s
// (Immerkaer 1996) and removes any plane: what it leaves of a flat block is its noise.
float laplacian(const Image& im, int x, int y, int c) {
  auto v = [&](int dx, int dy) { return im.at(x + dx, y + dy, c); };
  return v(-1, -1) - 2 * v(0, -1) + v(1, -1) - 2 * v(-1, 0) + 4 * v(0, 0) - 2 * v(1, 0) + v(-1, 1) -
         2 * v(0, 1) + v(1, 1);
}

double median(std::vector<double>& v) {
  if (v.empty()) return 0;
  auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}
}  // namespace

std::array<double, 3> measureGrain(const Image& stored, const Image* within) {
  std::array<double, 3> grain{0, 0, 0};
  const int channels = std::min(3, stored.channels);
  const int bw = (stored.width - 2) / kBlock, bh = (stored.height - 2) / kBlock;
  if (bw < 1 || bh < 1 || channels < 1) return grain;
  // Structure: the gradient of the luma blurred enough (sigma 2) that noise hardly moves it.
  cv::Mat luma(stored.height, stored.width, CV_32F), smooth, gx, gy;
  for (int y = 0; y < stored.height; ++y)
    for (int x = 0; x < stored.width; ++x) {
      float sum = 0;
      for (int c = 0; c < channels; ++c) sum += stored.at(x, y, c);
      luma.at<float>(y, x) = sum / channels;
    }
  cv::GaussianBlur(luma, smooth, cv::Size(0, 0), 2.0);
  cv::Sobel(smooth, gx, CV_32F, 1, 0);
  cv::Sobel(smooth, gy, CV_32F, 0, 1);
  struct Block {
    double structure;
    std::array<double, 3> noise;
  };
  std::vector<Block> blocks;
  for (int by = 0; by < bh; ++by)
    for (int bx = 0; bx < bw; ++bx) {
      const int x0 = 1 + bx * kBlock, y0 = 1 + by * kBlock;
      Block b{0, {0, 0, 0}};
      bool clipped = false;  // or outside `within`
      for (int y = y0; y < y0 + kBlock && !clipped; ++y)
        for (int x = x0; x < x0 + kBlock; ++x) {
          b.structure += std::hypot(gx.at<float>(y, x), gy.at<float>(y, x));
          for (int c = 0; c < channels; ++c) {
            const float v = stored.at(x, y, c);
            if (v <= 1.0f / 255 || v >= 254.0f / 255) clipped = true;
            if (within && within->at(x, y) < 0.5f) clipped = true;
            const double r = laplacian(stored, x, y, c) / 6.0;
            b.noise[c] += r * r;
          }
        }
      if (clipped) continue;
      for (double& n : b.noise) n = std::sqrt(n / (kBlock * kBlock));
      blocks.push_back(b);
    }
  if (blocks.empty()) return grain;
  std::sort(blocks.begin(), blocks.end(),
            [](const Block& a, const Block& b) { return a.structure < b.structure; });
  blocks.resize((blocks.size() + 1) / 2);
  // A print finer than the blur looks flat to it but not to the residual: of the flat half, the
  // quieter half.
  auto loudness = [](const Block& b) { return b.noise[0] + b.noise[1] + b.noise[2]; };
  std::sort(blocks.begin(), blocks.end(),
            [&](const Block& a, const Block& b) { return loudness(a) < loudness(b); });
  blocks.resize((blocks.size() + 1) / 2);
  for (int c = 0; c < channels; ++c) {
    std::vector<double> values;
    for (const Block& b : blocks) values.push_back(b.noise[c]);
    grain[c] = median(values) / kQuieterHalfMedian;
  }
  for (int c = channels; c < 3; ++c) grain[c] = grain[0];
  return grain;
}

std::array<double, 3> clipGrain(const Clip& clip) {
  const int n = clip.frameCount(), samples = std::min(5, n);
  std::array<std::vector<double>, 3> values;
  for (int i = 0; i < samples; ++i) {
    const int t = samples == 1 ? 0 : i * (n - 1) / (samples - 1);
    const std::array<double, 3> g = measureGrain(clip.frame(t));
    for (int c = 0; c < 3; ++c) values[c].push_back(g[c]);
  }
  std::array<double, 3> grain{0, 0, 0};
  for (int c = 0; c < 3; ++c) {
    grain[c] = median(values[c]);
    if (grain[c] < kGrainFloor) grain[c] = 0;
  }
  return grain;
}

namespace {
// PCG's output permutation (O'Neill 2014) as a hash: cheap and well mixed in GLSL too.
uint32_t pcgHash(uint32_t v) {
  const uint32_t state = v * 747796405u + 2891336453u;
  const uint32_t word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}
}  // namespace

float grainNoise(uint32_t frame, uint32_t x, uint32_t y, uint32_t channel) {
  const uint32_t h1 = pcgHash(x + pcgHash(y + pcgHash(frame * 4u + channel)));
  const uint32_t h2 = pcgHash(h1);
  // Box-Muller on two uniforms in (0, 1].
  const float u1 = (float(h1 >> 8) + 1.0f) / 16777216.0f, u2 = float(h2 >> 8) / 16777216.0f;
  return std::sqrt(-2.0f * std::log(u1)) * std::cos(6.2831853f * u2);
}

}  // namespace weft
