#include "eval/Evaluator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>
#include <set>
#include <sstream>
#include <tuple>

#include "clip/Clip.h"
#include "common/Error.h"
#include "common/Inpaint.h"
#include "eval/Procrustes.h"
#include "io/FlowIO.h"
#include "io/ImageIO.h"
#include "prepare/OpticalFlow.h"
#include "prepare/SurfaceMetric.h"

namespace fs = std::filesystem;

namespace weft {

namespace {

constexpr int kApThresholds = 15;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

bool scored(const UvMap& truth, const UvMap& prediction, int x, int y) {
  return truth.at(x, y, 3) > 0.5f && prediction.at(x, y, 3) > 0.5f;
}

int chartOf(const UvMap& map, int x, int y) {
  return static_cast<int>(map.at(x, y, 2));
}

// UV errors in cm of one frame's scored pixels under per-panel alignments.
void uvErrors(const UvMap& truth, const UvMap& prediction, const std::map<int, Similarity>& align,
              double cmPerPixel, std::vector<double>& errors) {
  for (int y = 0; y < truth.height; ++y)
    for (int x = 0; x < truth.width; ++x) {
      if (!scored(truth, prediction, x, y)) continue;
      double qx, qy;
      align.at(chartOf(truth, x, y)).apply(prediction.at(x, y, 0), prediction.at(x, y, 1), qx, qy);
      errors.push_back(cmPerPixel * std::hypot(qx - truth.at(x, y, 0), qy - truth.at(x, y, 1)));
    }
}

void addPairs(const UvMap& truth, const UvMap& prediction, std::map<int, ProcrustesFit>& fits) {
  for (int y = 0; y < truth.height; ++y)
    for (int x = 0; x < truth.width; ++x)
      if (scored(truth, prediction, x, y))
        fits[chartOf(truth, x, y)].add(prediction.at(x, y, 0), prediction.at(x, y, 1),
                                       truth.at(x, y, 0), truth.at(x, y, 1));
}

std::map<int, Similarity> solveAll(const std::map<int, ProcrustesFit>& fits) {
  std::map<int, Similarity> result;
  for (const auto& [chart, fit] : fits) result[chart] = fit.solve();
  return result;
}

double mean(const std::vector<double>& values) {
  double sum = 0;
  for (double v : values) sum += v;
  return values.empty() ? kNaN : sum / values.size();
}

double geometricError(const UvMap& prediction, const Image& metric, const Image& mask) {
  double sum = 0;
  size_t n = 0;
  const float maxStep = seamStep(prediction);
  for (int y = 0; y < prediction.height; ++y)
    for (int x = 0; x < prediction.width; ++x) {
      float J[4];
      if (mask.at(x, y) < 0.5f || metric.at(x, y, 3) == 0 ||
          !uvJacobian(prediction, x, y, maxStep, J))
        continue;
      const double r1 = J[0] * J[0] + J[2] * J[2] - metric.at(x, y, 0);
      const double r2 = J[1] * J[1] + J[3] * J[3] - metric.at(x, y, 2);
      const double r3 = J[0] * J[1] + J[2] * J[3] - metric.at(x, y, 1);
      sum += r1 * r1 + r2 * r2 + r3 * r3;
      ++n;
    }
  return n ? sum / n : kNaN;
}

// The garment's pixels that show the cloth: the mask less what `holdout` puts in front of it.
Image withoutHoldout(Image mask, const Image& holdout) {
  for (size_t i = 0; i < mask.pixels.size(); ++i)
    if (holdout.pixels[i * holdout.channels] >= 0.5f) mask.pixels[i] = 0;
  return mask;
}

double temporalError(const UvMap& now, const UvMap& next, const Image& flow, const Image& occluded,
                     const Image& mask) {
  double sum = 0;
  size_t n = 0;
  for (int y = 0; y < now.height; ++y)
    for (int x = 0; x < now.width; ++x) {
      if (mask.at(x, y) < 0.5f || occluded.at(x, y) >= 0.5f || now.at(x, y, 3) < 0.5f) continue;
      float target[2];
      if (!sampleUv(next, x + 0.5f + flow.at(x, y, 0), y + 0.5f + flow.at(x, y, 1),
                    chartOf(now, x, y), target))
        continue;
      sum += std::hypot(target[0] - now.at(x, y, 0), target[1] - now.at(x, y, 1));
      ++n;
    }
  return n ? sum / n : kNaN;
}

// Frame 0's colours laid out in UV space, one texture per chart, holes filled by Telea inpainting.
struct UvTexture {
  double u0 = 0, v0 = 0, texel = 1;
  cv::Mat colour;  // CV_32FC3
};

std::map<int, UvTexture> textureOf(const Image& frame, const UvMap& uv) {
  std::map<int, std::array<double, 4>> bounds;  // u min, v min, u max, v max
  for (int y = 0; y < uv.height; ++y)
    for (int x = 0; x < uv.width; ++x) {
      if (uv.at(x, y, 3) < 0.5f) continue;
      auto [it, fresh] =
          bounds.try_emplace(chartOf(uv, x, y), std::array<double, 4>{1e30, 1e30, -1e30, -1e30});
      auto& b = it->second;
      b[0] = std::min<double>(b[0], uv.at(x, y, 0)), b[1] = std::min<double>(b[1], uv.at(x, y, 1));
      b[2] = std::max<double>(b[2], uv.at(x, y, 0)), b[3] = std::max<double>(b[3], uv.at(x, y, 1));
    }
  std::map<int, UvTexture> textures;
  for (const auto& [chart, b] : bounds) {
    UvTexture& t = textures[chart];
    t.texel = std::max(1.0, std::max(b[2] - b[0], b[3] - b[1]) / 2048.0);  // keep textures bounded
    t.u0 = b[0] - 2 * t.texel, t.v0 = b[1] - 2 * t.texel;
    const int w = static_cast<int>((b[2] - t.u0) / t.texel) + 4,
              h = static_cast<int>((b[3] - t.v0) / t.texel) + 4;
    cv::Mat sum(h, w, CV_32FC3, cv::Scalar::all(0)), weight(h, w, CV_32F, cv::Scalar(0));
    for (int y = 0; y < uv.height; ++y)
      for (int x = 0; x < uv.width; ++x) {
        if (uv.at(x, y, 3) < 0.5f || chartOf(uv, x, y) != chart) continue;
        const double fx = (uv.at(x, y, 0) - t.u0) / t.texel - 0.5,
                     fy = (uv.at(x, y, 1) - t.v0) / t.texel - 0.5;
        const int ix = static_cast<int>(std::floor(fx)), iy = static_cast<int>(std::floor(fy));
        for (int k = 0; k < 4; ++k) {
          const int cx = ix + (k & 1), cy = iy + (k >> 1);
          if (cx < 0 || cy < 0 || cx >= w || cy >= h) continue;
          const float wgt = static_cast<float>(((k & 1) ? fx - ix : 1 - (fx - ix)) *
                                               ((k >> 1) ? fy - iy : 1 - (fy - iy)));
          auto& s = sum.at<cv::Vec3f>(cy, cx);
          for (int c = 0; c < 3; ++c) s[c] += wgt * frame.at(x, y, c);
          weight.at<float>(cy, cx) += wgt;
        }
      }
    cv::Mat holes(h, w, CV_8U, cv::Scalar(0));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const float wgt = weight.at<float>(y, x);
        if (wgt > 1e-3f)
          sum.at<cv::Vec3f>(y, x) /= wgt;
        else
          holes.at<uint8_t>(y, x) = 255;
      }
    std::vector<cv::Mat> channels;
    cv::split(sum, channels);
    for (auto& c : channels) {
      inpaintTelea(c.clone(), holes, c, 3);
      cv::min(cv::max(c, 0.0), 1.0, c);  // Telea extrapolates gradients and can overshoot
    }
    cv::merge(channels, t.colour);
  }
  return textures;
}

// Which garment pixels of a frame show cloth that frame 0 showed too, by the ground truth: only
// those can be compared with a warp of frame 0, whatever map does the warping.
Image seenInFirstFrame(const UvMap& truth0, const UvMap& truth, double cmPerPixel) {
  const double cell = 1.0 / cmPerPixel;  // 1 cm cells of the pattern, in UV pixels
  std::set<std::tuple<int, long, long>> seen;
  for (int y = 0; y < truth0.height; ++y)
    for (int x = 0; x < truth0.width; ++x)
      if (truth0.at(x, y, 3) > 0.5f)
        seen.emplace(chartOf(truth0, x, y), std::lround(truth0.at(x, y, 0) / cell),
                     std::lround(truth0.at(x, y, 1) / cell));
  Image mask = Image::make(truth.width, truth.height, 1);
  for (int y = 0; y < truth.height; ++y)
    for (int x = 0; x < truth.width; ++x)
      if (truth.at(x, y, 3) > 0.5f &&
          seen.count({chartOf(truth, x, y), std::lround(truth.at(x, y, 0) / cell),
                      std::lround(truth.at(x, y, 1) / cell)}))
        mask.at(x, y) = 1;
  return mask;
}

double photometricError(const std::map<int, UvTexture>& textures, const Image& frame,
                        const UvMap& uv, const Image& mask) {
  double sum = 0;
  size_t n = 0;
  for (int y = 0; y < frame.height; ++y)
    for (int x = 0; x < frame.width; ++x) {
      if (mask.at(x, y) < 0.5f || uv.at(x, y, 3) < 0.5f) continue;
      const auto it = textures.find(chartOf(uv, x, y));
      if (it == textures.end()) continue;
      const UvTexture& t = it->second;
      cv::Mat patch;
      const cv::Point2f at(static_cast<float>((uv.at(x, y, 0) - t.u0) / t.texel - 0.5),
                           static_cast<float>((uv.at(x, y, 1) - t.v0) / t.texel - 0.5));
      cv::getRectSubPix(t.colour, cv::Size(1, 1), at, patch);
      const cv::Vec3f c = patch.at<cv::Vec3f>(0, 0);
      for (int k = 0; k < 3; ++k) sum += 255.0 * std::abs(c[k] - frame.at(x, y, k)) / 3.0;
      ++n;
    }
  return n ? sum / n : kNaN;
}

}  // namespace

