#pragma once

#include <string>
#include <vector>

#include "common/Progress.h"
#include "eval/UvMap.h"
#include "io/Image.h"

namespace weft {

//! How a garment's shading is estimated (METHOD.md, re-texturing step 2). All methods return one
//! channel per frame, linear, 0 outside the mask, scaled so that the brightest 5% of garment
//! pixels sit at 1 (the decomposition is only defined up to a scale).
//! - "blurred-luminance" (the default for now): the luminance blurred within the mask.
//! - "texture-median": Weiss's method in texture space. Each frame's log luminance is splatted into
//!   the UV domain; the per-texel median over time of its derivatives is taken as the log-albedo's
//!   gradient (the albedo is fixed there, the shading moves); a Poisson solve on the covered texels
//!   gives the log-albedo, and each frame's shading is frame / albedo at g(x).
//! - "bilateral": the log luminance smoothed by an edge-preserving bilateral filter.
//! - "constant": no shading at all.
//! Measured against the synthetic clips' true shading (docs/retexture.md), neither texture-median nor
//! bilateral beats the blurred luminance yet: texture-median's albedo keeps the shading that stays
//! put on the cloth, bilateral keeps the edges of high-contrast prints.
std::vector<Image> estimateShading(const std::vector<Image>& linearFrames, const std::vector<Image>& masks,
                                   const std::vector<UvMap>& uv, const std::string& method,
                                   const ProgressSink& progress);

//! The mean absolute difference to the true shading over garment pixels after the one scale that
//! fits best (least squares), the way docs/benchmarks.md reports shading error.
double shadingError(const std::vector<Image>& estimate, const std::vector<Image>& truth,
                    const std::vector<Image>& masks);

}  // namespace weft
