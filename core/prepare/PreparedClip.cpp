#include "prepare/PreparedClip.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "clip/Clip.h"
#include "clip/ClipReport.h"
#include "clip/UvMap.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "common/Inpaint.h"
#include "common/Parallel.h"
#include "io/FlowIO.h"
#include "prepare/DensePoseProxy.h"
#include "prepare/FlowProxy.h"
#include "prepare/OpticalFlow.h"
#include "prepare/Shading.h"
#include "prepare/SurfaceMetric.h"

namespace fs = std::filesystem;

namespace weft {

namespace {

// How far around a holdout the cloth's flow is not trusted, as a share of the working grid (8 px
// at 256): measured on the benchmark's T-shirt and dress with an arm (docs/method.md).
constexpr double kHoldoutBand = 8.0 / 256;

cv::Mat toMat(const Image& image) {
  cv::Mat m(image.height, image.width, CV_32FC(image.channels));
  std::memcpy(m.data, image.pixels.data(), image.pixels.size() * sizeof(float));
  return m;
}

Image toImage(const cv::Mat& m) {
  Image image = Image::make(m.cols, m.rows, m.channels());
  cv::Mat c = m.isContinuous() ? m : m.clone();
  std::memcpy(image.pixels.data(), c.data, image.pixels.size() * sizeof(float));
  return image;
}

// Every channel of `image` inpainted (Telea) where `holes` is non-zero; the rest stays exact.
Image inpainted(const Image& image, const cv::Mat& holes, double radius) {
  Image out = image;
  const int pixels = image.width * image.height;
  for (int c = 0; c < image.channels; ++c) {
    cv::Mat channel(image.height, image.width, CV_32F), filled;
    for (int i = 0; i < pixels; ++i)
      channel.at<float>(i) = image.pixels[size_t(i) * image.channels + c];
    inpaintTelea(channel, holes, filled, radius);
    for (int i = 0; i < pixels; ++i)
      out.pixels[size_t(i) * image.channels + c] = filled.at<float>(i);
  }
  return out;
}

// A fold line that touches the holdout is the occluder's edge, not the cloth's: what is in front
// hides the garment's normals there.
void clearUnderHoldout(Image& folds, const Image& holdout) {
  const int w = folds.width, h = folds.height;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool here = holdout.at(x, y) > 0;
      if (here || (x + 1 < w && holdout.at(x + 1, y) > 0)) folds.at(x, y, 0) = 0;
      if (here || (y + 1 < h && holdout.at(x, y + 1) > 0)) folds.at(x, y, 1) = 0;
    }
}

// The garment under a holdout shows something else (its normals, its DensePose are the hand's):
// there `image` takes the values of the visible cloth around it (Telea), so that the map stays
// one connected piece carried by its neighbours.
void carryUnderHoldout(Image& image, const PreparedFrame& f) {
  if (f.holdout.empty()) return;
  const int pixels = image.width * image.height;
  cv::Mat unseen(image.height, image.width, CV_8U);
  bool any = false;
  for (int i = 0; i < pixels; ++i) {
    const bool visible = f.mask.pixels[i] >= 0.5f && f.holdout.pixels[i] < 0.5f;
    unseen.data[i] = visible ? 0 : 255;
    any |= f.mask.pixels[i] >= 0.5f && !visible;
  }
  if (!any || cv::countNonZero(unseen) == pixels) return;
  const Image filled = inpainted(image, unseen, 5);
  for (int i = 0; i < pixels; ++i)
    if (f.mask.pixels[i] >= 0.5f && f.holdout.pixels[i] >= 0.5f)
      for (int c = 0; c < image.channels; ++c)
        image.pixels[size_t(i) * image.channels + c] =
            filled.pixels[size_t(i) * image.channels + c];
}

// Resamples a full-resolution image onto the working grid (zero outside the frame).
Image toWorking(const Image& full, const CropTransform& crop, int interpolation) {
  const cv::Mat affine = (cv::Mat_<double>(2, 3) << crop.scale, 0, -crop.x0 * crop.scale, 0,
                          crop.scale, -crop.y0 * crop.scale);
  cv::Mat out;
  // Area-like prefiltering when shrinking a lot keeps stripes from aliasing into the encoder.
  cv::Mat source = toMat(full);
  if (crop.scale < 0.5 && interpolation != cv::INTER_NEAREST) {
    const double sigma = 0.5 / crop.scale;
    cv::GaussianBlur(source, source, cv::Size(), sigma);
  }
  cv::warpAffine(source, out, affine, cv::Size(crop.size, crop.size), interpolation,
                 cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return toImage(out);
}

// The square around the garment in every frame. The masks are read again as each frame is
// prepared rather than kept: at full resolution they would grow with the clip (8 MB a 1080p frame).
CropTransform cropFor(const Clip& clip, const PrepareSettings& s) {
  struct Box {
    int x0, y0, x1 = -1, y1 = -1;
  };
  std::vector<Box> boxes(clip.frameCount(), Box{clip.width(), clip.height()});
  parallelFor(clip.frameCount(), [&](int i) {
    const Image m = clip.mask(i);
    Box& b = boxes[i];
    for (int y = 0; y < m.height; ++y)
      for (int x = 0; x < m.width; ++x)
        if (m.at(x, y) >= 0.5f)
          b.x0 = std::min(b.x0, x), b.x1 = std::max(b.x1, x), b.y0 = std::min(b.y0, y),
          b.y1 = std::max(b.y1, y);
  });
  int x0 = clip.width(), y0 = clip.height(), x1 = -1, y1 = -1;
  for (const Box& b : boxes)
    if (b.x1 >= 0)
      x0 = std::min(x0, b.x0), y0 = std::min(y0, b.y0), x1 = std::max(x1, b.x1),
      y1 = std::max(y1, b.y1);
  if (x1 < 0) throw Error(clip.folder().string() + ": the masks have no garment pixels");
  const double side = std::max(x1 - x0 + 1, y1 - y0 + 1) * (1 + 2 * s.cropMargin);
  CropTransform crop;
  crop.size = s.workingSize;
  crop.scale = s.workingSize / side;
  crop.x0 = 0.5 * (x0 + x1 + 1) - 0.5 * side;
  crop.y0 = 0.5 * (y0 + y1 + 1) - 0.5 * side;
  return crop;
}

Image scaledFlow(const Image& fullFlow, const CropTransform& crop) {
  Image w = toWorking(fullFlow, crop, cv::INTER_LINEAR);
  for (float& v : w.pixels) v *= static_cast<float>(crop.scale);
  return w;
}

// What DIS tracks: each working frame over its shading as the normals give it (inside the
// garment). A fold's shading moves over the cloth as the cloth moves, and on a faint print it is
// the strongest pattern there, so flow on the frame itself follows the folds rather than the cloth
// (synthetic dress, 8 frames: 5.1 px mean end-point error against the true flow, more than no
// flow at all; on the frames over their shading, 1.5 px).
std::vector<Image> flowInputs(const PreparedClip& p, const std::vector<Image>& normals) {
  std::vector<Image> colours, masks;
  for (const PreparedFrame& f : p.frames) colours.push_back(f.colour), masks.push_back(f.mask);
  const std::vector<Image> shading =
      estimateShading(colours, masks, {}, normals, ShadingMethod::Normals, nullptr);
  for (size_t t = 0; t < colours.size(); ++t)
    for (size_t i = 0; i < shading[t].pixels.size(); ++i) {
      const float s = shading[t].pixels[i];
      if (masks[t].pixels[i] < 0.5f || s < 0.05f) continue;
      for (int c = 0; c < 3; ++c)
        colours[t].pixels[3 * i + c] = std::min(1.0f, 0.5f * colours[t].pixels[3 * i + c] / s);
    }
  return colours;
}

// Under a holdout the flow follows whatever is in front, not the cloth, and a hand moving over
// the cloth bends DIS's flow of the cloth around it too: a flow vector that starts on a holdout or
// near one, or lands there in the next frame, is marked invalid like an occlusion.
Image nearHoldout(const Image& holdout) {
  if (holdout.empty()) return holdout;
  const int w = holdout.width, h = holdout.height;
  cv::Mat held(h, w, CV_8U);
  for (int i = 0; i < w * h; ++i) held.data[i] = holdout.pixels[i] >= 0.5f ? 255 : 0;
  const int band = std::max(1, static_cast<int>(std::lround(kHoldoutBand * w)));
  cv::dilate(held, held,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * band + 1, 2 * band + 1)));
  Image near = Image::make(w, h, 1);
  for (int i = 0; i < w * h; ++i) near.pixels[i] = held.data[i] ? 1.0f : 0.0f;
  return near;
}

