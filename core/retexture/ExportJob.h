#pragma once

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "common/Progress.h"
#include "retexture/FabricTexture.h"
#include "retexture/RenderJob.h"

namespace weft {

class Clip;
class ColorConfig;

//! What `weft-cli export` writes for a compositor, one image sequence per pass under OUT/PASS/:
//! - stmap: float EXR in Nuke's STMap convention: R = s, G = t of the placed texture, normalised
//!   0-1 across the texture image with the origin at its bottom-left, linear, unfiltered (wrapped
//!   into 0-1 for a periodic texture); A = 1 on the garment;
//! - uv: the raw UV map (R = u, G = v in pixels of arc length, B = chart, A = valid);
//! - albedo: the placed texture on the garment, linear RGBA (premultiplied by the garment's
//! weight);
//! - shading: the garment's estimated shading, linear, one channel;
//! - matte: the re-textured garment alone, linear RGBA premultiplied by its feathered weight
//!   (holdouts cut out, motion-blurred as the render's), to composite over the plate in another
//!   package;
//! - grain: the grain the render adds to the new cloth (RenderSettings::grain), signed RGB in the
//!   clip's own values, to add after the matte is comped and converted to them;
//! - motion: the garment's motion (garmentMotion) as Nuke's motion vectors, pixels per frame with
//!   y up: forward in R, G, backward in B, A (for a blur of the compositor's own);
//! - grid: the fitted map's UV grid over the frame, in the clip's colour space (PNG frames, or
//!   OUT/grid/grid.mp4 with gridVideo).
struct ExportSettings {
  //! The texture placement, shading and frame range, as the render has them (its output, codec,
  //! feather and audio are the render's alone); the sequence start numbers the passes' files.
  RenderSettings render;
  //! All but motion, which computes the flow.
  std::vector<std::string> passes{"stmap", "uv", "albedo", "shading", "matte", "grain", "grid"};
  bool gridVideo = false;  //!< the grid pass as an H.264 video instead of frames

  bool operator==(const ExportSettings& o) const;
};

void to_json(nlohmann::json& j, const ExportSettings& s);
void from_json(const nlohmann::json& j, ExportSettings& s);

//! Throws weft::Error naming an unknown pass or bad input, Cancelled when the sink asks to stop.
void runExport(const Clip& clip, const ColorConfig& colors, const std::filesystem::path& uvFolder,
               const ExportSettings& settings, const std::filesystem::path& out,
               const std::filesystem::path& cacheFolder, const ProgressSink& progress);

}  // namespace weft
