#pragma once

#include <vector>

#include "io/Image.h"

namespace weft {

//! How a texture lookup treats texels outside the image: the image repeats, its edge texels
//! extend, or they are 0 (a decal).
enum class TextureWrap { Periodic, Clamp, Black };

//! OpenImageIO's texture filter for a pixel's footprint (TextureSystem::texture with its default
//! MIP mode and bilinear probes: the footprint's ellipse, the one or two MIP levels its minor axis
//! picks, Gaussian-weighted probes along its major axis), done over MIP levels held in memory.
//! It gives TextureSystem's values to within rounding (test
//! FabricTexture.TheInMemoryFilterIsOiiosTextureSystem compares the two) at a fraction of its cost
//! per lookup, which has no tile cache and no options to go through: a 1080p garment is close to a
//! million lookups a frame. Read-only once made: any number of threads may look up at once.
class MipFilter {
 public:
  //! `levels`: RGBA, finest first, each half the size of the one before (rounded down, at least
  //! 1), as OIIO's make_texture writes them.
  explicit MipFilter(std::vector<Image> levels);

  //! RGBA at (s, t) (0-1 across the image, t down) for a pixel whose footprint spans (dsdx, dtdx)
  //! and (dsdy, dtdy) (texture coordinates per pixel), at most 32 times longer than it is wide
  //! (FabricTexture limits it to kMaxAnisotropy).
  void lookup(TextureWrap wrap, float s, float t, float dsdx, float dtdx, float dsdy, float dtdy,
              float rgba[4]) const;

 private:
  std::vector<Image> levels_;
};

}  // namespace weft
