#include "ingest/MaskJob.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clip/Clip.h"
#include "common/Error.h"
#include "ingest/MaskMatrix.h"
#include "ingest/SnapCut.h"
#include "io/DensePose.h"
#include "io/ImageIO.h"
#include "prepare/OpticalFlow.h"

namespace fs = std::filesystem;

namespace weft {

Image propagateMask(const Image& mask, const Image& from, const Image& to) {
  const Image flow = disFlow(to, from);  // where each pixel of `to` was in `from`
  cv::Mat source(mask.height, mask.width, CV_32F, const_cast<float*>(mask.pixels.data())),
      mapX(mask.height, mask.width, CV_32F), mapY(mask.height, mask.width, CV_32F), carried;
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x) {
      mapX.at<float>(y, x) = x + flow.at(x, y, 0);
      mapY.at<float>(y, x) = y + flow.at(x, y, 1);
    }
  cv::remap(source, carried, mapX, mapY, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
  Image warped = Image::make(mask.width, mask.height, 1);
  size_t inside = 0;
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x)
      inside += (warped.at(x, y) = carried.at<float>(y, x) >= 0.5f ? 1.0f : 0.0f) > 0;
  if (inside == 0) return warped;
  return grabCutMask(to, {0, 0, to.width, to.height}, &warped);
}

namespace {
// Carries the keyframes' masks to every other frame, one frame at a time along the flow, so that
// the steps stay short. Between two keyframes each frame is reached from both, and the two masks
// are blended by their signed distances, weighted by nearness: each chain's drift is largest
// where the other's is smallest.
void propagate(const Clip& clip, std::vector<int> keys, int first, int last,
               const std::string& method, const ProgressSink& progress) {
  if (method != "snapcut" && method != "grabcut")
    throw Error("mask: propagation '" + method + "' is unknown (use snapcut or grabcut)");
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  for (int k : keys)
    if (k < 0 || k >= clip.frameCount())
      throw Error("mask: keyframe " + std::to_string(k) + " is not a frame of the clip");
  const fs::path folder = clip.layerDirectory(ClipLayer::Mask);
  const auto write = [&](int t, const Image& m) {
    writeImage(folder / frameFileName(clip.frameNumber(t), ".png"), m, PixelType::UInt8);
  };
  // The chains: from each keyframe towards the next keyframe (or the range's end) each way.
  struct Chain {
    int key, direction, end;  // end: the last frame it reaches
  };
  std::vector<Chain> chains;
  for (size_t k = 0; k < keys.size(); ++k) {
    chains.push_back({keys[k], -1, k > 0 ? keys[k - 1] + 1 : first});
    chains.push_back({keys[k], 1, k + 1 < keys.size() ? keys[k + 1] - 1 : last});
  }
  int total = 0, done = 0;
  for (const Chain& c : chains) total += std::max(0, (c.end - c.key) * c.direction);
  // Forward chains run first, so a backward chain between two keyframes finds the other's mask.
  std::stable_sort(chains.begin(), chains.end(),
                   [](const Chain& a, const Chain& b) { return a.direction > b.direction; });
  for (const Chain& c : chains) {
    // A backward chain that ends at a keyframe whose forward chain ran through the same frames.
    const bool between = c.direction < 0 && c.end >= first &&
                         std::find(keys.begin(), keys.end(), c.end - 1) != keys.end();
    Image mask = clip.mask(c.key), frame = clip.frame(c.key);
    for (int t = c.key + c.direction; (t - c.end) * c.direction <= 0 && t >= first && t <= last;
         t += c.direction) {
      reportProgress(progress, double(done++) / std::max(1, total),
                     "propagating masks: frame " + std::to_string(t + 1));
      const Image next = clip.frame(t);
      mask =
          method == "snapcut" ? snapCutMask(mask, frame, next) : propagateMask(mask, frame, next);
      frame = next;
      if (!between) {
        write(t, mask);
        continue;
      }
      // The backward chain meets the forward chain of the keyframe before.
      const int before = c.end - 1, after = c.key;
      const double own = double(t - before) / (after - before);
      const Image other = readImage(folder / frameFileName(clip.frameNumber(t), ".png"));
      const cv::Mat blend = own * signedEdgeDistance(maskMatrix(mask)) +
                            (1 - own) * signedEdgeDistance(maskMatrix(other));
      write(t, maskImage(blend > 0));
    }
  }
}
}  // namespace

void runMaskEdit(const Clip& clip, const MaskSettings& settings, const ProgressSink& progress) {
  const int n = clip.frameCount();
  if (!settings.propagateFrom.empty()) {
    propagate(clip, settings.propagateFrom, settings.firstFrame,
              lastFrameOf(clip, settings.firstFrame, settings.lastFrame), settings.propagation,
              progress);
    reportProgress(progress, 1.0, "masks propagated");
    return;
  }
  const int last = lastFrameOf(clip, settings.firstFrame, settings.lastFrame);
  const int sources =
      !settings.parts.empty() + !settings.screen.empty() + (settings.grabCut[2] > 0);
  if (sources > 1) throw Error("mask: choose one source (--parts, --screen or --grabcut)");
  const bool haveMasks = clip.layerCount(ClipLayer::Mask) >= n;
  if ((sources == 0 || settings.intersect) && !haveMasks)
    throw Error(clip.folder().string() + ": has no masks/ to " +
                (sources ? "intersect with" : "clean up"));
  if ((!settings.parts.empty() || !settings.excludeParts.empty()) &&
      clip.layerCount(ClipLayer::DensePose) < n)
    throw Error(clip.folder().string() + ": body parts need densepose/ for every frame");
  const std::vector<int> parts =
      settings.parts.empty() ? std::vector<int>{} : densePoseParts(settings.parts);
  const std::vector<int> excluded =
      settings.excludeParts.empty() ? std::vector<int>{} : densePoseParts(settings.excludeParts);
  MaskCleanup erodeExcluded;
  erodeExcluded.shrink = 2;
  for (int t = settings.firstFrame; t <= last; ++t) {
    reportProgress(progress, double(t - settings.firstFrame) / (last - settings.firstFrame + 1),
                   "masks: frame " + std::to_string(t + 1) + " of " + std::to_string(n));
    const Image existing = haveMasks ? clip.mask(t) : Image();
    const Image never =
        excluded.empty() ? Image()
                         : cleanMask(maskFromDensePose(clip.densePose(t), excluded), erodeExcluded);
    Image mask;
    if (!parts.empty())
      mask = maskFromDensePose(clip.densePose(t), parts);
    else if (!settings.screen.empty())
      mask = maskFromScreen(clip.frame(t), settings.screen);
    else if (settings.grabCut[2] > 0)
      mask = grabCutMask(clip.frame(t), settings.grabCut,
                         haveMasks && !settings.intersect ? &existing : nullptr,
                         excluded.empty() ? nullptr : &never);
    else
      mask = existing;
    if (settings.intersect && sources) mask = intersectMasks(mask, existing);
    if (!excluded.empty()) {
      if (!never.sameSize(mask))
        throw Error(clip.layerDirectory(ClipLayer::DensePose).string() + ": frame " +
                    std::to_string(t) + "'s DensePose is not the size of its mask");
      for (size_t p = 0; p < mask.pixels.size(); ++p) mask.pixels[p] *= 1.0f - never.pixels[p];
    }
    if (settings.cleanup.any()) mask = cleanMask(mask, settings.cleanup);
    writeImage(clip.folder() / "masks" / frameFileName(clip.frameNumber(t), ".png"), mask,
               PixelType::UInt8);
  }
  reportProgress(progress, 1.0, "masks written");
}

}  // namespace weft