void dropHeldOutLinks(Image& valid, const Image& flow, const Image& holdout,
                      const Image& nextHoldout) {
  const Image here = nearHoldout(holdout), there = nearHoldout(nextHoldout);
  for (int y = 0; y < valid.height; ++y)
    for (int x = 0; x < valid.width; ++x) {
      if (valid.at(x, y) < 0.5f) continue;
      if (!here.empty() && here.at(x, y) > 0) {
        valid.at(x, y) = 0;
        continue;
      }
      const int tx = static_cast<int>(std::lround(x + flow.at(x, y, 0))),
                ty = static_cast<int>(std::lround(y + flow.at(x, y, 1)));
      if (!there.empty() && tx >= 0 && ty >= 0 && tx < valid.width && ty < valid.height &&
          there.at(tx, ty) > 0)
        valid.at(x, y) = 0;
    }
}

// DIS flow at the working size, forward and backward for each pair of frames, cached.
void computeFlow(const Clip& clip, PreparedClip& p, const std::vector<Image>& normals,
                 bool deshaded, const fs::path& cache, const ProgressSink& progress) {
  const int n = clip.frameCount();
  const bool fromClip = n > 1 && clip.layerCount(ClipLayer::FlowForward) >= n - 1 &&
                        clip.layerCount(ClipLayer::FlowBackward) >= n - 1;
  // The key names the pictures themselves (each file's date and size), so that frames replaced in
  // place are not matched with the flow of the old ones.
  nlohmann::json pictures = nlohmann::json::array();
  auto stamp = [&](const fs::path& file) {
    std::error_code e;
    const auto date = fs::last_write_time(file, e).time_since_epoch().count();
    const auto size = fs::file_size(file, e);
    pictures.push_back(
        {file.filename().string(), static_cast<int64_t>(date), static_cast<int64_t>(size)});
  };
  if (clip.isVideo())
    stamp(clip.folder() / clip.settings().sourceVideo);
  else
    for (int t = 0; t < n; ++t) stamp(clip.framePath(t));
  if (deshaded)
    for (int t = 0; t < n; ++t)
      stamp(clip.layerPath(ClipLayer::Normals, t));  // they shape the flow's input
  const nlohmann::json key{{"x0", p.crop.x0},       {"y0", p.crop.y0},
                           {"scale", p.crop.scale}, {"size", p.crop.size},
                           {"frames", n},           {"clip", fs::absolute(clip.folder()).string()},
                           {"pictures", pictures},  {"deshaded", deshaded}};
  const fs::path keyFile = cache / "flow.json";
  std::error_code ec;
  const bool cached =
      !fromClip && fs::exists(keyFile, ec) && nlohmann::json::parse(readTextFile(keyFile)) == key;
  p.report.flowSource = fromClip ? "clip" : cached ? "cache" : "DIS";
  std::vector<size_t> garment(std::max(0, n - 1)), occluded(std::max(0, n - 1));
  std::vector<Image> inputs;
  if (!fromClip && !cached) {
    if (deshaded)
      inputs = flowInputs(p, normals);
    else
      for (const PreparedFrame& f : p.frames) inputs.push_back(f.colour);
  }
  // Each pair of frames on its own: the pairs in parallel.
  auto pair = [&](int t) {
    Image forward, backward;
    const fs::path fwdFile = cache / ("fwd-" + std::to_string(t) + ".flo");
    const fs::path bwdFile = cache / ("bwd-" + std::to_string(t + 1) + ".flo");
    if (fromClip) {
      forward = scaledFlow(clip.forwardFlow(t), p.crop);
      backward = scaledFlow(clip.backwardFlow(t + 1), p.crop);
    } else if (cached) {
      forward = readFlow(fwdFile);
      backward = readFlow(bwdFile);
    } else {
      forward = disFlow(inputs[t], inputs[t + 1]);
      backward = disFlow(inputs[t + 1], inputs[t]);
      writeFlow(fwdFile, forward);
      writeFlow(bwdFile, backward);
    }
    if (forward.width != p.crop.size || backward.width != p.crop.size)
      throw Error(clip.folder().string() + ": the flow of frame " +
                  std::to_string(clip.frameNumber(t)) + " does not fit the frames");
    p.frames[t].flow = forward;
    p.frames[t + 1].backFlow = backward;
    p.frames[t].flowValid = flowConsistency(forward, backward, p.frames[t].mask);
    dropHeldOutLinks(p.frames[t].flowValid, forward, p.frames[t].holdout, p.frames[t + 1].holdout);
    for (int i = 0; i < p.crop.size * p.crop.size; ++i) {
      if (p.frames[t].mask.pixels[i] < 0.5f) continue;
      ++garment[t];
      occluded[t] += p.frames[t].flowValid.pixels[i] < 0.5f;
    }
  };
  parallelFor(n - 1, pair, [&](int done) {
    reportProgress(progress, 0.5 + 0.5 * done / n,
                   "optical flow " + std::to_string(done) + " of " + std::to_string(n - 1));
  });
  if (!fromClip && !cached && n > 1) writeTextAtomically(keyFile, key.dump(2));
  size_t garmentPixels = 0, occludedPixels = 0;
  for (int t = 0; t + 1 < n; ++t) garmentPixels += garment[t], occludedPixels += occluded[t];
  p.report.occludedFraction =
      garmentPixels ? static_cast<double>(occludedPixels) / garmentPixels : 0;
}

