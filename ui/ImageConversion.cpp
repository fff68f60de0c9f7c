#include "ImageConversion.h"

#include <algorithm>
#include <cmath>

namespace weft::ui {

QImage toQImage(const Image& display) {
  QImage image(display.width, display.height, QImage::Format_RGB888);
  for (int y = 0; y < display.height; ++y) {
    uchar* row = image.scanLine(y);
    for (int x = 0; x < display.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const float v = display.at(x, y, std::min(c, display.channels - 1));
        row[3 * x + c] = static_cast<uchar>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
      }
  }
  return image;
}

}  // namespace weft::ui
