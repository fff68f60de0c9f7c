#pragma once

#include <cstddef>
#include <vector>

namespace weft {

//! The storage types of image files Weft reads and writes.
enum class PixelType { UInt8, UInt16, Half, Float };

//! One image in memory, as core passes it between stages: float samples, interleaved channels,
//! rows from the top. Integer files map to [0, 1]; `storedType` remembers the file's own type so
//! that writing without asking for another type round-trips it exactly.
struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<float> pixels;
  PixelType storedType = PixelType::Float;

  //! A width x height image of `channels` channels, every sample set to `fill`.
  static Image make(int width, int height, int channels, float fill = 0.0f);
  //! A width x height image of `channels` channels in the memory of `storage` (an image of an
  //! earlier frame), so that a frame-sized buffer is neither allocated nor cleared again: its
  //! samples are what `storage` held (0 beyond it), for a function that writes every one.
  static Image reusing(Image storage, int width, int height, int channels);

  bool empty() const { return pixels.empty(); }
  size_t index(int x, int y, int c = 0) const {
    return (static_cast<size_t>(y) * width + x) * channels + c;
  }
  float& at(int x, int y, int c = 0) { return pixels[index(x, y, c)]; }
  float at(int x, int y, int c = 0) const { return pixels[index(x, y, c)]; }
  bool sameSize(const Image& other) const { return width == other.width && height == other.height; }
};

//! Sets every sample of `image` outside the box of `width` x `height` pixels at (x, y), which lies
//! within it, to 0 (all of them for an empty box): what a function writing the box alone into a
//! reused image (Image::reusing) clears around it.
void clearOutside(Image& image, int x, int y, int width, int height);

//! Rec. 709's luminance of linear RGB (the same weights give the luma of encoded values).
template <typename T>
T rec709Luminance(T r, T g, T b) {
  return T(0.2126) * r + T(0.7152) * g + T(0.0722) * b;
}

//! The colour models of the mask tools (SnapCut's windows, the holdout from motion) are
//! histograms of display-encoded RGB with this many levels per channel.
constexpr int kColourLevels = 8;
constexpr int kColourBins = kColourLevels * kColourLevels * kColourLevels;
//! The histogram bin of pixel (x, y) of a display-encoded RGB image.
int colourBin(const Image& rgb, int x, int y);

}  // namespace weft
