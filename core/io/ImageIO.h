#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "io/Image.h"

namespace weft {

//! The size and layout of an image file, read from its header only.
struct ImageInfo {
  int width = 0;
  int height = 0;
  int channels = 0;
  PixelType storedType = PixelType::Float;
};

//! Reads any format OpenImageIO supports (PNG, JPEG, TIFF, EXR, ...), 1-4 channels, 8/16/32-bit.
//! Throws weft::Error naming the file and OIIO's reason when it is missing, unreadable or
//! truncated.
Image readImage(const std::filesystem::path& path);

//! Reads only the header of an image file; throws like readImage.
ImageInfo readImageInfo(const std::filesystem::path& path);

//! Writes an image atomically in the format its extension names, as `type` or else as the image's
//! own storedType (clamped to what the format can hold, e.g. PNG has no float).
void writeImage(const std::filesystem::path& path, const Image& image,
                std::optional<PixelType> type = std::nullopt);

//! True when OpenImageIO has a reader for this file's extension.
bool isImageFile(const std::filesystem::path& path);

}  // namespace weft
