#pragma once

#include "io/Image.h"

namespace weft {

//! A mask carried from one frame to the next in the manner of Video SnapCut (Bai et al. 2009):
//! overlapping windows along the mask's edge, each with a colour model of the garment and of what
//! is around it (histograms, from `from` and `mask`) and a shape prior (the mask carried by the
//! flow), moved along the flow to `to`. In each window a pixel's garment probability is the carried
//! mask where the window's colours do not tell garment from background, and the colour model's
//! verdict where they do, more so the farther the pixel lies from the carried edge (growing the
//! mask only where the whole frame's colour model agrees); the windows are blended, and the mask
//! is where that is above one half. Inside and outside the band of
//! windows the carried mask stands. Frames are display-encoded RGB of one size.
Image snapCutMask(const Image& mask, const Image& from, const Image& to);

}  // namespace weft
