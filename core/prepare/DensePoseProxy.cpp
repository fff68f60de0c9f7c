#include "prepare/DensePoseProxy.h"

#include <array>
#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>

#include "clip/Clip.h"
#include "common/Error.h"
#include "common/Inpaint.h"
#include "common/Parallel.h"
#include "prepare/SurfaceMetric.h"

namespace weft {

namespace {

constexpr int kParts = 25;
constexpr double kMinPartShare = 0.01;  // parts covering less of the garment are noise
constexpr double kInpaintRadius = 5.0;
constexpr int kFoldRepairPasses = 30;
// Smoothing widths as shares of the frame's larger side: DensePose's 8-bit U, V quantise each part
// into steps whose size in pixels grows with the resolution (measured: 4% removed the T-shirt's
// sleeve wiggles at 256 px, where 3 px left an L_geo of 24).
constexpr double kSmoothingShare = 0.04;      // over the DensePose chart
constexpr double kExtrapolationShare = 0.03;  // over what Telea extrapolated

// Least-squares affine map (U, V) -> (x, y): x = a0 U + a1 V + a2, y = a3 U + a4 V + a5.
struct Affine {
  std::array<double, 6> a{};
  bool ok = false;
};

Affine fitAffine(const std::vector<std::array<double, 4>>& samples) {
  Affine fit;
  if (samples.size() < 20) return fit;
  cv::Mat A(static_cast<int>(samples.size()), 3, CV_64F), bx(A.rows, 1, CV_64F),
      by(A.rows, 1, CV_64F);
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

// Least-squares affine map of the frame's chart, pixel (x, y) -> (u, v).
Affine fitChartAffine(const cv::Mat& u, const cv::Mat& v, const cv::Mat& unknown) {
  std::vector<std::array<double, 4>> samples;
  for (int y = 0; y < u.rows; ++y)
    for (int x = 0; x < u.cols; ++x)
      if (!unknown.at<uint8_t>(y, x))
        samples.push_back({x + 0.5, y + 0.5, u.at<float>(y, x), v.at<float>(y, x)});
  return fitAffine(samples);
}

// Pixels inside the mask where the map (affine + departure) turns against the affine's orientation,
// by central differences between garment pixels.
cv::Mat foldedPixels(const cv::Mat& du, const cv::Mat& dv, const Affine& A, const cv::Mat& inside) {
  const double sign = A.a[0] * A.a[4] - A.a[1] * A.a[3] >= 0 ? 1 : -1;
  cv::Mat folded(du.size(), CV_8U, cv::Scalar(0));
  for (int y = 1; y + 1 < du.rows; ++y)
    for (int x = 1; x + 1 < du.cols; ++x) {
      if (inside.at<float>(y, x - 1) * inside.at<float>(y, x + 1) * inside.at<float>(y - 1, x) *
              inside.at<float>(y + 1, x) ==
          0)
        continue;
      const double ux = A.a[0] + 0.5 * (du.at<float>(y, x + 1) - du.at<float>(y, x - 1));
      const double uy = A.a[1] + 0.5 * (du.at<float>(y + 1, x) - du.at<float>(y - 1, x));
      const double vx = A.a[3] + 0.5 * (dv.at<float>(y, x + 1) - dv.at<float>(y, x - 1));
      const double vy = A.a[4] + 0.5 * (dv.at<float>(y + 1, x) - dv.at<float>(y - 1, x));
      if (sign * (ux * vy - uy * vx) <= 0) folded.at<uint8_t>(y, x) = 255;
    }
  return folded;
}

// Extends the chart (u, v known where `unknown` is 0) over the whole mask. Telea's inpainting
// propagates values nearly unchanged along its fronts, so extrapolating u and v themselves gives a
// degenerate map (det J ~ 0, half of it flipped) wherever the garment leaves DensePose's body. What
// is extrapolated here is the chart's departure from its own affine fit: a constant departure is
// a translation, so the extended chart keeps the fit's orientation and scale. The departure is also
// smoothed, which removes DensePose's 8-bit staircase and the small jumps between parts. Where
// parts still disagree enough to fold the chart (a shoulder between torso and sleeve, a collar
// filled from both sides), the departure is smoothed further, locally, until the fold is gone.
void extendChart(cv::Mat& u, cv::Mat& v, const cv::Mat& unknown, const Image& mask) {
  const int w = u.cols, h = u.rows;
  const double smoothing = kSmoothingShare * std::max(w, h),
               extrapolation = kExtrapolationShare * std::max(w, h);
  const Affine A = fitChartAffine(u, v, unknown);
  cv::Mat known, weight, inside(h, w, CV_32F, cv::Scalar(0));
  cv::bitwise_not(unknown, known);
  known.convertTo(weight, CV_32F, 1.0 / 255);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) inside.at<float>(y, x) = mask.at(x, y) >= 0.5f ? 1.0f : 0.0f;
  cv::Mat insideBytes;
  inside.convertTo(insideBytes, CV_8U);
  const int margin = static_cast<int>(kInpaintRadius) + 2;
  const cv::Rect box = (cv::boundingRect(insideBytes) + cv::Size(2 * margin, 2 * margin) -
                        cv::Point(margin, margin)) &
                       cv::Rect(0, 0, w, h);
  cv::Mat chartWeight, garmentWeight;
  cv::GaussianBlur(weight, chartWeight, cv::Size(), smoothing);
  cv::GaussianBlur(inside, garmentWeight, cv::Size(), extrapolation);
  cv::Mat affine[2], departure[2];
  for (int c = 0; c < 2; ++c) {
    affine[c].create(h, w, CV_32F);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        affine[c].at<float>(y, x) = static_cast<float>(A.a[3 * c] * (x + 0.5) +
                                                       A.a[3 * c + 1] * (y + 0.5) + A.a[3 * c + 2]);
    cv::Mat blurred;
    cv::GaussianBlur(((c == 0 ? u : v) - affine[c]).mul(weight), blurred, cv::Size(), smoothing);
    cv::divide(blurred, chartWeight + 1e-6, departure[c]);
    // Only what lands in the mask is read, and the chart lies inside it: the garment's box
    // holds every path Telea's fronts take to it (a fifth of the frame's work on a dress).
    cv::Mat roi = departure[c](box);
    inpaintTelea(roi.clone(), unknown(box), roi, kInpaintRadius);
    // Telea's fronts leave streaks far from the chart: smooth what it made, within the mask.
    cv::GaussianBlur(departure[c].mul(inside), blurred, cv::Size(), extrapolation);
    cv::divide(blurred, garmentWeight + 1e-6, blurred);
    blurred.copyTo(departure[c], unknown);
  }
  if (A.ok) {
    cv::Mat insideWeight;
    cv::GaussianBlur(inside, insideWeight, cv::Size(), smoothing);
    const cv::Mat grow =
        cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(1, 1) * (2 * int(smoothing) + 1));
    for (int pass = 0; pass < kFoldRepairPasses; ++pass) {
      cv::Mat folded = foldedPixels(departure[0], departure[1], A, inside);
      if (cv::countNonZero(folded) == 0) break;
      cv::dilate(folded, folded, grow);
      for (cv::Mat& d : departure) {
        cv::Mat blurred;
        cv::GaussianBlur(d.mul(inside), blurred, cv::Size(), smoothing);
        cv::divide(blurred, insideWeight + 1e-6, blurred);
        blurred.copyTo(d, folded);
      }
    }
  }
  u = affine[0] + departure[0];
  v = affine[1] + departure[1];
}

}  // namespace

