#pragma once

// The local/global solver's unknowns over a clip's frames (docs/method.md): their order, the
// proxy and the flow's landing on them, and the windows of frames a clip too long for one
// system is solved in. Internal to core/uvfit; no torch in it.

#include <Eigen/Dense>
#include <vector>

#include "prepare/PreparedClip.h"

namespace weft::uvfit {

//! The unknowns' values: (u, v') per garment pixel of the clip, v' = flip * v. Row-major, so a
//! pixel's u and v lie side by side as every term reads them (the 82-frame dress's fresh fit took
//! about a sixth less time than with u and v in separate columns).
using UvValues = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

//! A turn and a shift of the unknowns' plane: (u, v') to R (u, v') + (shiftU, shiftV).
struct Placement {
  double turn = 0, shiftU = 0, shiftV = 0;
  void apply(UvValues& values) const;
};

//! The frames a system is built on: `count` consecutive frames of the clip from `first`. With
//! `held`, the first of them stays where it is (a frame the window before solved): it has no
//! terms of its own, and its flow links hold the next frame to it. The proxy of the other frames
//! is placed by `proxyPlacement` (where the held frame puts it).
struct FrameWindow {
  int first = 0;
  int count = 0;  //!< 0: to the clip's last frame
  bool held = false;
  Placement proxyPlacement;
};

//! The placement that takes frame `next`'s proxy (as unknowns) closest to `held`'s values along
//! `held`'s forward flow, in least squares over its consistent vectors: a window's proxy then
//! starts where the window before left the cloth, not where the proxy's own gauge has it.
Placement placeOnHeld(const PreparedFrame& held, const UvValues& heldValues,
                      const PreparedFrame& next, double flip);

//! The memory a system of `pixels` garment pixels needs with the acceleration's history beside
//! it, for the whole process: the 82-frame dress peaked at 2.0 GiB for 1.67 million pixels.
double localGlobalBytes(double pixels);

//! The windows a clip is solved in, from its frames' garment pixels: each window after the
//! first begins at a frame of the one before (held) and solves the last quarter of that one
//! again. `windowFrames` frames each (the last may be shorter), or with 0 the whole clip where it
//! fits in `budgetBytes` (localGlobalBytes), else as many frames at a time as do (at least two).
std::vector<FrameWindow> planWindows(const std::vector<size_t>& pixels, int windowFrames,
                                     double budgetBytes);

//! Frame t's garment pixels (y * W + x, in scan order): the order of its unknowns.
std::vector<int> garmentPixels(const PreparedFrame& frame);
//! Frame `frame`'s proxy as unknowns at `pixels`, its garment pixels (garmentPixels).
UvValues proxyValues(const PreparedFrame& frame, const std::vector<int>& pixels, double flip);

//! Where a flow vector lands on the next frame, at (px, py): the bilinear corners there that are
//! its garment pixels (their index in `index`, a W x W grid of -1 off the garment; -1 for the
//! others) and their weights, normalised over them. False where less than half of the weight
//! lands on the garment.
bool landOnGarment(const std::vector<int>& index, int w, double px, double py, int to[4],
                   double mix[4]);

//! This machine's memory in bytes (0 where it cannot be told).
double machineMemoryBytes();

}  // namespace weft::uvfit
