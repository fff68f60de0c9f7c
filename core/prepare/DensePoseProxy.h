#pragma once

#include <vector>

#include "clip/UvMap.h"

namespace weft {

class Clip;

//! What building the proxy found, for reports and tests.
struct ProxyReport {
  std::vector<int> parts;      //!< DensePose parts that form the garment chart
  double coveredFraction = 0;  //!< garment pixels that had a DensePose part (the rest inpainted)
  double scale = 1;            //!< the factor that brought the chart to the isometry's scale
  double flippedFraction = 0;  //!< chart pixels whose det J has the minority sign
};

//! The paper's proxy, "extrapolated DensePose": the DensePose parts covering the garment are laid
//! into one chart by an affine map per part, fitted on the reference frame (frame 0) from the
//! part's (U, V) to its pixel positions, so that neighbouring parts meet and body-attached
//! coordinates stay fixed over time; the chart is extended over the whole mask by Telea inpainting
//! (cv::inpaint, one channel at a time), then scaled so that sum(E + G) = s^2 sum |J|_F^2
//! (docs/method.md). Throws weft::Error naming the clip when it has no DensePose or no part covers
//! it.
std::vector<UvMap> densePoseProxy(const Clip& clip, ProxyReport* report = nullptr);

}  // namespace weft