DensePoseChart::DensePoseChart(const Clip& clip) : clip_(clip), placement_(kParts) {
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
      if (iuv0.part[i] > 0)
        samples[iuv0.part[i]].push_back({iuv0.u[i], iuv0.v[i], x + 0.5, y + 0.5});
    }
  for (int p = 1; p < kParts; ++p) {
    if (samples[p].size() < kMinPartShare * garment0) continue;
    const Affine fit = fitAffine(samples[p]);
    placement_[p] = {fit.a, fit.ok};
    if (fit.ok) parts_.push_back(p);
  }
  if (parts_.empty())
    throw Error(clip.folder().string() + ": no DensePose part covers the garment in frame " +
                std::to_string(clip.frameNumber(0)));
}

DensePoseChart::Frame DensePoseChart::frame(int f) const {
  const int w = clip_.width(), h = clip_.height();
  Frame out{clip_.mask(f), Image::make(w, h, 4)};
  const Image& mask = out.mask;
  const DensePoseIuv iuv = clip_.densePose(f);
  cv::Mat u(h, w, CV_32F, cv::Scalar(0)), v(h, w, CV_32F, cv::Scalar(0));
  cv::Mat unknown(h, w, CV_8U, cv::Scalar(255));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = iuv.index(x, y);
      const Placement& A = placement_[iuv.part[i]];
      if (mask.at(x, y) < 0.5f || !A.ok) continue;
      u.at<float>(y, x) = static_cast<float>(A.a[0] * iuv.u[i] + A.a[1] * iuv.v[i] + A.a[2]);
      v.at<float>(y, x) = static_cast<float>(A.a[3] * iuv.u[i] + A.a[4] * iuv.v[i] + A.a[5]);
      unknown.at<uint8_t>(y, x) = 0;
    }
  // Everything but the chart is unknown, so that only chart pixels feed the extrapolation.
  if (cv::countNonZero(unknown) == w * h)
    throw Error(clip_.folder().string() + ": no DensePose part covers the garment in frame " +
                std::to_string(clip_.frameNumber(f)));
  extendChart(u, v, unknown, mask);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (mask.at(x, y) < 0.5f) continue;
      out.map.at(x, y, 0) = u.at<float>(y, x);
      out.map.at(x, y, 1) = v.at<float>(y, x);
      out.map.at(x, y, 3) = 1;
      ++out.garment;
      out.covered += unknown.at<uint8_t>(y, x) == 0;
    }
  return out;
}

