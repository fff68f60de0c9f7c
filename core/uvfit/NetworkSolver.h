#pragma once

// The paper's solver: one network g(x, f) for the whole clip (UvNetwork), trained on random
// batches of one frame's garment pixels. Internal to core/uvfit.

#include "uvfit/Solver.h"
#include "uvfit/UvNetwork.h"

namespace weft::uvfit {

class NetworkSolver : public Solver {
 public:
  explicit NetworkSolver(const SolverInputs& inputs);
  torch::nn::Module& model() override { return *net_; }
  StepLosses losses(bool warmup) override;
  //! The network queried at the positions, in batches.
  torch::Tensor query(int t, const torch::Tensor& positions) override;

 private:
  // Per frame, on the device: the garment pixels and everything the losses read at them.
  struct FrameData {
    torch::Tensor positions;  // (P, 2) normalised pixel centres
    torch::Tensor metric;     // (P, 4) E, F, G, weight
    torch::Tensor proxy;      // (P, 2) normalised, centred
    torch::Tensor target;     // (P, 2) normalised position after the forward flow
    torch::Tensor valid;      // (P) 1 where the flow is usable
    torch::Tensor colour;     // (1, kEncoderInputs, H, W): the encoder's input
    torch::Tensor proxyMap;   // (1, 2, H, W) normalised proxy, extended past the mask
  };

  FrameMaps frameMaps(int t);

  SolverInputs in_;
  double halfSize_;
  std::vector<FrameData> frames_;
  UvNetwork net_{nullptr};
};

}  // namespace weft::uvfit
