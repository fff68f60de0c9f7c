#pragma once

#include <filesystem>

#include "clip/UvMap.h"
#include "io/Image.h"
#include "prepare/Shading.h"

namespace weft {

class Clip;
class ColorConfig;

//! One frame of a clip as the re-texturing jobs read it: the frame as stored and in linear RGB,
//! its mask and holdout, and its UV map, normals and motion when asked for.
struct ClipFrame {
  ClipFrame(const Clip& clip, const ColorConfig& colors, const std::filesystem::path& uvFolder,
            int t, bool withUv, bool withNormals, bool withMotion = false);
  //! The same, its images made in the memory of `storage` (a frame the caller is done with), so
  //! that a job reading frame after frame allocates and clears no frame-sized image again.
  ClipFrame(const Clip& clip, const ColorConfig& colors, const std::filesystem::path& uvFolder,
            int t, bool withUv, bool withNormals, bool withMotion, ClipFrame storage);
  ClipFrame() = default;  //!< no frame: storage for one read later
  ShadingFrame shadingFrame() const;

  int index = 0;  //!< the frame's index in the clip
  Image stored;
  Image linear;
  Image mask;
  Image holdout;  //!< empty unless every frame of the clip has one
  UvMap uv;       //!< empty unless asked for
  Image normals;  //!< empty unless asked for
  Image motion;   //!< clothMotion from the neighbours' maps, empty unless asked for (with uv)
};

}  // namespace weft
