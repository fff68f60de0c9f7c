#include "uvfit/MotionHoldout.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "clip/Clip.h"
#include "clip/UvMap.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "common/JsonFields.h"
#include "io/ImageIO.h"
#include "prepare/PreparedClip.h"
#include "uvfit/FitSettings.h"

namespace fs = std::filesystem;

namespace weft {

namespace {

// The fitted map of a frame at (px, py), bilinear over its garment pixels; false off the garment.
bool sampleMap(const PreparedFrame& f, float px, float py, float out[2]) {
  const int x0 = static_cast<int>(std::floor(px)), y0 = static_cast<int>(std::floor(py));
  out[0] = out[1] = 0;
  float total = 0;
  for (int k = 0; k < 4; ++k) {
    const int x = x0 + (k & 1), y = y0 + (k >> 1);
    if (x < 0 || y < 0 || x >= f.mask.width || y >= f.mask.height || f.mask.at(x, y) < 0.5f)
      continue;
    const float w = ((k & 1) ? px - x0 : 1 - (px - x0)) * ((k >> 1) ? py - y0 : 1 - (py - y0));
    out[0] += w * f.proxy.at(x, y, 0), out[1] += w * f.proxy.at(x, y, 1), total += w;
  }
  if (total < 1e-4f) return false;
  out[0] /= total, out[1] /= total;
  return true;
}

constexpr int kReach = 32;   // working px from what moved that the hand may reach
constexpr double kOdds = 3;  // how much likelier a held-out colour is the hand's than the cloth's
}  // namespace

std::vector<Image> colourRefined(const PreparedClip& p, const std::vector<Image>& found) {
  // Pooled over the clip: what moved (mostly the hand) and the cloth well away from it.
  const int w = p.crop.size;
  const cv::Mat disc =
      cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * kReach + 1, 2 * kReach + 1));
  std::vector<double> moved(kColourBins, 0.5), cloth(kColourBins, 0.5);
  std::vector<cv::Mat> near(found.size());
  for (size_t t = 0; t < found.size(); ++t) {
    const PreparedFrame& f = p.frames[t];
    cv::Mat hit(w, w, CV_8U, cv::Scalar(0));
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) hit.at<uint8_t>(y, x) = found[t].at(x, y) > 0 ? 255 : 0;
    cv::dilate(hit, near[t], disc);
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) {
        if (f.mask.at(x, y) < 0.5f) continue;
        if (hit.at<uint8_t>(y, x))
          moved[colourBin(f.colour, x, y)] += 1;
        else if (!near[t].at<uint8_t>(y, x))
          cloth[colourBin(f.colour, x, y)] += 1;
      }
  }
  double movedTotal = 0, clothTotal = 0;
  for (int b = 0; b < kColourBins; ++b) movedTotal += moved[b], clothTotal += cloth[b];
  // A pixel is held out when its colour is likelier the hand's than the cloth's and it joins what
  // moved through such pixels, not too far from it: cloth that DIS dragged along with the hand
  // drops out, the parts of the hand whose flow DIS got wrong join.
  std::vector<Image> refined;
  for (size_t t = 0; t < found.size(); ++t) {
    const PreparedFrame& f = p.frames[t];
    cv::Mat likely(w, w, CV_8U, cv::Scalar(0));
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) {
        if (f.mask.at(x, y) < 0.5f || !near[t].at<uint8_t>(y, x)) continue;
        const int b = colourBin(f.colour, x, y);
        if (moved[b] / movedTotal > kOdds * cloth[b] / clothTotal) likely.at<uint8_t>(y, x) = 255;
      }
    cv::Mat labels;
    const int count = cv::connectedComponents(likely, labels, 8);
    std::vector<char> joins(count, 0);
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x)
        if (found[t].at(x, y) > 0) joins[labels.at<int>(y, x)] = 1;
    Image out = Image::make(w, w, 1);
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) {
        const int label = labels.at<int>(y, x);
        if (label > 0 && joins[label]) out.at(x, y) = 1;
      }
    refined.push_back(out);
  }
  return refined;
}

