#pragma once

// Weft's field solver: each frame's map as its proxy plus multi-resolution correction grids
// (UvField), every garment pixel of a window of consecutive frames in each step. Internal to
// core/uvfit.

#include "uvfit/Solver.h"
#include "uvfit/UvField.h"

namespace weft::uvfit {

class FieldSolver : public Solver {
 public:
  explicit FieldSolver(const SolverInputs& inputs);
  torch::nn::Module& model() override { return *field_; }
  StepLosses losses(bool warmup) override;
  //! The working grid's field, extended past its mask, sampled bilinearly at the positions.
  torch::Tensor query(int t, const torch::Tensor& positions) override;

 private:
  // The field solver's view of one frame: indices of its working pixels (y * W + x) and what the
  // losses compare there.
  struct FramePixels {
    torch::Tensor xFrom, yFrom;    // (N) the first of each pixel's horizontal and vertical
                                   // neighbour pairs (the second is 1 right, 1 down): forward
                                   // differences, backward ones at the garment's edge
    torch::Tensor metric;          // (N, 4) E, F, G, weight
    torch::Tensor garment;         // (M) every garment pixel
    torch::Tensor proxyU, proxyV;  // (M) normalised proxy there
    torch::Tensor tmpFrom;         // (K) garment pixels with usable flow to the next frame
    torch::Tensor tmpCorner;       // (K) the top left of the next frame's 2x2 around x + flow
    torch::Tensor tmpWeight[4];    // (K) the bilinear weights of those four, row by row
    torch::Tensor tmpValid;        // (K)
  };

  SolverInputs in_;
  double halfSize_;
  UvField field_{nullptr};
  std::vector<FramePixels> frames_;
};

}  // namespace weft::uvfit
