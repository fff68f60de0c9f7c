#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "common/Progress.h"
#include "retexture/FabricTexture.h"

namespace weft {

class Clip;
class ColorConfig;

//! What `weft-cli render` does: one plain value from the GUI or the command line to the renderer
//! and the project file.
struct RenderSettings {
  TexturePlacement texture;
  std::string shading = "blurred-luminance";  //!< or texture-median, bilateral, constant (Shading.h)
  double featherPixels = 1.5;    //!< the garment's edge fades in over this many pixels inside it
  std::string output;            //!< a video name (.mp4 ...) or a sequence pattern (####)
  int firstFrame = 0;            //!< index of the first frame to write
  int lastFrame = -1;            //!< index of the last frame to write (-1: the clip's last)
  int sequenceStart = 1001;      //!< number of the first file of a sequence output

  bool operator==(const RenderSettings& o) const;
};

void to_json(nlohmann::json& j, const RenderSettings& s);
void from_json(const nlohmann::json& j, RenderSettings& s);

//! The cloth's scale for texture placement: the clip's cm_per_pixel, or else the paper's convention
//! of a 165 cm person, taken to fill the frame's height.
double clothCmPerPixel(const Clip& clip);

//! Re-textures the clip with the UV maps of `uvFolder` (a result's uv/): linearises each frame
//! with OCIO, estimates the garment's shading (over the whole clip, so that a farm's frame ranges
//! agree), replaces the albedo by the placed texture, composites over the frame through the
//! feathered mask (and the holdout mask where the clip has one), converts back to the clip's
//! colour space and writes the frames. Pixels outside the garment are the input's, unchanged.
//! Throws weft::Error on bad input and Cancelled when the sink asks to stop.
void runRender(const Clip& clip, const ColorConfig& colors, const std::filesystem::path& uvFolder,
               const RenderSettings& settings, const std::filesystem::path& cacheFolder,
               const ProgressSink& progress);

}  // namespace weft
