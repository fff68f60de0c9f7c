#pragma once

#include <filesystem>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "clip/UvMap.h"
#include "common/Progress.h"
#include "io/Image.h"
#include "io/VideoWriter.h"
#include "prepare/Shading.h"
#include "retexture/ClipFrame.h"
#include "retexture/FabricTexture.h"

namespace weft {

class Clip;
class ColorConfig;
class ShadingEstimator;
struct ShadingFrame;

//! What `weft-cli render` does: one plain value from the GUI or the command line to the renderer
//! and the project file.
struct RenderSettings {
  TexturePlacement texture;
  //! A ShadingEstimator method, or "auto": normals where the clip has them, else blurred-luminance.
  ShadingMethod shading = ShadingMethod::Auto;
  //! Whether the shading takes the light's colour (ShadingColor), and the garment's own colour
  //! (linear RGB) that "garment" measures the light against.
  ShadingColor shadingColor = ShadingColor::Grey;
  std::array<double, 3> garmentColor{1, 1, 1};
  double featherPixels = 1.5;  //!< the garment's edge fades in over this many pixels inside it
  //! What the feather blends the new cloth with: "background", what lies behind the old cloth
  //! at the edge (garmentEdge), or "frame", the frame itself (its old cloth too).
  std::string edge = "background";
  //! Grain on the new cloth to match the plate's (clipGrain; nothing on a clean plate).
  bool grain = true;
  //! Motion blur of the new cloth along the cloth's motion (clothMotion), for a shutter open
  //! this many degrees of the frame interval, centred on the frame; 0: none.
  double shutterAngle = 0;
  std::string output;          //!< a video name (.mp4 ...) or a sequence pattern (####)
  std::string codec = "auto";  //!< a video's codec (VideoOptions)
  bool keepAudio = true;       //!< a video keeps the audio of the clip's source video
  int firstFrame = 0;          //!< index of the first frame to write
  int lastFrame = -1;          //!< index of the last frame to write (-1: the clip's last)
  int sequenceStart = 1001;    //!< number of the first file of a sequence output

