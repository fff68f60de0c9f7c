#include "ingest/MaskJob.h"

#include "clip/Clip.h"
#include "common/Error.h"
#include "io/DensePose.h"
#include "io/ImageIO.h"

namespace weft {

void runMaskEdit(const Clip& clip, const MaskSettings& settings, const ProgressSink& progress) {
  const int n = clip.frameCount();
  const int last = lastFrameOf(clip, settings.firstFrame, settings.lastFrame);
  const int sources = !settings.parts.empty() + !settings.screen.empty() + (settings.grabCut[2] > 0);
  if (sources > 1) throw Error("mask: choose one source (--parts, --screen or --grabcut)");
  const bool haveMasks = clip.layerCount(ClipLayer::Mask) >= n;
  if ((sources == 0 || settings.intersect) && !haveMasks)
    throw Error(clip.folder().string() + ": has no masks/ to " + (sources ? "intersect with" : "clean up"));
  if (!settings.parts.empty() && clip.layerCount(ClipLayer::DensePose) < n)
    throw Error(clip.folder().string() + ": --parts needs densepose/ for every frame");
  const std::vector<int> parts = settings.parts.empty() ? std::vector<int>{} : densePoseParts(settings.parts);
  for (int t = settings.firstFrame; t <= last; ++t) {
    reportProgress(progress, double(t - settings.firstFrame) / (last - settings.firstFrame + 1),
                   "masks: frame " + std::to_string(t + 1) + " of " + std::to_string(n));
    const Image existing = haveMasks ? clip.mask(t) : Image();
    Image mask;
    if (!parts.empty()) mask = maskFromDensePose(clip.densePose(t), parts);
    else if (!settings.screen.empty()) mask = maskFromScreen(clip.frame(t), settings.screen);
    else if (settings.grabCut[2] > 0)
      mask = grabCutMask(clip.frame(t), settings.grabCut, haveMasks && !settings.intersect ? &existing : nullptr);
    else mask = existing;
    if (settings.intersect && sources) mask = intersectMasks(mask, existing);
    if (settings.cleanup.any()) mask = cleanMask(mask, settings.cleanup);
    writeImage(clip.folder() / "masks" / frameFileName(clip.frameNumber(t), ".png"), mask, PixelType::UInt8);
  }
  reportProgress(progress, 1.0, "masks written");
}

}  // namespace weft
