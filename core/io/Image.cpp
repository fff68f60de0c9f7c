#include "io/Image.h"

namespace weft {

Image Image::make(int width, int height, int channels, float fill) {
  Image image;
  image.width = width;
  image.height = height;
  image.channels = channels;
  image.pixels.assign(static_cast<size_t>(width) * height * channels, fill);
  return image;
}

}  // namespace weft
