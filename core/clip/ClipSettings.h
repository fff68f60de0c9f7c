#pragma once

#include <array>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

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
  bool operator==(const NormalConvention& o) const {
    return xRight == o.xRight && yUp == o.yUp && zTowardsCamera == o.zTowardsCamera;
  }
};

//! The contents of clip.json: what the files of a clip folder cannot say themselves.
struct ClipSettings {
  double fps = 25.0;
  std::string colorSpace = "sRGB";  //!< of the frames, a name in the OCIO config
  NormalConvention normals;
  std::string sourceVideo;           //!< frames come from this video (relative to the clip) if set
  std::optional<double> cmPerPixel;  //!< physical scale at the clip's full resolution
  //! Sound for rendered videos: this file's first audio track (relative to the clip or absolute),
  //! from audioStartSeconds at frame 0. Set by an import from a video; a source_video's own sound
  //! is used otherwise.
  std::string audioFrom;
  double audioStartSeconds = 0;

  bool operator==(const ClipSettings& o) const {
    return fps == o.fps && colorSpace == o.colorSpace && normals == o.normals &&
           sourceVideo == o.sourceVideo && cmPerPixel == o.cmPerPixel && audioFrom == o.audioFrom &&
           audioStartSeconds == o.audioStartSeconds;
  }
};

void to_json(nlohmann::json& j, const ClipSettings& s);
//! Throws nlohmann::json exceptions on wrong types; readClipSettings turns them into weft::Error.
void from_json(const nlohmann::json& j, ClipSettings& s);

//! Reads clip.json; throws weft::Error naming the file and the key when it is malformed.
ClipSettings readClipSettings(const std::filesystem::path& path);
//! Writes clip.json atomically.
void writeClipSettings(const std::filesystem::path& path, const ClipSettings& settings);

}  // namespace weft
