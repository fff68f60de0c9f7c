#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "clip/UvMap.h"
#include "common/EnumNames.h"
#include "common/Progress.h"
#include "io/Image.h"

namespace weft {

class Clip;

//! What DIS tracks: the frames over their shading by the normals, so that moving folds are not
//! taken for moving cloth, or the frames as they are.
enum class FlowInput { Deshaded, Frame };
inline const EnumNames<FlowInput>& enumNames(FlowInput) {
  static const EnumNames<FlowInput> names{
      "flow input", {{FlowInput::Deshaded, "deshaded"}, {FlowInput::Frame, "frame"}}};
  return names;
}

//! How a clip is made ready for fitting: a plain value the fit settings hand down
//! (FitSettings::preparation()), so that preparation knows nothing of the fit above it.
struct PrepareSettings {
  int workingSize = 256;     //!< side of the square working grid
  double cropMargin = 0.08;  //!< of the garment's union box, added on each side
  double minNormalZ = 0.25;  //!< |n_z| is clamped to this when forming E, F, G
  FlowInput flowInput = FlowInput::Deshaded;
  bool proxyAlongFlow = true;  //!< track the proxy along the flow (trackProxyAlongFlow)
  double weightTmp = 1000;     //!< the fit's L_tmp and L_prox weights: the tracking's balance
  double weightProx = 0.2;
  bool foldLines = false;  //!< also find the fold lines (PreparedFrame::folds)
};

//! Where the working grid sits in the full frame: work = (full - origin) * scale, one scale for
//! every frame of the clip so that the UV unit is the same in all of them.
struct CropTransform {
  double x0 = 0, y0 = 0;  //!< full-resolution position of the working grid's corner
  double scale = 1;       //!< working pixels per full-resolution pixel
  int size = 256;         //!< working grid side

  //! The working pixel (wx, wy) that full-resolution pixel (x, y) falls in (the grid's nearest);
  //! false where that is off the working grid.
  bool workingPixel(int x, int y, int& wx, int& wy) const {
    wx = static_cast<int>((x + 0.5 - x0) * scale), wy = static_cast<int>((y + 0.5 - y0) * scale);
    return wx >= 0 && wy >= 0 && wx < size && wy < size;
  }
};

//! One frame on the working grid.
struct PreparedFrame {
  Image mask;       //!< 1 channel, 1 = garment
  Image holdout;    //!< 1 channel, 1 = something in front of the garment (empty: nothing is);
                    //!< there the metric and the proxy are carried in from the cloth around
                    //!< and no flow link starts or ends
  Image metric;     //!< E, F, G (|n_z| clamped) and the pixel's weight in L_geo
  Image proxy;      //!< 2 channels: the proxy UV in working pixels, at the isometry's scale
  Image colour;     //!< 3 channels, display-encoded frame, for the feature encoder
  Image flow;       //!< 2 channels: forward flow t -> t+1 in working pixels (empty for the last)
  Image flowValid;  //!< 1 channel: 1 where the forward flow passed the consistency check
  Image backFlow;   //!< 2 channels: backward flow t -> t-1 in working pixels (empty for the first)
  Image folds;      //!< 2 channels, when PrepareSettings::foldLines: the normal's turn to the right
                    //!< and lower neighbour on a fold line (prepare/SurfaceMetric.h foldLines),
                    //!< 0 elsewhere and under the holdout; else empty

  //! Frees the layers only a solver's set-up reads (holdout, metric, proxy, colour, backward
  //! flow, folds), once the solver holds its own copy of them, so that a long clip is not held
  //! twice: the mask and the forward flow stay, which writing the maps reads.
  void releaseSolverLayers();
};

//! What preparation found: reported before fitting and saved with the result.
struct PrepareReport {
  size_t garmentPixels = 0;     //!< on the working grid, all frames
  size_t clampedNormals = 0;    //!< garment pixels with |n_z| below the clamp
  size_t facingAway = 0;        //!< garment pixels with n_z < 0: folds the method cannot represent
  size_t missingNormals = 0;    //!< garment pixels whose normal is zero or NaN
  size_t heldOutPixels = 0;     //!< garment pixels under holdout/, all frames
  std::string flowSource;       //!< "clip" (flow/), "DIS" or "cache"
  std::string proxySource;      //!< "densepose" or "identity + flow"
  double proxyScale = 1;        //!< the factor that brought the proxy to the isometry's scale
  double proxyFlipped = 0;      //!< share of proxy pixels whose det J has the minority sign
  double occludedFraction = 0;  //!< share of garment pixels failing the flow consistency check
  double proxyFlowShift = 0;    //!< mean distance (working px) trackProxyAlongFlow moved the proxy
};

//! A clip made ready for the trainer (docs/method.md): cropped to the garment with one scale for
//! all frames, normals in the image frame turned into the first fundamental form, the proxy UV
//! (DensePose when the clip has it, else the identity carried by the flow) at the isometry's
//! scale, and forward flow with occlusions marked by forward-backward consistency (the clip's
//! flow/ when present, else OpenCV's DIS, cached under `cacheFolder`).
struct PreparedClip {
  CropTransform crop;
  std::vector<PreparedFrame> frames;
  PrepareReport report;
  float orientation = 1;  //!< median sign of det J of the proxy: L_z keeps the fit on that side
  double proxyCentreX = 0, proxyCentreY = 0;  //!< mean proxy UV of frame 0 (working px)

  //! Throws weft::Error naming the clip and the problem (no garment pixels, no normals, normals
  //! all edge-on, flow of the wrong size) before any training starts.
  static PreparedClip prepare(const Clip& clip, const PrepareSettings& settings,
                              const std::filesystem::path& cacheFolder,
                              const ProgressSink& progress);
};

//! The proxy (DensePose) follows the body, but the cloth slides over it: turns and shifts each
//! frame's proxy rigidly about the chart's centre so that neighbouring frames agree along the flow
//! while the clip's proxy stays, on average, where it was. The balance is the trainer's: `L_tmp`
//! against `L_prox` (means over pixels, with their weights), solved for all frames at once, which
//! the trainer's windows of a few frames cannot do for drift over a long clip.
void trackProxyAlongFlow(PreparedClip& clip, double weightTmp, double weightProx);

//! Puts full-resolution UV maps (one per frame, as a result's uv/ holds them) in place of the
//! proxy, on the working grid, and takes the orientation and centre from them: the fit then
//! starts from these maps and `L_prox` holds it to them. Garment pixels the maps leave out are
//! filled from their neighbours. Throws weft::Error when the count of maps is not the clip's.
void startFromMaps(PreparedClip& clip, const std::vector<UvMap>& maps);

}  // namespace weft
