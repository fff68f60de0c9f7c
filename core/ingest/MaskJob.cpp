#include "ingest/MaskJob.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clip/Clip.h"
#include "common/Error.h"
#include "io/DensePose.h"
#include "io/ImageIO.h"
#include "prepare/OpticalFlow.h"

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
// Carries the keyframes' masks to every other frame: each frame from its nearest keyframe, one
// frame at a time along the flow, so that the steps stay short.
void propagate(const Clip& clip, std::vector<int> keys, int first, int last,
               const ProgressSink& progress) {
  std::sort(keys.begin(), keys.end());
  for (int k : keys)
    if (k < 0 || k >= clip.frameCount())
      throw Error("mask: keyframe " + std::to_string(k) + " is not a frame of the clip");
  auto nearest = [&](int t) {
    return *std::min_element(keys.begin(), keys.end(),
                             [&](int a, int b) { return std::abs(a - t) < std::abs(b - t); });
  };
  const auto write = [&](int t, const Image& m) {
    writeImage(clip.folder() / "masks" / frameFileName(clip.frameNumber(t), ".png"), m,
               PixelType::UInt8);
  };
  int done = 0;
  const int total = last - first + 1;
  for (int k : keys) {
    for (int direction : {1, -1}) {
      Image mask = clip.mask(k), frame = clip.frame(k);
      for (int t = k + direction; t >= first && t <= last && nearest(t) == k &&
                                  std::find(keys.begin(), keys.end(), t) == keys.end();
           t += direction) {
        reportProgress(progress, double(done++) / total,
                       "propagating masks: frame " + std::to_string(t + 1));
        const Image next = clip.frame(t);
        mask = propagateMask(mask, frame, next);
        write(t, mask);
        frame = next;
      }
    }
  }
}
}  // namespace

void runMaskEdit(const Clip& clip, const MaskSettings& settings, const ProgressSink& progress) {
  const int n = clip.frameCount();
  if (!settings.propagateFrom.empty()) {
    propagate(clip, settings.propagateFrom, settings.firstFrame,
              lastFrameOf(clip, settings.firstFrame, settings.lastFrame), progress);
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
