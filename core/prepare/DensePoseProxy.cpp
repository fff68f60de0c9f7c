#include "prepare/DensePoseProxy.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>

#include <array>
#include <cmath>
#include <map>

#include "clip/Clip.h"
#include "common/Error.h"
#include "prepare/SurfaceMetric.h"

namespace weft {

namespace {

constexpr int kParts = 25;
constexpr double kMinPartShare = 0.01;  // parts covering less of the garment are noise
constexpr double kInpaintRadius = 5.0;
constexpr double kSmoothingSigma = 3.0;       // pixels, over the DensePose chart
constexpr double kExtrapolationSigma = 4.0;  // pixels, over what Telea extrapolated

// Least-squares affine map (U, V) -> (x, y): x = a0 U + a1 V + a2, y = a3 U + a4 V + a5.
struct Affine {
  std::array<double, 6> a{};
  bool ok = false;
};

Affine fitAffine(const std::vector<std::array<double, 4>>& samples) {
  Affine fit;
  if (samples.size() < 20) return fit;
  cv::Mat A(static_cast<int>(samples.size()), 3, CV_64F), bx(A.rows, 1, CV_64F), by(A.rows, 1, CV_64F);
  for (int r = 0; r < A.rows; ++r) {
    const auto& s = samples[r];
    A.at<double>(r, 0) = s[0], A.at<double>(r, 1) = s[1], A.at<double>(r, 2) = 1;
    bx.at<double>(r) = s[2], by.at<double>(r) = s[3];
  }
  cv::Mat cx, cy;
  if (!cv::solve(A, bx, cx, cv::DECOMP_SVD) || !cv::solve(A, by, cy, cv::DECOMP_SVD)) return fit;
  for (int k = 0; k < 3; ++k) fit.a[k] = cx.at<double>(k), fit.a[3 + k] = cy.at<double>(k);
  // A degenerate part (all samples on a line) would stretch the chart without bound.
  fit.ok = std::abs(fit.a[0] * fit.a[4] - fit.a[1] * fit.a[3]) > 1e-3;
  return fit;
}

}  // namespace

std::vector<UvMap> densePoseProxy(const Clip& clip, ProxyReport* report) {
  const int n = clip.frameCount(), w = clip.width(), h = clip.height();
  if (clip.layerCount(ClipLayer::DensePose) < n)
    throw Error(clip.folder().string() + ": the DensePose proxy needs densepose/ for every frame");

  // Parts covering the garment on the reference frame, and their affine placement.
  const Image mask0 = clip.mask(0);
  const DensePoseIuv iuv0 = clip.densePose(0);
  std::array<std::vector<std::array<double, 4>>, kParts> samples;
  size_t garment0 = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (mask0.at(x, y) < 0.5f) continue;
      ++garment0;
      const size_t i = iuv0.index(x, y);
      if (iuv0.part[i] > 0) samples[iuv0.part[i]].push_back({iuv0.u[i], iuv0.v[i], x + 0.5, y + 0.5});
    }
  std::array<Affine, kParts> placement;
  ProxyReport found;
  for (int p = 1; p < kParts; ++p) {
    if (samples[p].size() < kMinPartShare * garment0) continue;
    placement[p] = fitAffine(samples[p]);
    if (placement[p].ok) found.parts.push_back(p);
  }
  if (found.parts.empty())
    throw Error(clip.folder().string() + ": no DensePose part covers the garment in frame " +
                std::to_string(clip.frameNumber(0)));

