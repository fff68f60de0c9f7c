#pragma once

#include <string>

#include "synth/Body.h"

namespace weft::synth {

//! The world box a garment fills over the whole clip (x right, y up, z towards the camera).
struct Bounds {
  float x0 = 0, x1 = 0, y0 = 0, y1 = 0, zFront = 0;
};

//! A body part that passes in front of the garment, so that its pixels are not the cloth and its
//! motion is not the cloth's: "arm" (a forearm raised from below the frame with its hand, 4 cm
//! thick) or "hand" (a hand on a short wrist). It is in view for `share` of the clip's frames,
//! the middle ones, and its hand sweeps through the garment's middle at 3 cm a frame (over at
//! most 60% of its width), always nearer the camera than any point of the cloth.
class Occluder {
 public:
  //! Throws weft::Error for a kind other than none, arm or hand, or a share outside 0-1.
  Occluder(const std::string& kind, double share, int frames, const Bounds& garment);

  //! The capsules in front of the garment in frame f (empty when it is out of view).
  Body at(int frame) const;

 private:
  std::string kind_;
  int first_ = 0, count_ = 0;
  Bounds garment_;
};

}  // namespace weft::synth