void to_json(nlohmann::json& j, const EvalReport& r) {
  auto number = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& f : r.perFrame)
    frames.push_back({{"uv_error_cm", number(f.uvErrorCm)},
                      {"uv_error_frame_aligned_cm", number(f.uvErrorFrameCm)},
                      {"photometric", number(f.photometric)},
                      {"geometric", number(f.geometric)},
                      {"temporal_px", number(f.temporalPx)}});
  j = {{"method", r.method},
       {"frames", r.frames},
       {"cm_per_pixel", r.cmPerPixel},
       {"pixels", r.pixels},
       {"uv_error_cm", number(r.uvErrorCm)},
       {"uv_error_std_cm", number(r.uvErrorStdCm)},
       {"uv_error_frame_aligned_cm", number(r.uvErrorFrameCm)},
       {"facing_away_share", number(r.facingAwayShare)},
       {"uv_error_facing_away_cm", number(r.uvErrorFacingAwayCm)},
       {"uv_error_facing_cm", number(r.uvErrorFacingCm)},
       {"ap_thresholds_cm", {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15}},
       {"ap", r.ap},
       {"photometric", number(r.photometric)},
       {"geometric", number(r.geometric)},
       {"temporal_px", number(r.temporalPx)},
       {"per_frame", frames}};
}

