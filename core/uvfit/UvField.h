#pragma once

// The texture map as an explicit UV field on the working grid (the "field" solver). Internal to
// core/uvfit: it brings in torch/torch.h.

#include <torch/torch.h>

namespace weft::uvfit {

//! Each frame's map is its proxy plus a sum of correction grids at halving resolutions, each
//! coarser one upsampled bilinearly onto the next: a dense multi-resolution grid encoding
//! (Instant-NGP's levels without the hashing) whose decoder is a sum. The coarse grids move whole
//! regions in a few steps, the fine ones shape the folds, so Adam converges in hundreds of steps
//! where a per-pixel field would need a step per pixel for a change to cross the garment. Values
//! are in the network's normalised units, so the same losses and weights apply. Every frame has
//! its own parameters, so a step that sees some frames leaves the others' Adam state alone.
struct UvFieldImpl : torch::nn::Module {
  //! `proxy` (T, 2, W, W), normalised, extended past the masks; the field starts equal to it.
  UvFieldImpl(const torch::Tensor& proxy, int levels);

  //! The maps of frames first .. first + count - 1, (count, 2, W, W).
  torch::Tensor maps(int64_t first, int64_t count) const;
  int64_t frameCount() const { return proxy.size(0); }

  torch::Tensor proxy;
  std::vector<std::vector<torch::Tensor>> grids;  // [level][frame]: (2, W / 2^level, W / 2^level)
};
TORCH_MODULE(UvField);

}  // namespace weft::uvfit
