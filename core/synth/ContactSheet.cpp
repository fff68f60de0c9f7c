#include "synth/ContactSheet.h"

#include <algorithm>
#include <cmath>

#include "clip/Clip.h"
#include "common/Error.h"
#include "io/ImageIO.h"

namespace fs = std::filesystem;

namespace weft {

void writeContactSheet(const fs::path& clipFolder, const fs::path& png, float gridCm) {
  const Clip clip = Clip::open(clipFolder);
  const int n = clip.frameCount(), w = clip.width(), h = clip.height();
  const double cmPerPixel = clip.settings().cmPerPixel.value_or(1.0);
  const int rows = std::min(4, n);
  Image sheet = Image::make(4 * w, rows * h, 3, 1.0f);
  sheet.storedType = PixelType::UInt8;
  for (int r = 0; r < rows; ++r) {
    const int i = rows == 1 ? 0 : r * (n - 1) / (rows - 1);
    const Image frame = clip.frame(i), normals = clip.normals(i);
    const Image uv = readImage(clipFolder / "gt/uv" / frameFileName(clip.frameNumber(i), ".exr"));
    float lo[2] = {1e30f, 1e30f}, hi[2] = {-1e30f, -1e30f};
    for (int p = 0; p < w * h; ++p)
      if (uv.pixels[4 * p + 3] > 0)
        for (int c = 0; c < 2; ++c) {
          lo[c] = std::min(lo[c], uv.pixels[4 * p + c]);
          hi[c] = std::max(hi[c], uv.pixels[4 * p + c]);
        }
    const float gridPx = static_cast<float>(gridCm / cmPerPixel);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const bool garment = uv.at(x, y, 3) > 0;
        bool line = false;
        for (int c = 0; c < 2 && garment; ++c) {
          const float g = uv.at(x, y, c) / gridPx;
          line |= std::abs(g - std::round(g)) < 0.5f / gridPx * 1.6f;
        }
        for (int c = 0; c < 3; ++c) {
          sheet.at(x, r * h + y, c) = frame.at(x, y, c);
          sheet.at(w + x, r * h + y, c) = garment ? 0.5f + 0.5f * normals.at(x, y, c) : 0.15f;
          const float col = c < 2 ? (uv.at(x, y, c) - lo[c]) / std::max(1e-6f, hi[c] - lo[c])
                                  : 0.25f + 0.5f * uv.at(x, y, 2);
          sheet.at(2 * w + x, r * h + y, c) = garment ? col : 0.15f;
          sheet.at(3 * w + x, r * h + y, c) = line ? (c == 1 ? 1.0f : 0.1f) : frame.at(x, y, c);
        }
      }
  }
  writeImage(png, sheet, PixelType::UInt8);
}

}  // namespace weft
