#pragma once

#include <array>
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

//! densePoseProxy's chart a frame at a time, for a clip whose proxy is too big to hold whole at
//! full resolution (a 1080p map is 33 MB): the parts' placement is fitted on frame 0 when it is
//! made, and frame(f) lays frame f's DensePose into the chart and extends it over the mask, before
//! the scale (which needs every frame). It reads the clip it is given, which must outlive it.
//! Throws weft::Error as densePoseProxy does.
class DensePoseChart {
 public:
  explicit DensePoseChart(const Clip& clip);

  struct Frame {
    Image mask;  //!< the frame's garment mask, as the chart read it
    UvMap map;
    size_t garment = 0;  //!< garment pixels
    size_t covered = 0;  //!< of those, the ones a DensePose part covered (the rest extended)
  };
  //! Frame f's chart; safe to call from several threads at once.
  Frame frame(int f) const;
  //! The DensePose parts that form the chart.
  const std::vector<int>& parts() const { return parts_; }

 private:
  struct Placement {  // (U, V) -> (x, y): x = a0 U + a1 V + a2, y = a3 U + a4 V + a5
    std::array<double, 6> a{};
    bool ok = false;
  };
  const Clip& clip_;
  std::vector<Placement> placement_;  // by DensePose part
  std::vector<int> parts_;
};

}  // namespace weft
