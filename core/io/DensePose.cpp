#include "io/DensePose.h"

#include <cctype>
#include <cmath>
#include <string>

#include "common/Error.h"
#include "io/ImageIO.h"

namespace weft {

namespace {

constexpr int kMaxPart = 24;

// In RGB file order (what readImage returns) legacy keeps the part in B, detectron2 in R.
int partChannel(IuvLayout layout) {
  return layout == IuvLayout::LegacyCaffe2 ? 2 : 0;
}

struct ChannelCheck {
  bool partIndicesValid = true;  // every value is an integer in 0..24
  size_t backgroundWithUv = 0;   // pixels with part 0 but non-zero U or V
};

ChannelCheck check(const Image& rgb, int partC) {
  ChannelCheck result;
  const int uvA = 1, uvB = 2 - partC;
  for (int y = 0; y < rgb.height; ++y) {
    for (int x = 0; x < rgb.width; ++x) {
      const int p = static_cast<int>(std::lround(rgb.at(x, y, partC) * 255.0f));
      if (p > kMaxPart) result.partIndicesValid = false;
      if (p == 0 && (rgb.at(x, y, uvA) > 0.0f || rgb.at(x, y, uvB) > 0.0f))
        ++result.backgroundWithUv;
    }
  }
  return result;
}

}  // namespace

IuvLayout detectIuvLayout(const Image& rgb, const std::string& name) {
  if (rgb.channels < 3 || rgb.storedType != PixelType::UInt8)
    throw Error(name + ": a DensePose IUV image must be 8-bit with 3 channels");
  const ChannelCheck legacy = check(rgb, partChannel(IuvLayout::LegacyCaffe2));
  const ChannelCheck detectron = check(rgb, partChannel(IuvLayout::Detectron2));
  if (!legacy.partIndicesValid && !detectron.partIndicesValid) {
    throw Error(name +
                ": not a DensePose IUV image: part indices above 24 in both layouts (a JPEG-"
                "compressed or colour-mapped IUV cannot be used; export it as PNG)");
  }
  if (legacy.partIndicesValid && detectron.partIndicesValid) {
    // Both channels look like indices (U or V small everywhere): the part channel is the one
    // whose zeros are background, with U and V zero there too.
    return legacy.backgroundWithUv <= detectron.backgroundWithUv ? IuvLayout::LegacyCaffe2
                                                                 : IuvLayout::Detectron2;
  }
  return legacy.partIndicesValid ? IuvLayout::LegacyCaffe2 : IuvLayout::Detectron2;
}

DensePoseIuv readDensePose(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".jpg" || ext == ".jpeg")
    throw Error(path.string() +
                ": a JPEG cannot hold a DensePose IUV (compression damages the "
                "part indices); export it as PNG");
  return densePoseFromImage(readImage(path), path.string());
}

DensePoseIuv densePoseFromImage(const Image& rgb, const std::string& name) {
  if (rgb.channels < 3)
    throw Error(name + ": a DensePose IUV needs 3 channels, this has " +
                std::to_string(rgb.channels));
  DensePoseIuv iuv;
  iuv.layout = detectIuvLayout(rgb, name);
  iuv.width = rgb.width;
  iuv.height = rgb.height;
  const size_t n = static_cast<size_t>(rgb.width) * rgb.height;
  iuv.part.resize(n);
  iuv.u.resize(n);
  iuv.v.resize(n);
  const int partC = partChannel(iuv.layout);
  const int vC = 2 - partC;
  for (int y = 0; y < rgb.height; ++y) {
    for (int x = 0; x < rgb.width; ++x) {
      const size_t i = iuv.index(x, y);
      iuv.part[i] = static_cast<uint8_t>(std::lround(rgb.at(x, y, partC) * 255.0f));
      iuv.u[i] = rgb.at(x, y, 1);
      iuv.v[i] = rgb.at(x, y, vC);
    }
  }
  return iuv;
}

void writeDensePose(const std::filesystem::path& path, const DensePoseIuv& iuv) {
  Image rgb = Image::make(iuv.width, iuv.height, 3);
  rgb.storedType = PixelType::UInt8;
  for (int y = 0; y < iuv.height; ++y) {
    for (int x = 0; x < iuv.width; ++x) {
      const size_t i = iuv.index(x, y);
      rgb.at(x, y, 0) = std::round(iuv.v[i] * 255.0f) / 255.0f;
      rgb.at(x, y, 1) = std::round(iuv.u[i] * 255.0f) / 255.0f;
      rgb.at(x, y, 2) = iuv.part[i] / 255.0f;
    }
  }
  writeImage(path, rgb, PixelType::UInt8);
}

}  // namespace weft
