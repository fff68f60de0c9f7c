#include "prepare/FlowProxy.h"

#include <Eigen/Sparse>
#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "common/Inpaint.h"

namespace weft {

namespace {
bool sampleProxy(const Image& proxy, const Image& mask, float px, float py, float out[2]) {
  const int x0 = static_cast<int>(std::floor(px)), y0 = static_cast<int>(std::floor(py));
  const float ax = px - x0, ay = py - y0;
  out[0] = out[1] = 0;
  float total = 0;
  for (int k = 0; k < 4; ++k) {
    const int x = x0 + (k & 1), y = y0 + (k >> 1);
    if (x < 0 || y < 0 || x >= proxy.width || y >= proxy.height || mask.at(x, y) < 0.5f) continue;
    const float w = ((k & 1) ? ax : 1 - ax) * ((k >> 1) ? ay : 1 - ay);
    out[0] += w * proxy.at(x, y, 0), out[1] += w * proxy.at(x, y, 1);
    total += w;
  }
  if (total < 1e-4f) return false;
  out[0] /= total, out[1] /= total;
  return true;
}

constexpr double kCarriedSmoothingShare = 0.04;  // of the working grid, as the DensePose proxy's

}  // namespace

// Without DensePose: frame 0's pixel positions, carried to later frames along the flow. Cloth
// the flow cannot follow (it came into view, or the flow failed there) continues its neighbours'
// displacement (Telea), instead of restarting at its own position, which would tear the map.
void identityProxy(PreparedClip& p) {
  const int w = p.crop.size;
  for (size_t t = 0; t < p.frames.size(); ++t) {
    Image proxy = Image::make(w, w, 2);
    cv::Mat dx(w, w, CV_32F, cv::Scalar(0)), dy(w, w, CV_32F, cv::Scalar(0)),
        unknown(w, w, CV_8U, cv::Scalar(0));
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) {
        if (p.frames[t].mask.at(x, y) < 0.5f) continue;
        float uv[2] = {x + 0.5f, y + 0.5f};
        if (t > 0) {
          // The cloth at x was at x + backward flow(x) in the previous frame.
          // Under a holdout the flow is the occluder's: the cloth there continues its neighbours.
          const Image& b = p.frames[t].backFlow;
          const Image& holdout = p.frames[t].holdout;
          if ((!holdout.empty() && holdout.at(x, y) >= 0.5f) ||
              !sampleProxy(p.frames[t - 1].proxy, p.frames[t - 1].mask, x + b.at(x, y, 0),
                           y + b.at(x, y, 1), uv)) {
            unknown.at<uint8_t>(y, x) = 255;
            continue;
          }
        }
        dx.at<float>(y, x) = uv[0] - (x + 0.5f), dy.at<float>(y, x) = uv[1] - (y + 0.5f);
      }
    if (cv::countNonZero(unknown) > 0) {
      inpaintTelea(dx.clone(), unknown, dx, 5);
      inpaintTelea(dy.clone(), unknown, dy, 5);
    }
    if (t > 0) {
      // Each frame's flow error would otherwise add up into a random walk that crumples the map
      // within tens of frames: the carried displacement is smoothed over the garment every frame
      // (normalised, so the edge does not pull towards zero), keeping the cloth's smooth motion.
      cv::Mat inside(w, w, CV_32F, cv::Scalar(0)), weight;
      for (int y = 0; y < w; ++y)
        for (int x = 0; x < w; ++x)
          inside.at<float>(y, x) = p.frames[t].mask.at(x, y) >= 0.5f ? 1.0f : 0.0f;
      const double sigma = kCarriedSmoothingShare * w;
      cv::GaussianBlur(inside, weight, cv::Size(), sigma);
      for (cv::Mat* d : {&dx, &dy}) {
        cv::Mat blurred;
        cv::GaussianBlur(d->mul(inside), blurred, cv::Size(), sigma);
        *d = blurred / cv::max(weight, 1e-6);
      }
    }
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x)
        if (p.frames[t].mask.at(x, y) >= 0.5f)
          proxy.at(x, y, 0) = x + 0.5f + dx.at<float>(y, x),
                         proxy.at(x, y, 1) = y + 0.5f + dy.at<float>(y, x);
    p.frames[t].proxy = proxy;
  }
}