Image motionHoldout(const PreparedClip& p, int t, const MotionHoldoutSettings& s) {
  const PreparedFrame& f = p.frames[t];
  const int w = f.mask.width, h = f.mask.height, n = static_cast<int>(p.frames.size());
  cv::Mat moving(h, w, CV_8U, cv::Scalar(0));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (f.mask.at(x, y) < 0.5f) continue;
      // Every flow there is must miss the fitted map: one flow alone fails at the edge of view.
      int misses = 0, checks = 0;
      auto check = [&](const PreparedFrame& other, const Image& flow) {
        float there[2];
        if (!sampleMap(other, x + flow.at(x, y, 0), y + flow.at(x, y, 1), there)) return;
        ++checks;
        misses += std::hypot(there[0] - f.proxy.at(x, y, 0), there[1] - f.proxy.at(x, y, 1)) >
                  s.thresholdPx;
      };
      if (t + 1 < n) check(p.frames[t + 1], f.flow);
      if (t > 0) check(p.frames[t - 1], f.backFlow);
      if (checks > 0 && misses == checks) moving.at<uint8_t>(y, x) = 255;
    }
  // A hand is a blob, a wrong flow vector on the cloth a speck: open, close the hand's own gaps,
  // then keep only what is larger than a 6 px square on a 256 px grid.
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3));
  cv::morphologyEx(moving, moving, cv::MORPH_OPEN, disc);
  cv::morphologyEx(moving, moving, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7)));
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(moving, labels, stats, centroids, 8);
  const double minArea = std::pow(w / 40.0, 2);
  Image holdout = Image::make(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int label = labels.at<int>(y, x);
      if (label > 0 && label < count && stats.at<int>(label, cv::CC_STAT_AREA) >= minArea &&
          f.mask.at(x, y) >= 0.5f)
        holdout.at(x, y) = 1;
    }
  return holdout;
}

void runHoldoutFromMotion(const Clip& clip, const fs::path& result, const MotionHoldoutSettings& s,
                          const ProgressSink& progress) {
  if (!(s.thresholdPx > 0)) throw Error("mask: the motion threshold must be positive");
  if (!fs::exists(result / "settings.json"))
    throw Error(result.string() + ": not a fit result (it has no settings.json)");
  FitSettings settings;
  readSettingsFile(result / "settings.json", "fit settings", settings);
  // The fit's own preparation and flow (its cache), with its maps in place of the proxy.
  PreparedClip p = PreparedClip::prepare(clip, settings.preparation(), result / "cache",
                                         progressPart(progress, 0, 0.5));
  startFromMaps(p, readUvMaps(result / "uv", clip));
  const CropTransform& crop = p.crop;
  const fs::path folder = clip.layerDirectory(ClipLayer::Holdout);
  std::vector<Image> found;
  const ProgressSink finding = progressPart(progress, 0.5, 0.8),
                     writing = progressPart(progress, 0.8, 1);
  for (int t = 0; t < clip.frameCount(); ++t) {
    reportProgress(finding, double(t) / clip.frameCount(),
                   "holdout from motion: frame " + std::to_string(t + 1));
    found.push_back(motionHoldout(p, t, s));
  }
  found = colourRefined(p, found);
  for (int t = 0; t < clip.frameCount(); ++t) {
    reportProgress(writing, double(t) / clip.frameCount(), "writing the holdout");
    const Image& working = found[t];
    Image holdout = clip.has(ClipLayer::Holdout, t) ? clip.holdout(t)
                                                    : Image::make(clip.width(), clip.height(), 1);
    for (int y = 0; y < clip.height(); ++y)
      for (int x = 0; x < clip.width(); ++x) {
        int wx, wy;
        if (crop.workingPixel(x, y, wx, wy) && working.at(wx, wy) > 0) holdout.at(x, y) = 1;
      }
    writeImage(folder / frameFileName(clip.frameNumber(t), ".png"), holdout, PixelType::UInt8);
  }
  reportProgress(progress, 1.0, "holdout from motion written");
}

}  // namespace weft
