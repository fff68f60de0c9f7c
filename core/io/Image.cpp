#include "io/Image.h"

#include <algorithm>

namespace weft {

Image Image::make(int width, int height, int channels, float fill) {
  Image image;
  image.width = width;
  image.height = height;
  image.channels = channels;
  image.pixels.assign(static_cast<size_t>(width) * height * channels, fill);
  return image;
}

Image Image::reusing(Image storage, int width, int height, int channels) {
  storage.width = width;
  storage.height = height;
  storage.channels = channels;
  storage.storedType = PixelType::Float;
  storage.pixels.resize(static_cast<size_t>(width) * height * channels);
  return storage;
}

int colourBin(const Image& rgb, int x, int y) {
  int bin = 0;
  for (int c = 0; c < 3; ++c)
    bin = bin * kColourLevels +
          std::clamp(static_cast<int>(rgb.at(x, y, c) * kColourLevels), 0, kColourLevels - 1);
  return bin;
}

}  // namespace weft