// Linear in (angle, shift) for small angles; a few rounds take care of the rest.
void trackProxyAlongFlow(PreparedClip& p, double weightTmp, double weightProx) {
  const int n = static_cast<int>(p.frames.size()), w = p.crop.size;
  if (n < 2 || weightTmp <= 0 || weightProx <= 0) return;
  double cx = 0, cy = 0, count = 0;
  for (const auto& f : p.frames)
    for (int i = 0; i < w * w; ++i)
      if (f.mask.pixels[i] >= 0.5f)
        cx += f.proxy.pixels[2 * i], cy += f.proxy.pixels[2 * i + 1], ++count;
  if (count == 0) return;
  cx /= count, cy /= count;
  std::vector<Image> before;
  for (const auto& f : p.frames) before.push_back(f.proxy);
  for (int round = 0; round < 3; ++round) {
    // Normal equations of the weighted least squares in q = (angle, shift x, shift y) per frame.
    // A frame's terms tie it to the next alone: the system is block-tridiagonal, summed a 6x6
    // block (frames t and t + 1) at a time and solved sparse, in time linear in the frames.
    std::vector<Eigen::Triplet<double>> entries;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(3 * n);
    struct Term {
      int frame;          // 0: frame t, 1: frame t + 1
      double u, v, sign;  // the proxy value it moves, and whether it adds or subtracts
    };
    double block[6][6], blockRhs[6];
    // Adds weight * |r0 + sum of the terms' motions|^2.
    auto add = [&](double weight, double r0x, double r0y, std::initializer_list<Term> terms) {
      for (const Term& a : terms) {
        const double ga[2][3] = {{-a.v * a.sign, a.sign, 0}, {a.u * a.sign, 0, a.sign}};
        for (int i = 0; i < 3; ++i) {
          blockRhs[3 * a.frame + i] -= weight * (ga[0][i] * r0x + ga[1][i] * r0y);
          for (const Term& b : terms) {
            const double gb[2][3] = {{-b.v * b.sign, b.sign, 0}, {b.u * b.sign, 0, b.sign}};
            for (int j = 0; j < 3; ++j)
              block[3 * a.frame + i][3 * b.frame + j] +=
                  weight * (ga[0][i] * gb[0][j] + ga[1][i] * gb[1][j]);
          }
        }
      }
    };
    for (int t = 0; t < n; ++t) {
      const PreparedFrame& f = p.frames[t];
      std::fill(&block[0][0], &block[0][0] + 36, 0.0);
      std::fill(blockRhs, blockRhs + 6, 0.0);
      // Pairs of this frame's proxy value and the next frame's along the flow, both centred.
      std::vector<std::array<double, 4>> links;
      size_t pixels = 0;
      for (int y = 0; y < w; ++y)
        for (int x = 0; x < w; ++x) {
          if (f.mask.at(x, y) < 0.5f) continue;
          ++pixels;
          if (t + 1 >= n || f.flowValid.at(x, y) < 0.5f) continue;
          float next[2];
          const PreparedFrame& g = p.frames[t + 1];
          if (!sampleProxy(g.proxy, g.mask, x + f.flow.at(x, y, 0), y + f.flow.at(x, y, 1), next))
            continue;
          links.push_back(
              {f.proxy.at(x, y, 0) - cx, f.proxy.at(x, y, 1) - cy, next[0] - cx, next[1] - cy});
        }
      for (int y = 0; y < w; ++y)
        for (int x = 0; x < w; ++x)
          if (f.mask.at(x, y) >= 0.5f)
            add(weightProx / pixels, 0, 0,
                {{0, f.proxy.at(x, y, 0) - cx, f.proxy.at(x, y, 1) - cy, 1}});
      for (const auto& l : links)
        add(weightTmp / links.size(), l[0] - l[2], l[1] - l[3],
            {{0, l[0], l[1], 1}, {1, l[2], l[3], -1}});
      const int frames = t + 1 < n ? 2 : 1;
      for (int i = 0; i < 3 * frames; ++i) {
        rhs[3 * t + i] += blockRhs[i];
        for (int j = 0; j < 3 * frames; ++j)
          if (block[i][j] != 0) entries.emplace_back(3 * t + i, 3 * t + j, block[i][j]);
      }
    }
    Eigen::SparseMatrix<double> A(3 * n, 3 * n);
    A.setFromTriplets(entries.begin(), entries.end());  // the blocks' overlaps summed
    const Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> cholesky(A);
    if (cholesky.info() != Eigen::Success) return;
    const Eigen::VectorXd q = cholesky.solve(rhs);
    for (int t = 0; t < n; ++t) {
      const double angle = q[3 * t], c = std::cos(angle), s = std::sin(angle);
      const double tx = q[3 * t + 1], ty = q[3 * t + 2];
      Image& proxy = p.frames[t].proxy;
      for (int i = 0; i < w * w; ++i) {
        const double u = proxy.pixels[2 * i] - cx, v = proxy.pixels[2 * i + 1] - cy;
        proxy.pixels[2 * i] = static_cast<float>(cx + c * u - s * v + tx);
        proxy.pixels[2 * i + 1] = static_cast<float>(cy + s * u + c * v + ty);
      }
    }
  }
  double moved = 0;
  for (int t = 0; t < n; ++t)
    for (int i = 0; i < w * w; ++i)
      if (p.frames[t].mask.pixels[i] >= 0.5f)
        moved += std::hypot(p.frames[t].proxy.pixels[2 * i] - before[t].pixels[2 * i],
                            p.frames[t].proxy.pixels[2 * i + 1] - before[t].pixels[2 * i + 1]);
  p.report.proxyFlowShift = moved / count;
}

}  // namespace weft
