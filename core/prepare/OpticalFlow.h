#pragma once

#include "io/Image.h"

namespace weft {

//! Dense optical flow from `from` to `to` (colour frames of one size) by OpenCV's DIS (medium
//! preset, on the frames' grey levels): 2 channels, pixels of displacement.
Image disFlow(const Image& from, const Image& to);

//! Forward-backward consistency (Sundaram et al.): 1 on the mask's pixels whose forward flow the
//! backward flow takes back to where they started, i.e. that stay visible in the next frame.
Image flowConsistency(const Image& forward, const Image& backward, const Image& mask);

}  // namespace weft
