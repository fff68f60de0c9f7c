#pragma once

#include <string>

#include "common/Progress.h"
#include "io/Image.h"

namespace weft {

class Clip;
class ColorConfig;

//! What `weft-cli preview` writes: the clip's frames with one layer blended over them, to check
//! that masks and normals line up with the pictures.
struct PreviewSettings {
  std::string output;            //!< a video name (.mp4 ...) or a sequence pattern (####)
  std::string layer = "mask";    //!< "mask", "normals", "uv-grid" or "none"
  std::string uvFolder;          //!< for "uv-grid": a result's uv/ folder (one map per frame)
  float opacity = 0.5f;          //!< of the layer over the frame
  int firstFrame = 0;            //!< index of the first frame to write
  int lastFrame = -1;            //!< index of the last frame to write (-1: the clip's last)
  int sequenceStart = 1001;      //!< number of the first file of a sequence output

  bool operator==(const PreviewSettings& o) const {
    return output == o.output && layer == o.layer && uvFolder == o.uvFolder && opacity == o.opacity &&
           firstFrame == o.firstFrame && lastFrame == o.lastFrame &&
           sequenceStart == o.sequenceStart;
  }
};

//! Frame i with the layer blended over it (blended in linear light), in the clip's colour space.
//! The GUI's viewer shows exactly this. The "uv-grid" layer draws lines of constant u and v of
//! `uv` (frame i's UV map, 4 channels as in eval/UvMap.h), the way to see whether a map follows
//! the cloth's wrinkles and motion.
Image previewFrame(const Clip& clip, const ColorConfig& colors, int i, const std::string& layer,
                   float opacity, const Image* uv = nullptr);

//! Writes the preview; the blend happens in linear light and goes back to the clip's colour space.
//! Throws weft::Error on bad input and Cancelled when the sink asks to stop.
void runPreview(const Clip& clip, const ColorConfig& colors, const PreviewSettings& settings,
                const ProgressSink& progress);

}  // namespace weft