std::vector<UvMap> densePoseProxy(const Clip& clip, ProxyReport* report) {
  const int n = clip.frameCount(), w = clip.width(), h = clip.height();
  const DensePoseChart chart(clip);
  ProxyReport found;
  found.parts = chart.parts();

  // Each frame on its own, in parallel; the sums per frame, added in order after.
  std::vector<UvMap> maps(n);
  std::vector<size_t> covered(n), garment(n);
  std::vector<double> metricSum(n), jacobianSum(n);
  parallelFor(n, [&](int f) {
    DensePoseChart::Frame frame = chart.frame(f);
    covered[f] = frame.covered, garment[f] = frame.garment;
    const UvMap& map = frame.map;
    const Image metric = surfaceMetric(clip.normals(f), clip.settings().normals, frame.mask);
    const float maxStep = seamStep(map);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        float J[4];
        if (metric.at(x, y, 3) == 0 || !uvJacobian(map, x, y, maxStep, J)) continue;
        metricSum[f] += metric.at(x, y, 0) + metric.at(x, y, 2);
        jacobianSum[f] += J[0] * J[0] + J[1] * J[1] + J[2] * J[2] + J[3] * J[3];
      }
    maps[f] = std::move(frame.map);
  });
  double metricTotal = 0, jacobianTotal = 0;
  size_t coveredTotal = 0, garmentTotal = 0;
  for (int f = 0; f < n; ++f) {
    metricTotal += metricSum[f], jacobianTotal += jacobianSum[f];
    coveredTotal += covered[f], garmentTotal += garment[f];
  }
  found.scale = jacobianTotal > 0 ? std::sqrt(metricTotal / jacobianTotal) : 1.0;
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
  found.coveredFraction = garmentTotal ? static_cast<double>(coveredTotal) / garmentTotal : 0;
  found.flippedFraction =
      positive + negative ? std::min(positive, negative) / double(positive + negative) : 0;
  if (report) *report = found;
  return maps;
}

}  // namespace weft
