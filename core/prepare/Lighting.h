#pragma once

#include <array>
#include <vector>

#include "io/Image.h"
#include "prepare/Shading.h"

namespace weft::lighting {

inline float luminance(const Image& linear, int x, int y) {
  return rec709Luminance(linear.at(x, y, 0), linear.at(x, y, 1), linear.at(x, y, 2));
}
inline bool inGarment(const Image& mask, int x, int y) {
  return mask.at(x, y) >= 0.5f;
}
size_t garmentPixels(const Image& mask);
//! Every stride-th garment pixel of the mask in scan order, the first one first, the stride
//! (garment pixels / `most`, at least 1) keeping them to about `most`: their indices
//! y * width + x. Each row's garment pixels are counted first, so that the rows are sampled on
//! every core and gathered in order.
std::vector<size_t> garmentSample(const Image& mask, size_t most);
//! Reorders `values`.
float median(std::vector<float>& values);

//! The frame's lighting as a function of the normal: the nine order-2 spherical harmonics of the
//! side of the surface the camera sees, fitted to `channel` of the garment's pixels (0-2, or -1
//! for the luminance). The print multiplies the lighting, so it acts as noise around the fit;
//! Cauchy-weighted least squares keeps strong print contrasts (dark stripes) from pulling it.
//! 0 outside the garment; garment pixels without a normal get the frame's mean. 1 channel, made
//! in `storage`'s memory (Image::reusing).
Image fitLighting(const ShadingFrame& f, int channel, Image storage = {});

//! The colour of the light in a grey shading estimate (ShadingColor): observes the frames the
//! estimate observes, then turns its grey shading into RGB. The light's mean colour over the clip
//! comes from the plate around the garment (Plate: the scene averages grey) or from the garment's
//! known colour (Garment); with normals, its variation over the garment (a key and a fill of
//! different colours) comes from lighting fits per channel against the luminance's.
class LightColor {
 public:
  LightColor(ShadingColor mode, const std::array<double, 3>& garment);
  void observe(const ShadingFrame& f);
  void finish();
  //! The light's mean colour, of luminance 1 ((1, 1, 1) for Grey).
  const std::array<double, 3>& mean() const { return mean_; }
  //! `grey` (1 channel) as it is for Grey, else 3 channels of luminance near grey's.
  Image apply(Image grey, const ShadingFrame& f) const;

 private:
  ShadingColor mode_;
  std::array<double, 3> garment_, plateSum_{}, garmentSum_{}, mean_{1, 1, 1};
};

}  // namespace weft::lighting