std::vector<UvMap> alignedToTruth(const std::vector<UvMap>& prediction, const Clip& clip) {
  const int n = clip.frameCount();
  if (static_cast<int>(prediction.size()) != n)
    throw Error("alignment: the result has " + std::to_string(prediction.size()) +
                " UV maps, the clip " + std::to_string(n) + " frames");
  const std::vector<UvMap> truth = readUvMaps(clip.folder() / "gt/uv", clip);
  std::map<int, ProcrustesFit> fits;
  for (int i = 0; i < n; ++i) addPairs(truth[i], prediction[i], fits);
  if (fits.empty()) throw Error(clip.folder().string() + ": the result and gt/uv do not overlap");
  const auto align = solveAll(fits);
  std::vector<UvMap> aligned = prediction;
  for (int i = 0; i < n; ++i)
    for (int y = 0; y < truth[i].height; ++y)
      for (int x = 0; x < truth[i].width; ++x) {
        if (prediction[i].at(x, y, 3) <= 0.5f) continue;
        const auto panel =
            truth[i].at(x, y, 3) > 0.5f ? align.find(chartOf(truth[i], x, y)) : align.begin();
        const Similarity& s = panel == align.end() ? align.begin()->second : panel->second;
        double qx, qy;
        s.apply(prediction[i].at(x, y, 0), prediction[i].at(x, y, 1), qx, qy);
        aligned[i].at(x, y, 0) = static_cast<float>(qx);
        aligned[i].at(x, y, 1) = static_cast<float>(qy);
      }
  return aligned;
}