// A full-resolution UV map (pixels of arc length) on the working grid, resampled with its valid
// channel as weight so that it does not blend into the zeros outside the garment at its edge;
// `coverage`, when given, receives that weight (0 where no pixel of the map reached).
Image workingUv(const UvMap& full, const CropTransform& crop, Image* coverage = nullptr) {
  Image weighted = full;
  for (size_t i = 0; i < weighted.pixels.size(); i += 4)
    weighted.pixels[i] *= weighted.pixels[i + 3], weighted.pixels[i + 1] *= weighted.pixels[i + 3];
  const Image w = toWorking(weighted, crop, cv::INTER_LINEAR);
  Image uv = Image::make(crop.size, crop.size, 2);
  if (coverage) *coverage = Image::make(crop.size, crop.size, 1);
  for (int i = 0; i < crop.size * crop.size; ++i) {
    const float valid = std::max(w.pixels[4 * i + 3], 1e-6f);
    uv.pixels[2 * i] = w.pixels[4 * i] / valid * static_cast<float>(crop.scale);
    uv.pixels[2 * i + 1] = w.pixels[4 * i + 1] / valid * static_cast<float>(crop.scale);
    if (coverage) coverage->pixels[i] = w.pixels[4 * i + 3];
  }
  return uv;
}

// Sums over the frames' interior garment pixels: the metric's and the proxy's Jacobian's (for the
// isometry's scale), and how many pixels the proxy keeps each way round (its orientation).
struct ProxyJacobians {
  double metricSum = 0, jacobianSum = 0;
  size_t positive = 0, negative = 0;
};

