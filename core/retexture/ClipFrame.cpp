#include "retexture/ClipFrame.h"

#include "clip/Clip.h"
#include "color/ColorConfig.h"

namespace fs = std::filesystem;

namespace weft {

ClipFrame::ClipFrame(const Clip& clip, const ColorConfig& colors, const fs::path& uvFolder, int t,
                     bool withUv, bool withNormals)
    : stored(clip.frame(t)), linear(stored), mask(clip.mask(t)) {
  colors.requireColorSpace(clip.settings().colorSpace, clipColorSpaceOrigin(clip));
  colors.convert(linear, clip.settings().colorSpace, colors.linearSpace());
  if (clip.has(ClipLayer::Holdout, t)) holdout = clip.holdout(t);
  if (withUv) uv = readUvMap(uvFolder, clip, t);
  if (withNormals) normals = clip.normals(t);
}

ShadingFrame ClipFrame::shadingFrame() const {
  return ShadingFrame{linear, mask, uv.empty() ? nullptr : &uv,
                      normals.empty() ? nullptr : &normals};
}

}  // namespace weft
