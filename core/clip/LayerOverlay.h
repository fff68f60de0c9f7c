#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "common/EnumNames.h"
#include "common/Progress.h"
#include "io/Image.h"

namespace weft {

class Clip;
class ColorConfig;

//! The layers an overlay blends over the frames.
enum class OverlayLayer {
  None,
  Mask,
  Holdout,
  Normals,
  UvGrid,
  UvColours,
  FitQuality,
  FoldLines,
  FacingAway
};
inline const EnumNames<OverlayLayer>& enumNames(OverlayLayer) {
  static const EnumNames<OverlayLayer> names{"preview layer",
                                             {{OverlayLayer::None, "none"},
                                              {OverlayLayer::Mask, "mask"},
                                              {OverlayLayer::Holdout, "holdout"},
                                              {OverlayLayer::Normals, "normals"},
                                              {OverlayLayer::FacingAway, "facing-away"},
                                              {OverlayLayer::UvGrid, "uv-grid"},
                                              {OverlayLayer::UvColours, "uv-colours"},
                                              {OverlayLayer::FitQuality, "fit-quality"},
                                              {OverlayLayer::FoldLines, "fold-lines"}}};
  return names;
}

//! What `weft-cli preview` writes: the clip's frames with one layer blended over them, to check
//! that masks and normals line up with the pictures.
struct OverlaySettings {
  std::string output;  //!< a video name (.mp4 ...) or a sequence pattern (####)
  OverlayLayer layer = OverlayLayer::Mask;
  std::string uvFolder;      //!< for the UV layers: a result's uv/ folder (one map per frame)
  float opacity = 0.5f;      //!< of the layer over the frame
  float gridSpacing = 10;    //!< uv-grid: lines every this many of the map's typical pixel steps
  int firstFrame = 0;        //!< index of the first frame to write
  int lastFrame = -1;        //!< index of the last frame to write (-1: the clip's last)
  int sequenceStart = 1001;  //!< number of the first file of a sequence output

  bool operator==(const OverlaySettings& o) const;
};

void to_json(nlohmann::json& j, const OverlaySettings& s);
void from_json(const nlohmann::json& j, OverlaySettings& s);

//! What the UV layers draw from: frame i's UV map (4 channels as in clip/UvMap.h; a fit's, a
//! baseline's or the proxy's) and the fit's quality map (RESULT/quality: channel 0 the isometry
//! residual, 2 the fold lines).
struct OverlayMaps {
  const Image* uv = nullptr;
  const Image* quality = nullptr;
  float gridSpacing = 10;
};

//! Frame i with the layer blended over it (blended in linear light), in the clip's colour space.
//! The GUI's viewer shows exactly this. "uv-grid" draws lines of constant u and v, the way to see
//! whether a map follows the cloth's wrinkles and motion; "uv-colours" shows u and v as red and
//! green over the frame's range; "fit-quality" colours the residual of the isometry from green
//! (none) through yellow to red (1 and more); "fold-lines" marks in magenta where the normal
//! turns sharply between neighbours, where a fold may hide cloth and the map may jump;
//! "facing-away" washes in orange the garment's pixels whose normal points away from the camera,
//! cloth folded over that shows its back, where no fit follows it (it needs no fit result).
Image overlayFrame(const Clip& clip, const ColorConfig& colors, int i, OverlayLayer layer,
                   float opacity, const OverlayMaps& maps = {});

//! Writes the preview; the blend happens in linear light and goes back to the clip's colour space.
//! Throws weft::Error on bad input and Cancelled when the sink asks to stop.
void runOverlay(const Clip& clip, const ColorConfig& colors, const OverlaySettings& settings,
                const ProgressSink& progress);

}  // namespace weft
