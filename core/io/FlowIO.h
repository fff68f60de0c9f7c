#pragma once

#include <filesystem>

#include "io/Image.h"

namespace weft {

//! Reads a Middlebury .flo optical-flow file into a 2-channel image (dx, dy in pixels).
//! Throws weft::Error naming the file when it is missing or not a valid .flo.
Image readFlow(const std::filesystem::path& path);

//! Writes a 2-channel flow image as a Middlebury .flo file, atomically.
void writeFlow(const std::filesystem::path& path, const Image& flow);

}  // namespace weft
