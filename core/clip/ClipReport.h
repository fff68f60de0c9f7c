#pragma once

#include <string>
#include <vector>

namespace weft {

class Clip;
class ColorConfig;

//! What `weft-cli info` and the GUI say about a clip: what it holds, what is missing for fitting
//! and re-texturing, and what is inconsistent (each problem names the file).
struct ClipReport {
  std::vector<std::string> facts;
  std::vector<std::string> missing;
  std::vector<std::string> problems;

  bool ok() const { return problems.empty(); }
  //! The report as indented text, one finding a line.
  std::string text() const;
};

//! Where an image sequence's numbering jumps ("frames/: numbering jumps before frame 5"), or empty
//! when every frame follows the one before (a video always does). The flow would tie frames that
//! are not neighbours across a jump, so a fit refuses it and info reports it.
std::string numberingGap(const Clip& clip);

//! Reads every file of the clip once (headers for frames, whole files for layers) and reports.
ClipReport inspectClip(const Clip& clip, const ColorConfig& colors);

//! Whether the clip has what a fit needs on every frame: a garment mask and normals.
struct FitReadiness {
  int frames = 0, masks = 0, normals = 0;

  bool ready() const { return frames > 0 && masks == frames && normals == frames; }
  //! What is missing and how to make it ("" when ready), for the command line.
  std::string problem() const;
};

FitReadiness fitReadiness(const Clip& clip);

//! How tall the person is in pixels: DensePose's extent on frame 0, else the frame's height.
int personHeightPixels(const Clip& clip);

}  // namespace weft
