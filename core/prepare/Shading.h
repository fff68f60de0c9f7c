#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "clip/UvMap.h"
#include "common/EnumNames.h"
#include "common/Progress.h"
#include "io/Image.h"

namespace weft {

//! One frame as the shading estimate sees it. `uv` is needed by texture-median only, `normals`
//! (unit, camera space: x right, y up, z towards the camera) by normals only.
struct ShadingFrame {
  const Image& linear;  //!< RGB, linear light
  const Image& mask;    //!< the garment, 1 channel
  const UvMap* uv = nullptr;
  const Image* normals = nullptr;
};

//! How a garment's shading is estimated (docs/method.md, "Re-texturing"). Every method gives one
//! channel per frame, linear, 0 outside the mask, scaled over the whole clip so that the brightest
//! 5% of garment pixels sit at 1 (the decomposition is only defined up to a scale).
//! - "normals" (the default): a lighting fitted to the frame's normals, the nine order-2
//!   spherical harmonics of the normal weighted to match the luminance (robustly, so that the
//!   print's contrast counts little). The wrinkles' shading follows the normals.
//! - "texture-median": Weiss's method in texture space. Each frame's log luminance is splatted into
//!   the UV domain; the per-texel median over time of its derivatives is taken as the log-albedo's
//!   gradient (the albedo is fixed there, the shading moves); a Poisson solve on the covered texels
//!   gives the log-albedo, and each frame's shading is frame / albedo at g(x).
//! - "blurred-luminance": the luminance blurred within the mask.
//! - "bilateral": the log luminance smoothed by an edge-preserving bilateral filter.
//! - "constant": no shading at all.
//! docs/benchmarks.md ("shading") measures them against the synthetic clips' true shading.
//!
//! The estimate streams: observe the frames framesToObserve() names in each of passes() passes (the
//! texture-space method needs two: the UV charts' extent, then the texels), finish(), then ask for
//! each frame's shading. Memory stays that of one frame plus the texture-space grid.
enum class ShadingMethod { Auto, Normals, TextureMedian, BlurredLuminance, Bilateral, Constant };
inline const EnumNames<ShadingMethod>& enumNames(ShadingMethod) {
  static const EnumNames<ShadingMethod> names{
      "shading method",
      {{ShadingMethod::Auto, "auto"},
       {ShadingMethod::Normals, "normals"},
       {ShadingMethod::TextureMedian, "texture-median"},
       {ShadingMethod::BlurredLuminance, "blurred-luminance"},
       {ShadingMethod::Bilateral, "bilateral"},
       {ShadingMethod::Constant, "constant"}}};
  return names;
}

//! Whether the shading takes the light's colour (docs/method.md, "Coloured light"):
//! - "grey": one channel, the luminance's shading, as if the light were white;
//! - "plate": RGB, the light's mean colour from the plate around the garment (the scene is taken
//!   to average grey, as a camera's automatic white balance does);
//! - "garment": RGB, the light's mean colour from the garment against its known colour.
//! With normals, both RGB forms follow the light's colour as it varies over the garment.
enum class ShadingColor { Grey, Plate, Garment };
inline const EnumNames<ShadingColor>& enumNames(ShadingColor) {
  static const EnumNames<ShadingColor> names{"shading colour",
                                             {{ShadingColor::Grey, "grey"},
                                              {ShadingColor::Plate, "plate"},
                                              {ShadingColor::Garment, "garment"}}};
  return names;
}

class ShadingEstimator {
 public:
  //! Throws weft::Error for Auto, which only a clip can resolve (shadingMethodFor), and for a
  //! garment colour that is not three positive linear values.
  explicit ShadingEstimator(ShadingMethod method, ShadingColor color = ShadingColor::Grey,
                            const std::array<double, 3>& garmentColor = {1, 1, 1});
  ~ShadingEstimator();
  ShadingEstimator(const ShadingEstimator&) = delete;
  ShadingEstimator& operator=(const ShadingEstimator&) = delete;

  //! The methods an estimator runs (all but Auto).
  static const std::vector<ShadingMethod>& methods();
  bool needsUv() const;
  bool needsNormals() const;
  int passes() const;
  //! Which frames of a clip of `frameCount` the passes must see: all of them for texture-median;
  //! for the single-frame methods, which only take the clip-wide scale from them, at most 16
  //! spread evenly (the same for any frame range, so a farm's chunks agree).
  std::vector<int> framesToObserve(int frameCount) const;

  //! Throws weft::Error naming what is missing when the frame lacks what the method needs.
  void observe(int pass, const ShadingFrame& frame);
  void finish(const ProgressSink& progress);
  //! 1 channel for ShadingColor::Grey, else 3 (RGB). The normals' grey shading is made in
  //! `storage`'s memory (Image::reusing).
  Image shading(const ShadingFrame& frame, Image storage = {}) const;
  //! The light's mean colour found by finish(), of luminance 1.
  const std::array<double, 3>& lightColor() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

//! The whole estimate over frames held in memory (tests, benchmarks). `uv` and `normals` may be
//! empty when the method does not need them.
std::vector<Image> estimateShading(const std::vector<Image>& linearFrames,
                                   const std::vector<Image>& masks, const std::vector<UvMap>& uv,
                                   const std::vector<Image>& normals, ShadingMethod method,
                                   const ProgressSink& progress);

//! The mean absolute difference to the true shading over garment pixels after the one scale that
//! fits best (least squares), the way docs/benchmarks.md reports shading error.
double shadingError(const std::vector<Image>& estimate, const std::vector<Image>& truth,
                    const std::vector<Image>& masks);

}  // namespace weft
