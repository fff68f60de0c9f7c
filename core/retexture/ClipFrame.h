#pragma once

#include <filesystem>

#include "clip/UvMap.h"
#include "io/Image.h"
#include "prepare/Shading.h"

namespace weft {

class Clip;
class ColorConfig;

//! One frame of a clip as the re-texturing jobs read it: the frame as stored and in linear RGB,
//! its mask and holdout, and its UV map and normals when asked for.
struct ClipFrame {
  ClipFrame(const Clip& clip, const ColorConfig& colors, const std::filesystem::path& uvFolder,
            int t, bool withUv, bool withNormals);
  ShadingFrame shadingFrame() const;

  Image stored;
  Image linear;
  Image mask;
  Image holdout;  //!< empty unless every frame of the clip has one
  UvMap uv;       //!< empty unless asked for
  Image normals;  //!< empty unless asked for
};

}  // namespace weft
