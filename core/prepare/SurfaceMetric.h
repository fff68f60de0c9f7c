#pragma once

#include <cstddef>

#include "clip/ClipSettings.h"
#include "io/Image.h"

namespace weft {

//! Below this |n_z| a pixel is seen too edge-on for the isometry equations to be measured: E and
//! G grow as 1 / n_z^2, so small errors in the normal or in a finite difference swamp the mean.
//! Such pixels are left out of L_geo. 0.5 is 60 degrees from facing the camera.
constexpr float kMinNormalZ = 0.5f;

//! Where the normal turns by more than this between neighbouring pixels (cos of 20 degrees), the
//! pixel sits on a crease finer than a pixel: the metric is not defined there at the pixel scale
//! and finite differences straddle two facets, so such pixels are left out too.
constexpr float kCreaseCos = 0.94f;

//! The first fundamental form of the garment surface in pixel coordinates, from its unit normals
//! (docs/method.md): E = 1 + nx^2/nz^2, F = nx ny / nz^2, G = 1 + ny^2/nz^2, with n in the image
//! frame (x right, y down). Channels: E, F, G, weight (1 where usable, 0 where masked out, edge-on
//! or on a crease).
Image surfaceMetric(const Image& normals, const NormalConvention& convention, const Image& mask);

//! Where the normal turns by more than the crease angle (kCreaseCos) between neighbouring garment
//! pixels: the lines where a fold may hide cloth behind itself (docs/method.md, "Folds that hide
//! cloth"). Channels: the turn in radians from each pixel to its right (0) and lower (1)
//! neighbour, 0 where it is under the crease angle or either pixel has no normal.
Image foldLines(const Image& normals, const NormalConvention& convention, const Image& mask);

//! What clampedSurfaceMetric saw among the garment's normals.
struct NormalCounts {
  size_t pixels = 0;      //!< garment pixels with a usable normal
  size_t clamped = 0;     //!< of those, |n_z| below the clamp
  size_t facingAway = 0;  //!< of those, n_z < 0: folds the method cannot represent
  size_t missing = 0;     //!< garment pixels whose normal is zero or NaN (left out of the losses)
};

//! The metric the trainer fits: E, F, G with |n_z| clamped at `minNormalZ` instead of left out,
//! and a weight that fades from 1 at twice the clamp to 0 at the clamp, so that edge-on pixels,
//! whose E and G are mostly error, cannot dominate a loss that is quartic in the Jacobian.
Image clampedSurfaceMetric(const Image& normals, const NormalConvention& convention,
                           const Image& mask, double minNormalZ, NormalCounts* counts = nullptr);

}  // namespace weft