EvalReport evaluate(const std::vector<UvMap>& prediction, const Clip& clip,
                    const std::string& method, const ProgressSink& progress) {
  const int n = clip.frameCount();
  if (static_cast<int>(prediction.size()) != n)
    throw Error("evaluation: the result has " + std::to_string(prediction.size()) +
                " UV maps, the clip " + std::to_string(n) + " frames");
  if (!clip.settings().cmPerPixel)
    throw Error(clip.folder().string() +
                ": clip.json has no cm_per_pixel, so UV errors in cm are undefined");
  const fs::path gt = clip.folder() / "gt";
  const std::vector<UvMap> truth = readUvMaps(gt / "uv", clip);
  EvalReport report;
  report.method = method;
  report.frames = n;
  report.cmPerPixel = *clip.settings().cmPerPixel;
  report.perFrame.resize(n);

  std::map<int, ProcrustesFit> clipFits;
  for (int i = 0; i < n; ++i) addPairs(truth[i], prediction[i], clipFits);
  const auto clipAlign = solveAll(clipFits);
  std::vector<double> all;
  double frameAlignedSum = 0;
  int frameAlignedCount = 0;
  const Image frame0 = clip.frame(0);
  const auto textures = textureOf(frame0, prediction[0]);
  double photoSum = 0, geoSum = 0, tmpSum = 0, awaySum = 0, facingSum = 0;
  int photoCount = 0, geoCount = 0, tmpCount = 0;
  size_t awayCount = 0, facingCount = 0;
  for (int i = 0; i < n; ++i) {
    reportProgress(progress, static_cast<double>(i) / n, "scoring frame " + std::to_string(i + 1));
    FrameScores& f = report.perFrame[i];
    std::vector<double> errors;
    uvErrors(truth[i], prediction[i], clipAlign, report.cmPerPixel, errors);
    f.uvErrorCm = mean(errors);
    all.insert(all.end(), errors.begin(), errors.end());
    // The same pixels in the same order: split by the side of the cloth the camera sees.
    const Image normals = clip.normals(i);
    size_t k = 0;
    for (int y = 0; y < truth[i].height; ++y)
      for (int x = 0; x < truth[i].width; ++x)
        if (scored(truth[i], prediction[i], x, y)) {
          const bool away = clip.settings().normals.facesAway(normals.at(x, y, 2));
          (away ? awaySum : facingSum) += errors[k++];
          ++(away ? awayCount : facingCount);
        }
    std::map<int, ProcrustesFit> frameFits;
    addPairs(truth[i], prediction[i], frameFits);
    errors.clear();
    uvErrors(truth[i], prediction[i], solveAll(frameFits), report.cmPerPixel, errors);
    f.uvErrorFrameCm = mean(errors);
    if (!errors.empty()) frameAlignedSum += f.uvErrorFrameCm, ++frameAlignedCount;

    // Where the truth has something in front of the cloth, neither score applies.
    const fs::path holdout = gt / "holdout" / frameFileName(clip.frameNumber(i), ".png");
    const Image mask =
        fs::exists(holdout) ? withoutHoldout(clip.mask(i), readImage(holdout)) : clip.mask(i);
    f.photometric = i == 0
                        ? kNaN
                        : photometricError(textures, clip.frame(i), prediction[i],
                                           seenInFirstFrame(truth[0], truth[i], report.cmPerPixel));
    if (std::isfinite(f.photometric)) photoSum += f.photometric, ++photoCount;
    const Image metric = surfaceMetric(normals, clip.settings().normals, mask);
    f.geometric = geometricError(prediction[i], metric, mask);
    if (std::isfinite(f.geometric)) geoSum += f.geometric, ++geoCount;
    f.temporalPx = kNaN;
    if (i + 1 < n) {
      const Image flow = readFlow(gt / "flow/fwd" / frameFileName(clip.frameNumber(i), ".flo"));
      const Image occluded =
          readImage(gt / "occlusion/fwd" / frameFileName(clip.frameNumber(i), ".png"));
      f.temporalPx = temporalError(prediction[i], prediction[i + 1], flow, occluded, mask);
      if (std::isfinite(f.temporalPx)) tmpSum += f.temporalPx, ++tmpCount;
    }
  }
  report.pixels = all.size();
  report.uvErrorCm = mean(all);
  double var = 0;
  for (double e : all) var += (e - report.uvErrorCm) * (e - report.uvErrorCm);
  report.uvErrorStdCm = all.empty() ? kNaN : std::sqrt(var / all.size());
  report.uvErrorFrameCm = frameAlignedCount ? frameAlignedSum / frameAlignedCount : kNaN;
  report.facingAwayShare = all.empty() ? kNaN : double(awayCount) / all.size();
  report.uvErrorFacingAwayCm = awayCount ? awaySum / awayCount : kNaN;
  report.uvErrorFacingCm = facingCount ? facingSum / facingCount : kNaN;
  for (int t = 1; t <= kApThresholds; ++t) {
    size_t below = 0;
    for (double e : all) below += e < t;
    report.ap.push_back(all.empty() ? 0.0 : static_cast<double>(below) / all.size());
  }
  report.photometric = photoCount ? photoSum / photoCount : kNaN;
  report.geometric = geoCount ? geoSum / geoCount : kNaN;
  report.temporalPx = tmpCount ? tmpSum / tmpCount : kNaN;
  reportProgress(progress, 1.0, "scored " + method);
  return report;
}

