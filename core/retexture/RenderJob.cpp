#include "retexture/RenderJob.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <future>
#include <nlohmann/json.hpp>

#include "clip/Clip.h"
#include "clip/UvMap.h"
#include "color/ColorConfig.h"
#include "common/Error.h"
#include "common/JsonFields.h"
#include "common/Parallel.h"
#include "io/FrameWriter.h"
#include "prepare/Grain.h"
#include "prepare/Shading.h"
#include "retexture/Retexture.h"

namespace fs = std::filesystem;

namespace weft {

namespace {
constexpr double kPersonHeightCm =
    165;  // the paper's convention (docs/method.md, "How the paper measures")

struct Fields {
  template <typename S, typename F>
  void operator()(S& s, F&& f) const {
    f("texture", s.texture);
    f("shading", s.shading);
    f("shading_color", s.shadingColor);
    f("garment_color", s.garmentColor);
    f("feather_pixels", s.featherPixels);
    f("edge", s.edge);
    f("grain", s.grain);
    f("shutter_angle", s.shutterAngle);
    f("output", s.output);
    f("codec", s.codec);
    f("keep_audio", s.keepAudio);
    f("first_frame", s.firstFrame);
    f("last_frame", s.lastFrame);
    f("sequence_start", s.sequenceStart);
  }
};
}  // namespace

bool RenderSettings::operator==(const RenderSettings& o) const {
  return nlohmann::json(*this) == nlohmann::json(o);
}

bool sameShading(const RenderSettings& a, const RenderSettings& b) {
  return a.shading == b.shading && a.shadingColor == b.shadingColor &&
         a.garmentColor == b.garmentColor;
}

bool sameLayers(const RenderSettings& a, const RenderSettings& b) {
  return a.edge == b.edge && a.grain == b.grain && a.shutterAngle == b.shutterAngle;
}

void to_json(nlohmann::json& j, const RenderSettings& s) {
  fieldsToJson(j, s, Fields{});
}

void from_json(const nlohmann::json& j, RenderSettings& s) {
  fieldsFromJson(j, s, Fields{});
}

double clothCmPerPixel(const Clip& clip) {
  if (clip.settings().cmPerPixel && *clip.settings().cmPerPixel > 0)
    return *clip.settings().cmPerPixel;
  return kPersonHeightCm / clip.height();
}

VideoOptions videoOptionsFor(const Clip& clip, const RenderSettings& settings) {
  VideoOptions video;
  video.codec = settings.codec;
  if (!settings.keepAudio) return video;
  const ClipSettings& s = clip.settings();
  const fs::path from = !s.audio.file.empty() ? fs::path(s.audio.file) : fs::path(s.sourceVideo);
  if (from.empty()) return video;
  video.audioFrom = from.is_absolute() ? from : clip.folder() / from;
  video.audioStartSeconds =
      (s.audio.file.empty() ? 0.0 : s.audio.startSeconds) + settings.firstFrame / s.fps;
  return video;
}

namespace {
// Flat normals (weft-cli normals --flat) stand in for missing ones: they say nothing of the
// shading.
bool normalsAreFlat(const Clip& clip) {
  const Image n = clip.normals(0), mask = clip.mask(0);
  for (int y = 0; y < n.height; ++y)
    for (int x = 0; x < n.width; ++x)
      if (mask.at(x, y) >= 0.5f &&
          (std::abs(n.at(x, y, 0)) > 1e-3f || std::abs(n.at(x, y, 1)) > 1e-3f))
        return false;
  return true;
}
}  // namespace

ShadingMethod shadingMethodFor(const Clip& clip, ShadingMethod method) {
  if (method != ShadingMethod::Auto) return method;
  const bool normals =
      clip.layerCount(ClipLayer::Normals) >= clip.frameCount() && !normalsAreFlat(clip);
  return normals ? ShadingMethod::Normals : ShadingMethod::BlurredLuminance;
}

std::unique_ptr<ShadingEstimator> clipShading(const Clip& clip, const ColorConfig& colors,
                                              const fs::path& uvFolder,
                                              const RenderSettings& settings,
                                              const ProgressSink& progress) {
  const ShadingMethod resolved = shadingMethodFor(clip, settings.shading);
  auto estimator =
      std::make_unique<ShadingEstimator>(resolved, settings.shadingColor, settings.garmentColor);
  const int n = clip.frameCount();
  if (estimator->needsNormals() && clip.layerCount(ClipLayer::Normals) < n)
    throw Error(clip.folder().string() + ": shading '" + nameOf(resolved) +
                "' needs normals/ for every frame");
  const std::vector<int> frames = estimator->framesToObserve(n);
  const int steps = estimator->passes() * static_cast<int>(frames.size());
  int done = 0;
  for (int pass = 0; pass < estimator->passes(); ++pass)
    for (int t : frames) {
      reportProgress(progress, double(done++) / steps,
                     "shading: frame " + std::to_string(t + 1) + " of " + std::to_string(n));
      const ClipFrame in(clip, colors, uvFolder, t, estimator->needsUv(),
                         estimator->needsNormals());
      estimator->observe(pass, in.shadingFrame());
    }
  estimator->finish(nullptr);
  return estimator;
}

std::array<double, 3> renderGrain(const Clip& clip, const RenderSettings& settings) {
  return settings.grain ? clipGrain(clip) : std::array<double, 3>{0, 0, 0};
}

namespace {
// The motion the blur follows (garmentMotion), from the frame's clothMotion.
Image blurMotion(const ClipFrame& in, const Image& inside) {
  if (in.motion.empty()) throw Error("motion blur needs the frame's motion (ClipFrame)");
  return garmentMotion(in.motion, inside);
}
}  // namespace

void renderCloth(const Clip& clip, const ClipFrame& in, const ShadingEstimator& shading,
                 const FabricTexture& texture, const RenderSettings& settings,
                 RenderBuffers& buffers) {
  // The shading's fit is partly serial: it runs beside the edge's distance transforms.
  RenderBuffers& b = buffers;
  std::future<Image> frameShading = std::async(
      std::launch::async, [&] { return shading.shading(in.shadingFrame(), std::move(b.shading)); });
  b.inside = insideDistance(in.mask, in.uv, std::move(b.inside));
  b.edge = settings.edge == "background"
               ? garmentEdge(in.linear, in.stored, b.inside, std::move(b.edge))
               : Image();
  b.weight =
      compositeWeight(b.inside, in.holdout.empty() ? nullptr : &in.holdout, settings.featherPixels,
                      b.edge.empty() ? nullptr : &b.edge, std::move(b.weight));
  b.shading = frameShading.get();
  b.cloth = newCloth(in.linear, b.shading, in.uv, b.weight, texture, clothCmPerPixel(clip),
                     std::move(b.cloth));
  if (settings.shutterAngle > 0)
    b.cloth = motionBlurred(b.cloth, blurMotion(in, b.inside), settings.shutterAngle / 360);
}

namespace {
// The grain added to channel c (0-2) of pixel (x, y) of frame `in`, whose new cloth covers `a`
// of it: grain times grainNoise times the cloth's alpha.
float grainAt(const ClipFrame& in, float a, const std::array<double, 3>& grain, int x, int y,
              int c) {
  return a * float(grain[c]) * grainNoise(uint32_t(in.index), x, y, c);
}
}  // namespace

Image grainLayer(const ClipFrame& in, const Image& cloth, const std::array<double, 3>& grain) {
  Image out = Image::make(cloth.width, cloth.height, 3);
  if (grain == std::array<double, 3>{0, 0, 0}) return out;
  parallelRows(cloth.height, [&](int first, int last) {
    for (int y = first; y < last; ++y)
      for (int x = 0; x < cloth.width; ++x) {
        const float a = cloth.at(x, y, 3);
        if (a <= 0) continue;
        for (int c = 0; c < 3; ++c) out.at(x, y, c) = grainAt(in, a, grain, x, y, c);
      }
  });
  return out;
}

Image renderFrame(const Clip& clip, const ColorConfig& colors, const ClipFrame& in,
                  const ShadingEstimator& shading, const FabricTexture& texture,
                  const RenderSettings& settings, const std::array<double, 3>& grain) {
  RenderBuffers buffers;
  return renderFrame(clip, colors, in, shading, texture, settings, grain, buffers);
}

Image renderFrame(const Clip& clip, const ColorConfig& colors, const ClipFrame& in,
                  const ShadingEstimator& shading, const FabricTexture& texture,
                  const RenderSettings& settings, const std::array<double, 3>& grain,
                  RenderBuffers& buffers) {
  renderCloth(clip, in, shading, texture, settings, buffers);
  const Image& cloth = buffers.cloth;
  const Image* edge = buffers.edge.empty() ? nullptr : &buffers.edge;
  // Only the new cloth's pixels are composited (clothOver) and go back into the clip's colour
  // space, gathered into rows (which convert on every core; the last is padded with black):
  // outside it the input's own values are written, not a colour round trip of them.
  const int w = cloth.width;
  const auto coveredAt = [&](int x, int y) {
    return cloth.pixels[4 * (size_t(y) * w + x) + 3] > 0;
  };
  const std::vector<size_t> before = countsBeforeRows(cloth.height, [&](int y) {
    size_t row = 0;
    for (int x = 0; x < w; ++x) row += coveredAt(x, y);
    return row;
  });
  std::vector<size_t>& covered = buffers.covered;
  covered.resize(before.back());
  parallelRows(cloth.height, [&](int first, int last) {
    for (int y = first; y < last; ++y) {
      size_t i = before[size_t(y)];
      for (int x = 0; x < w; ++x)
        if (coveredAt(x, y)) covered[i++] = size_t(y) * w + x;
    }
  });
  const int n = in.linear.channels;
  constexpr int kRowPixels = 4096;
  const int rows = int((covered.size() + kRowPixels - 1) / kRowPixels);
  Image& clothPixels = buffers.clothPixels;
  clothPixels = Image::reusing(std::move(clothPixels), rows ? kRowPixels : 0, rows, n);
  std::fill(clothPixels.pixels.begin() + n * covered.size(), clothPixels.pixels.end(), 0.0f);
  parallelRows(rows, [&](int first, int last) {
    const size_t end = std::min(covered.size(), size_t(last) * kRowPixels);
    for (size_t i = size_t(first) * kRowPixels; i < end; ++i)
      clothOverAt(cloth, in.linear, edge, covered[i], &clothPixels.pixels[n * i]);
  });
  colors.convert(clothPixels, colors.linearSpace(), clip.settings().colorSpace);
  const Image& stored = in.stored;
  Image out =
      Image::reusing(std::move(buffers.output), stored.width, stored.height, stored.channels);
  out.storedType = stored.storedType;
  parallelRows(stored.height, [&](int first, int last) {
    const size_t row = size_t(stored.width) * stored.channels;
    std::copy(stored.pixels.begin() + first * row, stored.pixels.begin() + last * row,
              out.pixels.begin() + first * row);
  });
  const bool grained = grain != std::array<double, 3>{0, 0, 0};
  parallelFor(int(std::min<size_t>(covered.size(), 64)), [&](int part) {
    const size_t first = covered.size() * part / 64, last = covered.size() * (part + 1) / 64;
    for (size_t i = first; i < last; ++i) {
      const size_t p = covered[i];
      const int x = int(p % cloth.width), y = int(p / cloth.width);
      const float a = cloth.pixels[4 * p + 3];
      for (int c = 0; c < n; ++c)  // grain in the colour, none in a plate's alpha
        out.pixels[p * n + c] = clothPixels.pixels[n * i + c] +
                                (grained && c < 3 ? grainAt(in, a, grain, x, y, c) : 0.0f);
    }
  });
  return out;
}

RetextureLayers retextureLayers(const Clip& clip, const ClipFrame& in,
                                const ShadingEstimator& shading, const RenderSettings& settings,
                                const std::array<double, 3>& grain) {
  RetextureLayers layers;
  layers.linear = in.linear;
  const Image s = shading.shading(in.shadingFrame());
  layers.shading = Image::make(s.width, s.height, 3);
  for (size_t p = 0; p < size_t(s.width) * s.height; ++p)
    for (int c = 0; c < 3; ++c)
      layers.shading.pixels[3 * p + c] = s.pixels[p * s.channels + (s.channels == 3 ? c : 0)];
  layers.uv = in.uv;
  layers.footprints = uvFootprints(in.uv);
  const Image distance = insideDistance(in.mask, in.uv);
  layers.inside = Image::make(distance.width, distance.height, 2);
  for (int y = 0; y < distance.height; ++y)
    for (int x = 0; x < distance.width; ++x) {
      layers.inside.at(x, y, 0) = distance.at(x, y);
      layers.inside.at(x, y, 1) = in.holdout.empty() ? 0.0f : in.holdout.at(x, y);
    }
  if (settings.edge == "background") {
    layers.edge = garmentEdge(in.linear, in.stored, distance);
  } else {
    layers.edge = Image::make(in.linear.width, in.linear.height, 4);
    for (size_t p = 0; p < size_t(in.linear.width) * in.linear.height; ++p)
      for (int c = 0; c < 3; ++c) layers.edge.pixels[4 * p + c] = in.linear.pixels[3 * p + c];
  }
  if (settings.shutterAngle > 0) {
    layers.motion = blurMotion(in, distance);
    layers.shutter = settings.shutterAngle / 360;
  }
  layers.cmPerPixel = clothCmPerPixel(clip);
  layers.grain = grain;
  layers.frame = in.index;
  return layers;
}

void checkRenderSettings(const RenderSettings& s) {
  if (!(s.featherPixels >= 0 && s.featherPixels <= 256))
    throw Error("the edge feather must be 0-256 pixels, not " + std::to_string(s.featherPixels));
  if (!(s.shutterAngle >= 0 && s.shutterAngle <= 360))
    throw Error("the shutter angle must be 0-360 degrees, not " + std::to_string(s.shutterAngle));
  if (s.edge != "background" && s.edge != "frame")
    throw Error("the edge '" + s.edge + "' is unknown (use background or frame)");
  if (s.sequenceStart < 0 || s.sequenceStart > 99999999)
    throw Error("a sequence's first number must be 0-99999999, not " +
                std::to_string(s.sequenceStart));
}

void runRender(const Clip& clip, const ColorConfig& colors, const fs::path& uvFolder,
               const RenderSettings& settings, const fs::path& cacheFolder,
               const ProgressSink& progress) {
  checkRenderSettings(settings);
  const int n = clip.frameCount();
  const int last = lastFrameOf(clip, settings.firstFrame, settings.lastFrame);
  if (settings.output.empty()) throw Error("render needs an output (a video or a #### pattern)");
  if (clip.layerCount(ClipLayer::Mask) < n)
    throw Error(clip.folder().string() + ": re-texturing needs masks/ for every frame");
  const FabricTexture texture(settings.texture, colors,
                              cacheFolder);  // fails early on a bad texture
  // Over the whole clip, so that a farm's frame ranges agree.
  const auto shading =
      clipShading(clip, colors, uvFolder, settings, progressPart(progress, 0, 0.3));

  const std::array<double, 3> grain = renderGrain(clip, settings);
  if (settings.grain) {
    char said[160];
    std::snprintf(said, sizeof said, "the plate's grain: %.4f %.4f %.4f (stored values)%s",
                  grain[0], grain[1], grain[2],
                  grain == std::array<double, 3>{0, 0, 0} ? ", none to add" : "");
    reportProgress(progress, 0.3, said);
  }

  FrameWriter writer(settings.output, clip.width(), clip.height(), clip.settings().fps,
                     settings.sequenceStart, std::nullopt, videoOptionsFor(clip, settings));
  writer.setColorLabel(colors.label(clip.settings().colorSpace));
  const int total = last - settings.firstFrame + 1;
  // Frame t + 1 is read, and frame t - 1 encoded or written, while frame t is re-textured: the
  // decoders and the encoder fill the cores the render's serial parts leave idle, and the render
  // does not wait on the encoder's pipe. Three frames are in memory at a time; each frame read
  // takes the memory of the one rendered before.
  const auto read = [&](int t, ClipFrame storage) {
    return ClipFrame(clip, colors, uvFolder, t, true, shading->needsNormals(),
                     settings.shutterAngle > 0, std::move(storage));
  };
  std::future<ClipFrame> next =
      std::async(std::launch::async, read, settings.firstFrame, ClipFrame());
  ClipFrame spent;
  // The frame written last comes back from the writer to be the storage of the next one rendered.
  std::future<Image> written;
  RenderBuffers buffers;
  for (int t = settings.firstFrame; t <= last; ++t) {
    const int done = t - settings.firstFrame;
    reportProgress(progress, 0.3 + 0.7 * done / total,
                   "frame " + std::to_string(done + 1) + " of " + std::to_string(total));
    ClipFrame in = next.get();
    if (t < last) next = std::async(std::launch::async, read, t + 1, std::move(spent));
    Image out = renderFrame(clip, colors, in, *shading, texture, settings, grain, buffers);
    if (written.valid()) buffers.output = written.get();  // in order, and its error first
    written = std::async(std::launch::async, [&writer, frame = std::move(out)]() mutable {
      writer.write(frame);
      return std::move(frame);
    });
    spent = std::move(in);
  }
  if (written.valid()) written.get();
  writer.close();
  reportProgress(progress, 1.0, "wrote " + settings.output);
}

}  // namespace weft
