#include "io/Image.h"

#include <algorithm>

#include "common/Parallel.h"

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

void clearOutside(Image& image, int x, int y, int width, int height) {
  const size_t row = size_t(image.width) * image.channels;
  const size_t left = size_t(x) * image.channels, right = size_t(x + width) * image.channels;
  parallelRows(image.height, [&](int first, int last) {
    for (int r = first; r < last; ++r) {
      float* values = &image.pixels[size_t(r) * row];
      if (width <= 0 || r < y || r >= y + height) {
        std::fill(values, values + row, 0.0f);
      } else {
        std::fill(values, values + left, 0.0f);
        std::fill(values + right, values + row, 0.0f);
      }
    }
  });
}

int colourBin(const Image& rgb, int x, int y) {
  int bin = 0;
  for (int c = 0; c < 3; ++c)
    bin = bin * kColourLevels +
          std::clamp(static_cast<int>(rgb.at(x, y, c) * kColourLevels), 0, kColourLevels - 1);
  return bin;
}

}  // namespace weft
