#pragma once

#include <filesystem>
#include <string>

namespace weft::test {

//! What writeFoldClip makes: a small clip of a striped cloth with diagonal folds
//! (z = a sin(k (x + y) / sqrt 2)) sliding to the right, with exact normals, masks, a
//! DensePose-like IUV and flow, so tests have real data with known answers.
struct FoldClipOptions {
  int width = 64;
  int height = 48;
  int frames = 3;
  int shiftPerFrame = 2;  //!< pixels the cloth moves right each frame
  bool video = false;     //!< frames in clip.mp4 instead of frames/
  std::string frameExtension = ".png";
  bool flow = true;
};

//! Writes the clip folder (created if needed).
void writeFoldClip(const std::filesystem::path& folder, const FoldClipOptions& options = {});

}  // namespace weft::test
