#include "clip/LayerOverlay.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "clip/Clip.h"
#include "clip/UvMap.h"
#include "color/ColorConfig.h"
#include "common/Error.h"
#include "common/JsonFields.h"
#include "io/FrameWriter.h"
#include "io/ImageIO.h"

namespace fs = std::filesystem;

namespace weft {

namespace {
struct OverlayFields {
  template <typename S, typename F>
  void operator()(S& s, F&& f) const {
    f("output", s.output);
    f("layer", s.layer);
    f("uv_folder", s.uvFolder);
    f("opacity", s.opacity);
    f("grid_spacing", s.gridSpacing);
    f("first_frame", s.firstFrame);
    f("last_frame", s.lastFrame);
    f("sequence_start", s.sequenceStart);
  }
};
}  // namespace

void to_json(nlohmann::json& j, const OverlaySettings& s) {
  fieldsToJson(j, s, OverlayFields{});
}
void from_json(const nlohmann::json& j, OverlaySettings& s) {
  fieldsFromJson(j, s, OverlayFields{});
}
bool OverlaySettings::operator==(const OverlaySettings& o) const {
  return nlohmann::json(*this) == nlohmann::json(o);
}

namespace {

// A magenta that stands out against skin, cloth and backgrounds alike.
constexpr float kMaskTint[3] = {0.85f, 0.05f, 0.55f};
constexpr float kHoldoutTint[3] = {0.05f, 0.75f, 0.85f};     // what is in front: not the mask's hue
constexpr float kFacingAwayTint[3] = {0.95f, 0.45f, 0.02f};  // orange: apart from the fold lines
constexpr float kGridColour[3] = {0.9f, 0.85f, 0.05f};
void checkMap(const Image& map, int channels, const Image& linear, const char* what) {
  if (map.width != linear.width || map.height != linear.height || map.channels < channels)
    throw Error(std::string("the ") + what + " to draw is " + std::to_string(map.width) + "x" +
                std::to_string(map.height) + " with " + std::to_string(map.channels) +
                " channels; the frame is " + std::to_string(linear.width) + "x" +
                std::to_string(linear.height) + " (needs " + std::to_string(channels) +
                " channels)");
}

void drawGrid(const Image& uv, float opacity, float gridSpacing, Image& linear) {
  checkMap(uv, 4, linear, "UV map");
  const float stepsApart = std::max(2.0f, gridSpacing);  // lines this many typical map steps apart
  const float spacing = stepsApart * std::max(1e-6f, typicalUvStep(uv));
  for (int y = 0; y < linear.height; ++y)
    for (int x = 0; x < linear.width; ++x) {
      if (uv.at(x, y, 3) < 0.5f) continue;
      // Distance to the nearest line in UV units, over the pixel's own UV step: one pixel wide.
      float line = 0;
      for (int c = 0; c < 2; ++c) {
        const float g = uv.at(x, y, c) / spacing;
        const float distance = std::abs(g - std::round(g)) * stepsApart;
        line = std::max(line, std::clamp(1.0f - distance, 0.0f, 1.0f));
      }
      const float a = std::clamp(opacity, 0.0f, 1.0f) * line;
      for (int c = 0; c < 3; ++c)
        linear.at(x, y, c) = (1 - a) * linear.at(x, y, c) + a * kGridColour[c];
    }
}

// u and v over the frame's range as red and green (squared, so they read linearly on screen).
void drawUvColours(const Image& uv, float a, Image& linear) {
  checkMap(uv, 4, linear, "UV map");
  float lo[2] = {1e30f, 1e30f}, hi[2] = {-1e30f, -1e30f};
  for (int y = 0; y < uv.height; ++y)
    for (int x = 0; x < uv.width; ++x)
      if (uv.at(x, y, 3) > 0.5f)
        for (int c = 0; c < 2; ++c)
          lo[c] = std::min(lo[c], uv.at(x, y, c)), hi[c] = std::max(hi[c], uv.at(x, y, c));
  for (int y = 0; y < uv.height; ++y)
    for (int x = 0; x < uv.width; ++x) {
      if (uv.at(x, y, 3) <= 0.5f) continue;
      for (int c = 0; c < 3; ++c) {
        const float v = c < 2 ? (uv.at(x, y, c) - lo[c]) / std::max(1e-6f, hi[c] - lo[c]) : 0.1f;
        linear.at(x, y, c) = (1 - a) * linear.at(x, y, c) + a * v * v;
      }
    }
}

// Green (no distortion) through yellow to red (a residual of 1 or more).
void drawQuality(const Image& quality, float a, Image& linear) {
  checkMap(quality, 1, linear, "quality map");
  for (int y = 0; y < quality.height; ++y)
    for (int x = 0; x < quality.width; ++x) {
      const float q = quality.at(x, y, 0);
      if (!(q > 0)) continue;  // outside the garment
      const float t = std::min(1.0f, q);
      const float colour[3] = {std::min(1.0f, 2 * t), std::min(1.0f, 2 * (1 - t)), 0.05f};
      for (int c = 0; c < 3; ++c)
        linear.at(x, y, c) = (1 - a) * linear.at(x, y, c) + a * colour[c] * colour[c];
    }
}

// Magenta where the quality map marks a fold line (channel 2: the normal's turn there).
void drawFoldLines(const Image& quality, float a, Image& linear) {
  checkMap(quality, 3, linear,
           "quality map (fits before Weft marked fold lines have 2 channels: "
           "fit again)");
  constexpr float kFoldTint[3] = {0.9f, 0.02f, 0.8f};  // linear
  for (int y = 0; y < quality.height; ++y)
    for (int x = 0; x < quality.width; ++x)
      if (quality.at(x, y, 2) > 0)
        for (int c = 0; c < 3; ++c)
          linear.at(x, y, c) = (1 - a) * linear.at(x, y, c) + a * kFoldTint[c];
}

void blendLayer(const Clip& clip, int i, OverlayLayer layer, float opacity, const OverlayMaps& maps,
                Image& linear) {
  const float a = std::clamp(opacity, 0.0f, 1.0f);
  if (layer == OverlayLayer::Mask || layer == OverlayLayer::Holdout) {
    const bool holdout = layer == OverlayLayer::Holdout;
    const Image matte = holdout ? clip.holdout(i) : clip.mask(i);
    const float* tint = holdout ? kHoldoutTint : kMaskTint;
    for (int y = 0; y < linear.height; ++y)
      for (int x = 0; x < linear.width; ++x)
        if (matte.at(x, y) >= 0.5f)
          for (int c = 0; c < 3; ++c)
            linear.at(x, y, c) = (1 - a) * linear.at(x, y, c) + a * tint[c];
  } else if (layer == OverlayLayer::Normals) {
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
  } else if (layer == OverlayLayer::FacingAway) {
    const Image normals = clip.normals(i), mask = clip.mask(i);
    const NormalConvention& convention = clip.settings().normals;
    for (int y = 0; y < linear.height; ++y)
      for (int x = 0; x < linear.width; ++x)
        if (mask.at(x, y) >= 0.5f && convention.facesAway(normals.at(x, y, 2)))
          for (int c = 0; c < 3; ++c)
            linear.at(x, y, c) = (1 - a) * linear.at(x, y, c) + a * kFacingAwayTint[c];
  } else if (layer == OverlayLayer::UvGrid || layer == OverlayLayer::UvColours) {
    if (!maps.uv)
      throw Error(std::string("the ") + nameOf(layer) +
                  " layer needs a UV map (a fit result's uv/ folder)");
    if (layer == OverlayLayer::UvGrid)
      drawGrid(*maps.uv, opacity, maps.gridSpacing, linear);
    else
      drawUvColours(*maps.uv, a, linear);
  } else if (layer == OverlayLayer::FitQuality || layer == OverlayLayer::FoldLines) {
    if (!maps.quality)
      throw Error(std::string("the ") + nameOf(layer) +
                  " layer needs a fit result (its quality/ folder)");
    if (layer == OverlayLayer::FitQuality)
      drawQuality(*maps.quality, a, linear);
    else
      drawFoldLines(*maps.quality, a, linear);
  }
}

}  // namespace

Image overlayFrame(const Clip& clip, const ColorConfig& colors, int i, OverlayLayer layer,
                   float opacity, const OverlayMaps& maps) {
  Image frame = clip.frame(i);
  if (layer == OverlayLayer::None) return frame;
  const std::string space = clip.settings().colorSpace;
  colors.requireColorSpace(space, clipColorSpaceOrigin(clip));
  colors.convert(frame, space, colors.linearSpace());
  blendLayer(clip, i, layer, opacity, maps, frame);
  colors.convert(frame, colors.linearSpace(), space);
  return frame;
}

void runOverlay(const Clip& clip, const ColorConfig& colors, const OverlaySettings& settings,
                const ProgressSink& progress) {
  const int last = lastFrameOf(clip, settings.firstFrame, settings.lastFrame);
  const bool readsQuality =
      settings.layer == OverlayLayer::FitQuality || settings.layer == OverlayLayer::FoldLines;
  const bool needsUv = settings.layer == OverlayLayer::UvGrid ||
                       settings.layer == OverlayLayer::UvColours || readsQuality;
  if (needsUv && settings.uvFolder.empty())
    throw Error(std::string("the ") + nameOf(settings.layer) +
                " layer needs a fit result (--uv RESULT)");
  const fs::path qualityFolder = fs::path(settings.uvFolder).parent_path() / "quality";
  FrameWriter writer(settings.output, clip.width(), clip.height(), clip.settings().fps,
                     settings.sequenceStart);
  writer.setColorLabel(colors.label(clip.settings().colorSpace));
  const int total = last - settings.firstFrame + 1;
  for (int i = settings.firstFrame; i <= last; ++i) {
    const int done = i - settings.firstFrame;
    reportProgress(progress, static_cast<double>(done) / total,
                   "frame " + std::to_string(done + 1) + " of " + std::to_string(total));
    // One frame's maps at a time, so memory does not grow with the clip.
    const UvMap uv = needsUv && !readsQuality ? readUvMap(settings.uvFolder, clip, i) : UvMap();
    const Image quality =
        readsQuality ? readImage(qualityFolder / frameFileName(clip.frameNumber(i), ".exr"))
                     : Image();
    OverlayMaps maps{uv.pixels.empty() ? nullptr : &uv, quality.pixels.empty() ? nullptr : &quality,
                     settings.gridSpacing};
    writer.write(overlayFrame(clip, colors, i, settings.layer, settings.opacity, maps));
  }
  writer.close();
  reportProgress(progress, 1.0, "wrote " + settings.output);
}

}  // namespace weft
