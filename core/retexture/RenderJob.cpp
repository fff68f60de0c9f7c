#include "retexture/RenderJob.h"

#include <nlohmann/json.hpp>

#include "clip/Clip.h"
#include "color/ColorConfig.h"
#include "common/Error.h"
#include "common/JsonFields.h"
#include "eval/UvMap.h"
#include "io/FrameWriter.h"
#include "retexture/Retexture.h"
#include "retexture/Shading.h"

namespace fs = std::filesystem;

namespace weft {

namespace {
constexpr double kPersonHeightCm = 165;  // the paper's convention (METHOD.md, "How the paper measures")

struct Fields {
  template <typename S, typename F>
  void operator()(S& s, F&& f) const {
    f("texture", s.texture);
    f("shading", s.shading);
    f("feather_pixels", s.featherPixels);
    f("output", s.output);
    f("first_frame", s.firstFrame);
    f("last_frame", s.lastFrame);
    f("sequence_start", s.sequenceStart);
  }
};
}  // namespace

bool RenderSettings::operator==(const RenderSettings& o) const {
  return nlohmann::json(*this) == nlohmann::json(o);
}

void to_json(nlohmann::json& j, const RenderSettings& s) { fieldsToJson(j, s, Fields{}); }

void from_json(const nlohmann::json& j, RenderSettings& s) { fieldsFromJson(j, s, Fields{}); }

double clothCmPerPixel(const Clip& clip) {
  if (clip.settings().cmPerPixel && *clip.settings().cmPerPixel > 0) return *clip.settings().cmPerPixel;
  return kPersonHeightCm / clip.height();
}

void runRender(const Clip& clip, const ColorConfig& colors, const fs::path& uvFolder, const RenderSettings& settings,
               const fs::path& cacheFolder, const ProgressSink& progress) {
  const int n = clip.frameCount();
  const int last = lastFrameOf(clip, settings.firstFrame, settings.lastFrame);
  if (settings.output.empty()) throw Error("render needs an output (a video or a #### pattern)");
  if (clip.layerCount(ClipLayer::Mask) < n)
    throw Error(clip.folder().string() + ": re-texturing needs masks/ for every frame");
  const FabricTexture texture(settings.texture, colors, cacheFolder);  // fails early on a bad texture
  const std::vector<UvMap> uv = readUvMaps(uvFolder, clip);
  const std::string space = clip.settings().colorSpace;

  std::vector<Image> linear, masks;
  for (int t = 0; t < n; ++t) {
    reportProgress(progress, 0.2 * t / n, "reading frame " + std::to_string(t + 1) + " of " + std::to_string(n));
    Image frame = clip.frame(t);
    colors.convert(frame, space, colors.linearSpace());
    linear.push_back(std::move(frame));
    masks.push_back(clip.mask(t));
  }
  const std::vector<Image> shading = estimateShading(linear, masks, uv, settings.shading, [&](double f, const std::string& m) {
    return !progress || progress(0.2 + 0.2 * f, m);
  });

  FrameWriter writer(settings.output, clip.width(), clip.height(), clip.settings().fps, settings.sequenceStart);
  const bool holdouts = clip.layerCount(ClipLayer::Holdout) >= n;
  const double cmPerPixel = clothCmPerPixel(clip);
  const int total = last - settings.firstFrame + 1;
  for (int t = settings.firstFrame; t <= last; ++t) {
    const int done = t - settings.firstFrame;
    reportProgress(progress, 0.4 + 0.6 * done / total,
                   "frame " + std::to_string(done + 1) + " of " + std::to_string(total));
    const Image holdout = holdouts ? clip.holdout(t) : Image();
    const Image weight = compositeWeight(masks[t], holdouts ? &holdout : nullptr, uv[t], settings.featherPixels);
    Image out = retextureFrame(linear[t], shading[t], uv[t], weight, texture, cmPerPixel);
    colors.convert(out, colors.linearSpace(), space);
    // Outside the garment the input's own values, not a colour round trip of them.
    const Image original = clip.frame(t);
    for (int y = 0; y < out.height; ++y)
      for (int x = 0; x < out.width; ++x)
        if (weight.at(x, y) <= 0)
          for (int c = 0; c < out.channels; ++c) out.at(x, y, c) = original.at(x, y, c);
    writer.write(out);
  }
  writer.close();
  reportProgress(progress, 1.0, "wrote " + settings.output);
}

}  // namespace weft
