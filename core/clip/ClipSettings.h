#pragma once

#include <array>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

#include "color/ColorConfig.h"

namespace weft {

//! How a clip's normal maps are written: the direction each stored axis points. Weft's default is
//! camera space with x right, y up, z towards the camera (what most estimators write).
struct NormalConvention {
  bool xRight = true;
  bool yUp = true;
  bool zTowardsCamera = true;

  //! Signs that take a stored normal into the image frame (x right, y down, z towards the camera).
  std::array<float, 3> toImageFrame() const {
    return {xRight ? 1.0f : -1.0f, yUp ? -1.0f : 1.0f, zTowardsCamera ? 1.0f : -1.0f};
  }
  //! Whether a stored normal whose z component is `z` points away from the camera: the garment
  //! shows its back there (cloth folded over), which one continuous map of the visible surface
  //! cannot represent (docs/method.md, "Folds that hide cloth").
  bool facesAway(float z) const { return toImageFrame()[2] * z < 0; }
  bool operator==(const NormalConvention& o) const {
    return xRight == o.xRight && yUp == o.yUp && zTowardsCamera == o.zTowardsCamera;
  }
};

//! Sound for rendered videos: this file's first audio track (relative to the clip or absolute),
//! from startSeconds at frame 0. Set by an import from a video; a source_video's own sound is used
//! otherwise.
struct ClipAudio {
  std::string file;
  double startSeconds = 0;
};

//! The contents of clip.json: what the files of a clip folder cannot say themselves.
struct ClipSettings {
  double fps = 25.0;
  //! The frames' colour space: a space, role or alias of the OCIO config (the default, the
  //! color_picking role, is sRGB - Texture in the ACES configs and sRGB in the built-in one).
  std::string colorSpace = color_role::kImages;
  NormalConvention normals;
  std::string sourceVideo;           //!< frames come from this video (relative to the clip) if set
  std::optional<double> cmPerPixel;  //!< physical scale at the clip's full resolution
  ClipAudio audio;

  bool operator==(const ClipSettings& o) const;
};

void to_json(nlohmann::json& j, const NormalConvention& s);
void from_json(const nlohmann::json& j, NormalConvention& s);
void to_json(nlohmann::json& j, const ClipAudio& s);
void from_json(const nlohmann::json& j, ClipAudio& s);
//! clip.json's keys, with `version`; keys that hold nothing (no source video, scale or sound) are
//! left out.
void to_json(nlohmann::json& j, const ClipSettings& s);
//! Strict: throws weft::Error naming an unknown key or a bad value.
void from_json(const nlohmann::json& j, ClipSettings& s);

//! Reads clip.json; throws weft::Error naming the file and the key when it is malformed.
ClipSettings readClipSettings(const std::filesystem::path& path);
//! Writes clip.json atomically.
void writeClipSettings(const std::filesystem::path& path, const ClipSettings& settings);

}  // namespace weft