EvalReport evaluateAgainstInputs(const std::vector<UvMap>& prediction, const Clip& clip,
                                 const std::string& method, const ProgressSink& progress) {
  const int n = clip.frameCount();
  if (static_cast<int>(prediction.size()) != n)
    throw Error("evaluation: the result has " + std::to_string(prediction.size()) +
                " UV maps, the clip " + std::to_string(n) + " frames");
  EvalReport report;
  report.method = method;
  report.frames = n;
  report.uvErrorCm = report.uvErrorStdCm = report.uvErrorFrameCm = report.photometric = kNaN;
  report.facingAwayShare = report.uvErrorFacingAwayCm = report.uvErrorFacingCm = kNaN;
  report.perFrame.resize(n);
  const bool clipFlow = clip.layerCount(ClipLayer::FlowForward) >= n - 1 &&
                        clip.layerCount(ClipLayer::FlowBackward) >= n - 1;
  double geoSum = 0, tmpSum = 0;
  int geoCount = 0, tmpCount = 0;
  Image frame = clip.frame(0);
  for (int i = 0; i < n; ++i) {
    reportProgress(progress, static_cast<double>(i) / n, "scoring frame " + std::to_string(i + 1));
    FrameScores& f = report.perFrame[i];
    f.uvErrorCm = f.uvErrorFrameCm = f.photometric = f.temporalPx = kNaN;
    const Image mask = clip.has(ClipLayer::Holdout, i)
                           ? withoutHoldout(clip.mask(i), clip.holdout(i))
                           : clip.mask(i);
    f.geometric = geometricError(
        prediction[i], surfaceMetric(clip.normals(i), clip.settings().normals, mask), mask);
    if (std::isfinite(f.geometric)) geoSum += f.geometric, ++geoCount;
    report.pixels += static_cast<size_t>(
        std::count_if(mask.pixels.begin(), mask.pixels.end(), [](float v) { return v >= 0.5f; }));
    if (i + 1 >= n) continue;
    const Image next = clip.frame(i + 1);
    const Image forward = clipFlow ? clip.forwardFlow(i) : disFlow(frame, next);
    const Image backward = clipFlow ? clip.backwardFlow(i + 1) : disFlow(next, frame);
    Image occluded = flowConsistency(forward, backward, mask);
    for (float& v : occluded.pixels) v = 1 - v;
    f.temporalPx = temporalError(prediction[i], prediction[i + 1], forward, occluded, mask);
    if (std::isfinite(f.temporalPx)) tmpSum += f.temporalPx, ++tmpCount;
    frame = next;
  }
  report.geometric = geoCount ? geoSum / geoCount : kNaN;
  report.temporalPx = tmpCount ? tmpSum / tmpCount : kNaN;
  reportProgress(progress, 1.0, "scored " + method);
  return report;
}

