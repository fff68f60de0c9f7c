#include "retexture/ClipFrame.h"

#include <functional>
#include <vector>

#include "clip/Clip.h"
#include "color/ColorConfig.h"
#include "common/Parallel.h"
#include "retexture/Retexture.h"

namespace fs = std::filesystem;

namespace weft {

ClipFrame::ClipFrame(const Clip& clip, const ColorConfig& colors, const fs::path& uvFolder, int t,
                     bool withUv, bool withNormals, bool withMotion)
    : ClipFrame(clip, colors, uvFolder, t, withUv, withNormals, withMotion, ClipFrame()) {}

ClipFrame::ClipFrame(const Clip& clip, const ColorConfig& colors, const fs::path& uvFolder, int t,
                     bool withUv, bool withNormals, bool withMotion, ClipFrame storage)
    : index(t) {
  colors.requireColorSpace(clip.settings().colorSpace, clipColorSpaceOrigin(clip));
  // The files read side by side, each decoder on one core; the longest first, so that the short
  // ones fill in after them.
  UvMap previous, next;
  std::vector<std::function<void()>> reads;
  ClipFrame& s = storage;
  if (withNormals) reads.push_back([&] { normals = clip.normals(t, std::move(s.normals)); });
  reads.push_back([&] { stored = clip.frame(t, std::move(s.stored)); });
  if (withUv) reads.push_back([&] { uv = readUvMap(uvFolder, clip, t, std::move(s.uv)); });
  reads.push_back([&] { mask = clip.mask(t, std::move(s.mask)); });
  if (clip.has(ClipLayer::Holdout, t))
    reads.push_back([&] { holdout = clip.holdout(t, std::move(s.holdout)); });
  if (withMotion && t > 0) reads.push_back([&] { previous = readUvMap(uvFolder, clip, t - 1); });
  if (withMotion && t + 1 < clip.frameCount())
    reads.push_back([&] { next = readUvMap(uvFolder, clip, t + 1); });
  parallelFor(static_cast<int>(reads.size()), [&](int i) { reads[i](); });
  // Linearised once all are read, so that it runs on every core (inside the reads it had one).
  if (stored.storedType == PixelType::UInt8) {
    linear = colors.convertedEightBit(stored, clip.settings().colorSpace, colors.linearSpace(),
                                      std::move(s.linear));
  } else {
    linear = std::move(s.linear);
    linear = stored;  // copied into the storage's memory
    colors.convert(linear, clip.settings().colorSpace, colors.linearSpace());
  }
  if (withMotion)
    motion =
        clothMotion(previous.empty() ? nullptr : &previous, uv, next.empty() ? nullptr : &next);
}

ShadingFrame ClipFrame::shadingFrame() const {
  return ShadingFrame{linear, mask, uv.empty() ? nullptr : &uv,
                      normals.empty() ? nullptr : &normals};
}

}  // namespace weft