  bool operator==(const RenderSettings& o) const;
};

//! Whether clipShading estimates the same shading under both settings (method and colour).
bool sameShading(const RenderSettings& a, const RenderSettings& b);
//! Whether retextureLayers gives the same layers under both, their shading aside (the edge, the
//! grain and the shutter).
bool sameLayers(const RenderSettings& a, const RenderSettings& b);

void to_json(nlohmann::json& j, const RenderSettings& s);
void from_json(const nlohmann::json& j, RenderSettings& s);
//! Throws weft::Error naming the setting when one cannot give a picture: a feather that is not
//! finite or is wider than 256 px, a sequence start outside 0-99999999 (the texture placement is
//! checked by FabricTexture).
void checkRenderSettings(const RenderSettings& s);

//! The cloth's scale for texture placement: the clip's cm_per_pixel, or else the paper's convention
//! of a 165 cm person, taken to fill the frame's height.
double clothCmPerPixel(const Clip& clip);

//! What a video output of frames firstFrame.. of the clip gets: the settings' codec, and the audio
//! of the clip's source video from the first frame's time on (unless keepAudio is off).
VideoOptions videoOptionsFor(const Clip& clip, const RenderSettings& settings);

//! The method "auto" stands for on this clip: "normals" where it has normals that are not the flat
//! stand-in (0, 0, 1) everywhere, else "blurred-luminance".
ShadingMethod shadingMethodFor(const Clip& clip, ShadingMethod method);

//! The shading estimate of `settings` (its method and colour) over the whole clip (every frame
//! observed, one frame in memory at a time), ready to give each frame's shading. Throws
//! weft::Error when the clip lacks what the method needs.
std::unique_ptr<ShadingEstimator> clipShading(const Clip& clip, const ColorConfig& colors,
                                              const std::filesystem::path& uvFolder,
                                              const RenderSettings& settings,
                                              const ProgressSink& progress);

//! The grain renderFrame adds, per channel in the clip's stored values: clipGrain when the
//! settings ask for grain, else none.
std::array<double, 3> renderGrain(const Clip& clip, const RenderSettings& settings);

//! The frame-sized images a frame's re-texture works in, kept from one frame to the next by a
//! job that renders many (runRender, the export, the GUI's preview), so that it allocates and
//! clears none of them again: about 200 MB for a 1080p frame.
struct RenderBuffers {
  Image inside;   //!< insideDistance
  Image edge;     //!< garmentEdge, empty for edge "frame"
  Image weight;   //!< compositeWeight
  Image shading;  //!< ShadingEstimator::shading
  Image cloth;    //!< renderCloth's result
  Image clothPixels;
  std::vector<size_t> covered;
  Image output;  //!< storage for renderFrame's result, which the caller may hand back
};

//! The new cloth of frame `in` as the render composites it (newCloth through the feathered mask,
//! its edge and holdout, motion-blurred when the settings ask), linear premultiplied RGBA, into
//! `buffers.cloth`; `buffers.edge` gets the garmentEdge it was composited with.
void renderCloth(const Clip& clip, const ClipFrame& in, const ShadingEstimator& shading,
                 const FabricTexture& texture, const RenderSettings& settings,
                 RenderBuffers& buffers);

//! The grain renderFrame adds to frame `in` where the new cloth covers it: `grain` (renderGrain)
//! times grainNoise times the cloth's alpha, in the clip's stored values. RGB.
Image grainLayer(const ClipFrame& in, const Image& cloth, const std::array<double, 3>& grain);

//! The frame `in` re-textured (in the clip's colour space, the garment composited over the frame
//! through its feathered mask and holdout, with `grain` (renderGrain) added to the new cloth,
//! everything else the input's own values): what runRender writes and the GUI's preview shows.
//! Its result is made in `buffers.output`'s memory.
Image renderFrame(const Clip& clip, const ColorConfig& colors, const ClipFrame& in,
                  const ShadingEstimator& shading, const FabricTexture& texture,
                  const RenderSettings& settings, const std::array<double, 3>& grain,
                  RenderBuffers& buffers);
//! renderFrame in buffers of its own, for a single frame.
Image renderFrame(const Clip& clip, const ColorConfig& colors, const ClipFrame& in,
                  const ShadingEstimator& shading, const FabricTexture& texture,
                  const RenderSettings& settings, const std::array<double, 3>& grain);

//! What renderFrame computes the frame from before the texture lookup, for a renderer that does
//! the rest elsewhere (the GUI's GPU preview, shaders/retexture.frag).
struct RetextureLayers {
  Image linear;      //!< the frame in the config's scene-linear space, RGB
  Image shading;     //!< RGB (a grey shading repeated)
  UvMap uv;          //!< cloth positions (pixels of arc length) and validity
  Image footprints;  //!< uvFootprints
  Image inside;      //!< insideDistance and the holdout (0 without one): 2 channels
  Image edge;        //!< garmentEdge (RGBA), or the frame and 0 coverage for edge "frame"
  Image motion;      //!< garmentMotion (2 channels), empty without motion blur
  double cmPerPixel = 1;
  double shutter = 0;                    //!< the share of the frame interval the shutter is open
  std::array<double, 3> grain{0, 0, 0};  //!< renderGrain
  int frame = 0;                         //!< the frame's index, which seeds the grain
};
RetextureLayers retextureLayers(const Clip& clip, const ClipFrame& in,
                                const ShadingEstimator& shading, const RenderSettings& settings,
                                const std::array<double, 3>& grain);

//! Re-textures the clip with the UV maps of `uvFolder` (a result's uv/): linearises each frame
//! with OCIO, estimates the garment's shading (over the whole clip, so that a farm's frame ranges
//! agree; frames stream, so memory does not grow with the clip's length), replaces the albedo by
//! the placed texture, composites over the frame through the feathered mask (and the holdout mask
//! where the clip has one), converts back to the clip's colour space and writes the frames. Pixels
//! outside the garment are the input's, unchanged. Throws weft::Error on bad input and Cancelled
//! when the sink asks to stop.
void runRender(const Clip& clip, const ColorConfig& colors, const std::filesystem::path& uvFolder,
               const RenderSettings& settings, const std::filesystem::path& cacheFolder,
               const ProgressSink& progress);

}  // namespace weft