  std::vector<UvMap> maps;
  size_t covered = 0, garment = 0;
  double metricSum = 0, jacobianSum = 0;
  for (int f = 0; f < n; ++f) {
    const Image mask = clip.mask(f);
    const DensePoseIuv iuv = clip.densePose(f);
    cv::Mat u(h, w, CV_32F, cv::Scalar(0)), v(h, w, CV_32F, cv::Scalar(0));
    cv::Mat unknown(h, w, CV_8U, cv::Scalar(255));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t i = iuv.index(x, y);
        const Affine& A = placement[iuv.part[i]];
        if (mask.at(x, y) < 0.5f || !A.ok) continue;
        u.at<float>(y, x) = static_cast<float>(A.a[0] * iuv.u[i] + A.a[1] * iuv.v[i] + A.a[2]);
        v.at<float>(y, x) = static_cast<float>(A.a[3] * iuv.u[i] + A.a[4] * iuv.v[i] + A.a[5]);
        unknown.at<uint8_t>(y, x) = 0;
      }
    // Everything but the chart is unknown, so that only chart pixels feed the extrapolation.
    if (cv::countNonZero(unknown) == w * h)
      throw Error(clip.folder().string() + ": no DensePose part covers the garment in frame " +
                  std::to_string(clip.frameNumber(f)));
    // DensePose stores U and V in 8 bits: a staircase of 1-2 px steps whose finite differences
    // fold the map. A normalised Gaussian over the chart pixels smooths it away.
    cv::Mat known, weight;
    cv::bitwise_not(unknown, known);
    known.convertTo(weight, CV_32F, 1.0 / 255);
    cv::Mat blurredWeight;
    cv::GaussianBlur(weight, blurredWeight, cv::Size(), kSmoothingSigma);
    for (cv::Mat* c : {&u, &v}) {
      cv::Mat blurred;
      cv::GaussianBlur(c->mul(weight), blurred, cv::Size(), kSmoothingSigma);
      cv::divide(blurred, blurredWeight + 1e-6, blurred);
      blurred.copyTo(*c, known);
    }
    // Telea's extrapolation is streaky far from the chart; smooth what it made, within the mask.
    cv::Mat inside(h, w, CV_32F, cv::Scalar(0));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) inside.at<float>(y, x) = mask.at(x, y) >= 0.5f ? 1.0f : 0.0f;
    cv::Mat garmentWeight;
    cv::GaussianBlur(inside, garmentWeight, cv::Size(), kExtrapolationSigma);
    for (cv::Mat* c : {&u, &v}) {
      cv::inpaint(c->clone(), unknown, *c, kInpaintRadius, cv::INPAINT_TELEA);
      cv::Mat blurred;
      cv::GaussianBlur(c->mul(inside), blurred, cv::Size(), kExtrapolationSigma);
      cv::divide(blurred, garmentWeight + 1e-6, blurred);
      blurred.copyTo(*c, unknown);
    }
    UvMap map = Image::make(w, h, 4);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        if (mask.at(x, y) < 0.5f) continue;
        map.at(x, y, 0) = u.at<float>(y, x);
        map.at(x, y, 1) = v.at<float>(y, x);
        map.at(x, y, 3) = 1;
        ++garment;
        covered += unknown.at<uint8_t>(y, x) == 0;
      }
    const Image metric = surfaceMetric(clip.normals(f), clip.settings().normals, mask);
    const float maxStep = seamStep(map);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        float J[4];
        if (metric.at(x, y, 3) == 0 || !uvJacobian(map, x, y, maxStep, J)) continue;
        metricSum += metric.at(x, y, 0) + metric.at(x, y, 2);
        jacobianSum += J[0] * J[0] + J[1] * J[1] + J[2] * J[2] + J[3] * J[3];
      }
    maps.push_back(std::move(map));
  }
  found.scale = jacobianSum > 0 ? std::sqrt(metricSum / jacobianSum) : 1.0;
  size_t positive = 0, negative = 0;
  for (auto& map : maps) {
    const float maxStep = seamStep(map) * static_cast<float>(found.scale);
    for (size_t p = 0; p < static_cast<size_t>(w) * h; ++p) {
      map.pixels[4 * p] *= static_cast<float>(found.scale);
      map.pixels[4 * p + 1] *= static_cast<float>(found.scale);
    }
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        float J[4];
        if (!uvJacobian(map, x, y, maxStep, J)) continue;
        (J[0] * J[3] - J[1] * J[2] >= 0 ? positive : negative)++;
      }
  }
  found.coveredFraction = garment ? static_cast<double>(covered) / garment : 0;
  found.flippedFraction = positive + negative ? std::min(positive, negative) / double(positive + negative) : 0;
  if (report) *report = found;
  return maps;
}

}  // namespace weft
