#pragma once

#include <array>
#include <cstdint>

#include "io/Image.h"

namespace weft {

class Clip;

//! Per-channel grain below this (in stored values, 0-1) is taken for none: 8-bit quantisation
//! alone measures about 0.3 of a code value.
constexpr double kGrainFloor = 0.5 / 255;

//! The frame's grain, per channel: the standard deviation of its noise in the stored values
//! (0-1), measured in its flattest regions (docs/retexture.md, "Grain"). 8 x 8 blocks are ranked
//! by the structure of a blurred copy, so that noise does not pick them; the noise of each of the
//! flattest half is the spread of a Laplacian residual that removes a plane from it; the median
//! over those blocks is the grain. Blocks that touch black or white (where noise clips) are not
//! used, nor, with `within`, blocks not wholly inside it (>= 0.5).
std::array<double, 3> measureGrain(const Image& stored, const Image* within = nullptr);

//! measureGrain of up to five frames spread over the clip, their median per channel; 0 where it
//! is below kGrainFloor.
std::array<double, 3> clipGrain(const Clip& clip);

//! The grain field that the render adds: a standard normal value for each pixel, channel and
//! frame, from a hash so that any frame range of a farm and the GPU preview
//! (shaders/retexture.frag, grainNoise) give the same grain.
float grainNoise(uint32_t frame, uint32_t x, uint32_t y, uint32_t channel);

}  // namespace weft