ProxyJacobians proxyJacobians(const PreparedClip& p) {
  ProxyJacobians sums;
  const int w = p.crop.size;
  auto jacobian = [&](const PreparedFrame& f, int x, int y, double J[4]) {
    for (int axis = 0; axis < 2; ++axis) {
      const int dx = axis == 0, dy = axis == 1;
      // Interior pixels only: the scale must not come from the garment's ragged edge.
      const bool next = x + dx < w && y + dy < w && f.mask.at(x + dx, y + dy) >= 0.5f;
      const bool prev = x - dx >= 0 && y - dy >= 0 && f.mask.at(x - dx, y - dy) >= 0.5f;
      if (!next || !prev) return false;
      J[axis] = (f.proxy.at(x + dx, y + dy, 0) - f.proxy.at(x - dx, y - dy, 0)) / 2;
      J[2 + axis] = (f.proxy.at(x + dx, y + dy, 1) - f.proxy.at(x - dx, y - dy, 1)) / 2;
    }
    return true;
  };
  for (const auto& f : p.frames)
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) {
        double J[4];
        const float weight = f.metric.at(x, y, 3);
        if (weight == 0 || !jacobian(f, x, y, J)) continue;
        sums.metricSum += weight * (f.metric.at(x, y, 0) + f.metric.at(x, y, 2));
        sums.jacobianSum += weight * (J[0] * J[0] + J[1] * J[1] + J[2] * J[2] + J[3] * J[3]);
        (J[0] * J[3] - J[1] * J[2] >= 0 ? sums.positive : sums.negative)++;
      }
  return sums;
}

