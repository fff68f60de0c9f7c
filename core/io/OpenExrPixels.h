#pragma once

#include <filesystem>

#include "io/Image.h"

namespace weft {

//! Decodes the pixels of a plain scanline OpenEXR file (one part; R, G, B and A channels, all
//! half or all float, each sampled at every pixel; no compression, RLE, ZIPS or ZIP: what Weft
//! writes for UV maps, normals and passes) into `image` as floats, the data window's pixels at
//! (x, y) of it, which must hold them, with the channels in R, G, B, A order. Returns false,
//! having written nothing, for any other file (to be read by OIIO). Throws weft::Error naming the
//! file when its data are damaged or truncated.
//!
//! ZIP data are inflated by libdeflate rather than zlib, whose inflate was the largest single
//! cost of reading a frame's files for the render: a 1080p float UV map took 45 ms on one core
//! through OIIO and takes 12 here (docs/retexture.md, "Speed").
bool readPlainOpenExrPixels(const std::filesystem::path& path, Image& image, int x, int y);

}  // namespace weft
