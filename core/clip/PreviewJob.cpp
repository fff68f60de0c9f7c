#include "clip/PreviewJob.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "clip/Clip.h"
#include "color/ColorConfig.h"
#include "common/Error.h"
#include "eval/UvMap.h"
#include "io/FrameWriter.h"

namespace weft {

namespace {

// A magenta that stands out against skin, cloth and backgrounds alike.
constexpr float kMaskTint[3] = {0.85f, 0.05f, 0.55f};
constexpr float kGridColour[3] = {0.9f, 0.85f, 0.05f};
constexpr float kGridSpacing = 10;  // grid lines every 10 typical UV steps (about 10 pixels)

void drawGrid(const Image& uv, float opacity, Image& linear) {
  if (uv.width != linear.width || uv.height != linear.height || uv.channels < 4)
    throw Error("the UV map to draw is " + std::to_string(uv.width) + "x" + std::to_string(uv.height) +
                " with " + std::to_string(uv.channels) + " channels; the frame is " +
                std::to_string(linear.width) + "x" + std::to_string(linear.height) + " (needs 4 channels)");
  const float spacing = kGridSpacing * std::max(1e-6f, typicalUvStep(uv));
  for (int y = 0; y < linear.height; ++y)
    for (int x = 0; x < linear.width; ++x) {
      if (uv.at(x, y, 3) < 0.5f) continue;
      // Distance to the nearest line in UV units, over the pixel's own UV step: one pixel wide.
      float line = 0;
      for (int c = 0; c < 2; ++c) {
        const float g = uv.at(x, y, c) / spacing;
        const float distance = std::abs(g - std::round(g)) * kGridSpacing;
        line = std::max(line, std::clamp(1.0f - distance, 0.0f, 1.0f));
      }
      const float a = std::clamp(opacity, 0.0f, 1.0f) * line;
      for (int c = 0; c < 3; ++c) linear.at(x, y, c) = (1 - a) * linear.at(x, y, c) + a * kGridColour[c];
    }
}

void blendLayer(const Clip& clip, int i, const std::string& layer, float opacity, const Image* uv, Image& linear) {
  const float a = std::clamp(opacity, 0.0f, 1.0f);
  if (layer == "mask") {
    const Image mask = clip.mask(i);
    for (int y = 0; y < linear.height; ++y)
      for (int x = 0; x < linear.width; ++x)
        if (mask.at(x, y) >= 0.5f)
          for (int c = 0; c < 3; ++c)
            linear.at(x, y, c) = (1 - a) * linear.at(x, y, c) + a * kMaskTint[c];
  } else if (layer == "normals") {
    const Image normals = clip.normals(i);
    for (int y = 0; y < linear.height; ++y)
      for (int x = 0; x < linear.width; ++x) {
        const float len = std::abs(normals.at(x, y, 0)) + std::abs(normals.at(x, y, 1)) +
                          std::abs(normals.at(x, y, 2));
        if (len == 0.0f) continue;  // no normal here (outside the garment)
        for (int c = 0; c < 3; ++c) {
          const float colour = 0.5f * normals.at(x, y, c) + 0.5f;
          // Squared: roughly undoes the display curve, so the result reads as 0.5 n + 0.5.
          linear.at(x, y, c) = (1 - a) * linear.at(x, y, c) + a * colour * colour;
        }
      }
  } else if (layer == "uv-grid") {
    if (!uv) throw Error("the uv-grid layer needs a UV map (a fit result's uv/ folder)");
    drawGrid(*uv, opacity, linear);
  } else if (layer != "none") {
    throw Error("preview layer '" + layer + "' is unknown (use mask, normals, uv-grid or none)");
  }
}

}  // namespace

Image previewFrame(const Clip& clip, const ColorConfig& colors, int i, const std::string& layer,
                   float opacity, const Image* uv) {
  Image frame = clip.frame(i);
  if (layer == "none") return frame;
  const std::string space = clip.settings().colorSpace;
  colors.convert(frame, space, colors.linearSpace());
  blendLayer(clip, i, layer, opacity, uv, frame);
  colors.convert(frame, colors.linearSpace(), space);
  return frame;
}

void runPreview(const Clip& clip, const ColorConfig& colors, const PreviewSettings& settings,
                const ProgressSink& progress) {
  const int last = lastFrameOf(clip, settings.firstFrame, settings.lastFrame);
  std::vector<UvMap> maps;
  if (settings.layer == "uv-grid") {
    if (settings.uvFolder.empty()) throw Error("the uv-grid layer needs a fit result (--uv RESULT)");
    maps = readUvMaps(settings.uvFolder, clip);
  }
  FrameWriter writer(settings.output, clip.width(), clip.height(), clip.settings().fps,
                     settings.sequenceStart);
  const int total = last - settings.firstFrame + 1;
  for (int i = settings.firstFrame; i <= last; ++i) {
    const int done = i - settings.firstFrame;
    reportProgress(progress, static_cast<double>(done) / total,
                   "frame " + std::to_string(done + 1) + " of " + std::to_string(total));
    writer.write(previewFrame(clip, colors, i, settings.layer, settings.opacity, maps.empty() ? nullptr : &maps[i]));
  }
  writer.close();
  reportProgress(progress, 1.0, "wrote " + settings.output);
}

}  // namespace weft