void setOrientation(PreparedClip& p, const ProxyJacobians& sums) {
  p.orientation = sums.positive >= sums.negative ? 1.0f : -1.0f;
  const size_t all = sums.positive + sums.negative;
  p.report.proxyFlipped = all ? std::min(sums.positive, sums.negative) / double(all) : 0;
}

// The trainer works in proxy units relative to frame 0's mean proxy.
void centreOnFrameZero(PreparedClip& p) {
  double cx = 0, cy = 0, count = 0;
  const PreparedFrame& first = p.frames.front();
  for (int i = 0; i < p.crop.size * p.crop.size; ++i)
    if (first.mask.pixels[i] >= 0.5f)
      cx += first.proxy.pixels[2 * i], cy += first.proxy.pixels[2 * i + 1], ++count;
  p.proxyCentreX = count ? cx / count : 0;
  p.proxyCentreY = count ? cy / count : 0;
}

}  // namespace

void startFromMaps(PreparedClip& p, const std::vector<UvMap>& maps) {
  if (maps.size() != p.frames.size())
    throw Error("startFromMaps: " + std::to_string(maps.size()) + " maps for a clip of " +
                std::to_string(p.frames.size()) + " frames");
  for (size_t t = 0; t < maps.size(); ++t) {
    Image coverage;
    Image uv = workingUv(maps[t], p.crop, &coverage);
    // Garment pixels the maps do not reach continue their neighbours (Telea) rather than jump to 0.
    const int pixels = p.crop.size * p.crop.size;
    cv::Mat holes(p.crop.size, p.crop.size, CV_8U, cv::Scalar(0));
    for (int i = 0; i < pixels; ++i)
      if (p.frames[t].mask.pixels[i] >= 0.5f && coverage.pixels[i] < 1e-3f) holes.data[i] = 255;
    p.frames[t].proxy = cv::countNonZero(holes) > 0 ? inpainted(uv, holes, 3) : std::move(uv);
  }
  setOrientation(p, proxyJacobians(p));
  centreOnFrameZero(p);
}

void PreparedFrame::releaseSolverLayers() {
  for (Image* layer : {&holdout, &metric, &proxy, &colour, &backFlow, &folds}) *layer = Image();
}

