#include "retexture/ClipFrame.h"

#include "clip/Clip.h"
#include "color/ColorConfig.h"
#include "retexture/Retexture.h"

namespace fs = std::filesystem;

namespace weft {

ClipFrame::ClipFrame(const Clip& clip, const ColorConfig& colors, const fs::path& uvFolder, int t,
                     bool withUv, bool withNormals, bool withMotion)
    : index(t), stored(clip.frame(t)), linear(stored), mask(clip.mask(t)) {
  colors.requireColorSpace(clip.settings().colorSpace, clipColorSpaceOrigin(clip));
  colors.convert(linear, clip.settings().colorSpace, colors.linearSpace());
  if (clip.has(ClipLayer::Holdout, t)) holdout = clip.holdout(t);
  if (withUv) uv = readUvMap(uvFolder, clip, t);
  if (withNormals) normals = clip.normals(t);
  if (withMotion) {
    const UvMap previous = t > 0 ? readUvMap(uvFolder, clip, t - 1) : UvMap();
    const UvMap next = t + 1 < clip.frameCount() ? readUvMap(uvFolder, clip, t + 1) : UvMap();
    motion =
        clothMotion(previous.empty() ? nullptr : &previous, uv, next.empty() ? nullptr : &next);
  }
}

ShadingFrame ClipFrame::shadingFrame() const {
  return ShadingFrame{linear, mask, uv.empty() ? nullptr : &uv,
                      normals.empty() ? nullptr : &normals};
}

}  // namespace weft
