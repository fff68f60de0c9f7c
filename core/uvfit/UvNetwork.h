#pragma once

// The texture map g(x, f_x) of docs/method.md as a LibTorch module. Internal to core/uvfit.

#include <torch/torch.h>

namespace torch::jit {
struct Module;
}

#include "uvfit/FitSettings.h"

namespace weft::uvfit {

//! Channels of an encoder input: normalised RGB, proxy u and v (normalised), garment mask.
constexpr int kEncoderInputs = 6;

//! What the network reads of one frame: the encoder's feature map (1, C, h, w), undefined
//! without features, and the frame's proxy UV (1, 2, H, W), normalised, extended past the mask
//! (needed by the proxy-residual form only).
struct FrameMaps {
  torch::Tensor features;
  torch::Tensor proxy;
  torch::Tensor code;  //!< (1, K): the frame's learned code, undefined without frame codes
};

//! Fourier features of the pixel coordinate (R^2 -> R^2F), an MLP, output (u, v); for video a
//! small convolutional encoder gives each pixel of each frame a feature f_x that the MLP also
//! reads, so one network serves all frames. The encoder reads the frame (normalised RGB) and the
//! frame's proxy UV: the proxy is attached to the body and moves with it, which is what lets the
//! features follow the cloth from frame to frame. Coordinates are normalised to [-1, 1] over the
//! working grid (pixel centres as grid_sample places them with align_corners = false), and so is
//! the output: J = dg/dx is then the same in working pixels.
//! With `proxy_residual` (Weft's default) the map is g = p(x) + MLP(gamma(p(x)), f_x), p the proxy
//! sampled bilinearly: the Fourier features read the body-attached proxy coordinate instead of the
//! pixel's, so the map moves with the body from the first step and the MLP (its last layer starts
//! at zero) only learns the correction that makes it isometric.
//! With `frame_code` > 0 the MLP also reads a learned code per frame: the encoder's features see a
//! few pixels around each pixel, the code lets the whole frame's correction move (cloth sliding
//! over the body) so that L_tmp can hold the map to the cloth.
struct UvNetworkImpl : torch::nn::Module {
  UvNetworkImpl(const FitSettings& settings, int frameCount, torch::Generator& generator);

  //! Per-pixel features of frames (N, kEncoderInputs, H, W) -> (N, C, h, w): H/2 x W/2 from
  //! the small encoder, H/16 x W/16 from resnet18; undefined without features.
  torch::Tensor featureMaps(const torch::Tensor& colour);
  //! The maps of frame `frame` from its encoder input (1, kEncoderInputs, H, W) and extended proxy.
  FrameMaps frameMaps(const torch::Tensor& encoderInput, const torch::Tensor& proxy, int frame);
  //! g at normalised positions (B, 2) of one frame.
  torch::Tensor forward(const torch::Tensor& positions, const FrameMaps& frame);

  torch::Tensor frequencies;  // (2, F), fixed
  torch::nn::Sequential mlp{nullptr};
  torch::nn::Sequential encoder{nullptr};
  torch::nn::Embedding codes{nullptr};
  std::shared_ptr<torch::jit::Module> backbone;  // a user's feature extractor, or none
  torch::Device backboneDevice{torch::kCPU};
  torch::Tensor runBackbone(const torch::Tensor& input);
  int channels = 0;
  bool halfResolutionInput = true;  // the small encoder reads the frame at half resolution
  bool proxyResidual = false;
};
TORCH_MODULE(UvNetwork);

//! J = dg/dx, (B, 2, 2), of the total map x -> g(x, f(x)), by a second backward pass (autograd)
//! or by forward differences of one working pixel. `positions` must require grad for autograd.
torch::Tensor uvJacobian(UvNetwork& net, const torch::Tensor& positions, const torch::Tensor& uv,
                         const FrameMaps& frame, bool autograd, double step);

}  // namespace weft::uvfit
