#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "io/Image.h"

namespace weft {

//! The two ways DensePose IUV images are stored. Channel order below is as OpenCV reads a file
//! (B, G, R): legacy Caffe2 writes [part, U*255, V*255]; detectron2's quantised form is reversed,
//! [V*255, U*255, part].
enum class IuvLayout { LegacyCaffe2, Detectron2 };

//! A DensePose result: per pixel the body part (0 = background, 1-24 the legacy part charts)
//! and that part's chart coordinates U, V in [0, 1].
struct DensePoseIuv {
  int width = 0;
  int height = 0;
  IuvLayout layout = IuvLayout::LegacyCaffe2;
  std::vector<uint8_t> part;
  std::vector<float> u;
  std::vector<float> v;

  size_t index(int x, int y) const { return static_cast<size_t>(y) * width + x; }
};

//! Reads an IUV image, detecting its layout; throws weft::Error naming the file when it is neither
//! layout (part indices above 24, or indices damaged by JPEG compression).
DensePoseIuv readDensePose(const std::filesystem::path& path);

//! The IUV held by an 8-bit RGB image (file order, as readImage returns it); throws like
//! readDensePose.
DensePoseIuv densePoseFromImage(const Image& rgb, const std::string& name);

//! Decides the layout of 8-bit IUV samples (RGB file order, as readImage returns them); throws
//! weft::Error with `name` in the message when neither layout fits.
IuvLayout detectIuvLayout(const Image& rgb, const std::string& name);

//! Writes an IUV in the legacy Caffe2 layout as an 8-bit PNG, atomically.
void writeDensePose(const std::filesystem::path& path, const DensePoseIuv& iuv);

}  // namespace weft