PreparedClip PreparedClip::prepare(const Clip& clip, const PrepareSettings& s,
                                   const fs::path& cache, const ProgressSink& progress) {
  const int n = clip.frameCount();
  if (const FitReadiness ready = fitReadiness(clip); !ready.ready())
    throw Error(clip.folder().string() + ": " + ready.problem());
  PreparedClip p;
  p.crop = cropFor(clip, s);
  std::error_code ec;
  fs::create_directories(cache, ec);
  p.frames.resize(n);
  std::vector<Image> normals(n);  // working grid, for the flow's input
  std::vector<NormalCounts> counts(n);
  std::vector<size_t> heldOut(n, 0);
  auto prepareFrame = [&](int t) {
    PreparedFrame& f = p.frames[t];
    f.mask = toWorking(clip.mask(t), p.crop, cv::INTER_LINEAR);
    for (float& v : f.mask.pixels) v = v >= 0.5f ? 1.0f : 0.0f;
    if (clip.has(ClipLayer::Holdout, t)) {
      f.holdout = toWorking(clip.holdout(t), p.crop, cv::INTER_LINEAR);
      for (size_t i = 0; i < f.mask.pixels.size(); ++i) {
        f.holdout.pixels[i] = f.holdout.pixels[i] >= 0.5f ? 1.0f : 0.0f;
        heldOut[t] += f.mask.pixels[i] > 0 && f.holdout.pixels[i] > 0;
      }
    }
    f.colour = toWorking(clip.frame(t), p.crop, cv::INTER_LINEAR);
    normals[t] = toWorking(clip.normals(t), p.crop, cv::INTER_LINEAR);
    f.metric =
        clampedSurfaceMetric(normals[t], clip.settings().normals, f.mask, s.minNormalZ, &counts[t]);
    carryUnderHoldout(f.metric, f);
    if (s.foldLines) {
      f.folds = foldLines(normals[t], clip.settings().normals, f.mask);
      if (!f.holdout.empty()) clearUnderHoldout(f.folds, f.holdout);
    }
  };
  auto report = [&](int done) {
    reportProgress(progress, 0.5 * done / n,
                   "preparing frame " + std::to_string(done) + " of " + std::to_string(n));
  };
  if (clip.isVideo()) {  // one decoder, read in order
    for (int t = 0; t < n; ++t) prepareFrame(t), report(t + 1);
  } else {
    parallelFor(n, prepareFrame, report);
  }
  for (size_t h : heldOut) p.report.heldOutPixels += h;
  for (const NormalCounts& c : counts) {
    p.report.garmentPixels += c.pixels;
    p.report.clampedNormals += c.clamped;
    p.report.facingAway += c.facingAway;
    p.report.missingNormals += c.missing;
  }
  if (p.report.missingNormals > 0.2 * (p.report.garmentPixels + p.report.missingNormals))
    throw Error(clip.folder().string() + ": " + std::to_string(p.report.missingNormals) +
                " garment pixels have no normal (zero or NaN): normals/ does not cover masks/ "
                "(import the normals "
                "again after changing the masks)");
  if (p.report.garmentPixels == 0)
    throw Error(clip.folder().string() + ": no garment pixel has a usable normal");
  if (p.report.clampedNormals > 0.9 * p.report.garmentPixels)
    throw Error(clip.folder().string() +
                ": almost every normal is edge-on (n_z ~ 0); check the normal convention");
  computeFlow(clip, p, normals, s.flowInput == FlowInput::Deshaded, cache, progress);

  if (clip.layerCount(ClipLayer::DensePose) == n) {
    p.report.proxySource = "densepose";
    // A frame at a time, unscaled: the isometry's scale below is taken on the working grid.
    const DensePoseChart chart(clip);
    parallelFor(n, [&](int t) { p.frames[t].proxy = workingUv(chart.frame(t).map, p.crop); });
  } else {
    p.report.proxySource = "identity + flow";
    identityProxy(p);
  }
  for (PreparedFrame& f : p.frames) carryUnderHoldout(f.proxy, f);

  // The isometry's scale: s^2 = sum w (E + G) / sum w |J|^2; and the proxy's orientation.
  const ProxyJacobians sums = proxyJacobians(p);
  p.report.proxyScale = sums.jacobianSum > 0 ? std::sqrt(sums.metricSum / sums.jacobianSum) : 1.0;
  setOrientation(p, sums);
  for (auto& f : p.frames)
    for (int i = 0; i < p.crop.size * p.crop.size; ++i) {
      f.proxy.pixels[2 * i] *= static_cast<float>(p.report.proxyScale);
      f.proxy.pixels[2 * i + 1] *= static_cast<float>(p.report.proxyScale);
    }
  if (s.proxyAlongFlow) trackProxyAlongFlow(p, s.weightTmp, s.weightProx);
  centreOnFrameZero(p);
  reportProgress(progress, 1.0, "prepared");
  return p;
}

}  // namespace weft