std::string markdownHeader() {
  return "| clip | method | UV error cm (clip-aligned) | UV error cm (frame-aligned) | AP@5cm | "
         "photometric (0-255) | geometric L_geo | temporal px |\n"
         "|---|---|---|---|---|---|---|---|\n";
}

std::string markdownRow(const EvalReport& r, const std::string& clipName) {
  char row[512];
  std::snprintf(row, sizeof row, "| %s | %s | %.2f +- %.2f | %.2f | %.3f | %.2f | %.4f | %.3f |\n",
                clipName.c_str(), r.method.c_str(), r.uvErrorCm, r.uvErrorStdCm, r.uvErrorFrameCm,
                r.ap.size() >= 5 ? r.ap[4] : 0.0, r.photometric, r.geometric, r.temporalPx);
  return row;
}

void writeApPlot(const fs::path& png, const std::vector<EvalReport>& reports,
                 const std::string& title) {
  const int w = 640, h = 420, left = 60, right = 170, top = 40, bottom = 50;
  cv::Mat plot(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar axis(40, 40, 40), grid(225, 225, 225);
  auto px = [&](double t) { return left + static_cast<int>((t - 1) / 14.0 * (w - left - right)); };
  auto py = [&](double a) { return h - bottom - static_cast<int>(a * (h - top - bottom)); };
  for (int t = 1; t <= 15; ++t) {
    cv::line(plot, {px(t), py(0)}, {px(t), py(1)}, grid);
    if (t % 2 == 1)
      cv::putText(plot, std::to_string(t), {px(t) - 6, h - bottom + 18}, cv::FONT_HERSHEY_SIMPLEX,
                  0.45, axis);
  }
  for (int k = 0; k <= 10; k += 2) {
    cv::line(plot, {px(1), py(k / 10.0)}, {px(15), py(k / 10.0)}, grid);
    char label[8];
    std::snprintf(label, sizeof label, "%.1f", k / 10.0);
    cv::putText(plot, label, {left - 34, py(k / 10.0) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis);
  }
  cv::rectangle(plot, {px(1), py(1)}, {px(15), py(0)}, axis);
  cv::putText(plot, "UV error threshold (cm)", {left + 120, h - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              axis);
  cv::putText(plot, title, {left, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, axis);
  const cv::Scalar colours[] = {
      {200, 90, 30}, {40, 140, 40}, {40, 40, 210}, {150, 60, 150}, {30, 160, 200}};
  for (size_t r = 0; r < reports.size(); ++r) {
    const cv::Scalar c = colours[r % 5];
    for (size_t t = 1; t < reports[r].ap.size(); ++t)
      cv::line(plot, {px(t), py(reports[r].ap[t - 1])}, {px(t + 1.0), py(reports[r].ap[t])}, c, 2,
               cv::LINE_AA);
    cv::line(plot, {w - right + 12, top + 20 + 22 * int(r)},
             {w - right + 36, top + 20 + 22 * int(r)}, c, 2);
    cv::putText(plot, reports[r].method, {w - right + 42, top + 25 + 22 * int(r)},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, axis);
  }
  Image image = Image::make(w, h, 3);
  image.storedType = PixelType::UInt8;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = plot.at<cv::Vec3b>(y, x)[2 - c] / 255.0f;
  writeImage(png, image);
}

}  // namespace weft
