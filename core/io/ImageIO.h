#pragma once

#include <array>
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

//! What an EXR file says of its pixels' colour: the OCIO name of their colour space (a string
//! attribute "colorSpace": OIIO 2.4 keeps its own "oiio:ColorSpace" out of EXR files) and, for a
//! space with primaries, EXR's standard chromaticities (CIE xy of red, green, blue and white).
//! Other formats, and an empty label, get neither.
struct ColorLabel {
  std::string colorSpace;
  std::optional<std::array<float, 8>> chromaticities;

  //! Data (UV maps, normals, quality) written where no config is at hand: "Raw", the name the
  //! built-in and the ACES configs give their data space. Where a config is known,
  //! ColorConfig::label(color_role::kData) says its own name.
  static ColorLabel data() { return {"Raw", std::nullopt}; }
};

//! Reads any format OpenImageIO supports (PNG, JPEG, TIFF, EXR, ...), 1-4 channels, 8/16/32-bit.
//! Throws weft::Error naming the file and OIIO's reason when it is missing, unreadable or
//! truncated. The image is made in `storage`'s memory (Image::reusing): a job reading frame
//! after frame hands each one the image of a frame it is done with.
Image readImage(const std::filesystem::path& path, Image storage = {});
//! The value readImage gives code `k` (0-255) of an 8-bit file (OIIO's conversion, which is not
//! always k / 255.0f to the last bit).
float eightBitLevel(int k);

//! The most pixels an image may declare to be read (16384 x 16384, or $WEFT_MAX_IMAGE_PIXELS):
//! readImage and readImageInfo refuse larger ones, naming the file, before allocating anything.
size_t maxImagePixels();

//! Reads only the header of an image file; throws like readImage.
ImageInfo readImageInfo(const std::filesystem::path& path);

//! Writes an image atomically in the format its extension names, as `type` or else as the image's
//! own storedType (clamped to what the format can hold, e.g. PNG has no float), with `label` in
//! its header when it is an EXR.
void writeImage(const std::filesystem::path& path, const Image& image,
                std::optional<PixelType> type = std::nullopt, const ColorLabel& label = {});

//! writeImage for an image that is zero outside a part of it (a UV map, a matte): an OpenEXR file
//! stores only the box around the pixels that are not all zero (its data window, within a
//! display window of the image's size; readImage gives the zeros back), so that reading it takes
//! time in proportion to that box. Other formats store the whole image.
void writeImageCropped(const std::filesystem::path& path, const Image& image,
                       std::optional<PixelType> type = std::nullopt, const ColorLabel& label = {});

//! The colour label of an image file's header (empty where it has none); throws like readImage.
ColorLabel readColorLabel(const std::filesystem::path& path);

//! True when OpenImageIO has a reader for this file's extension.
bool isImageFile(const std::filesystem::path& path);

}  // namespace weft
