#include "uvfit/UvNetwork.h"

#include <torch/script.h>

#include <cmath>

#include "common/Error.h"

namespace weft::uvfit {

namespace {
namespace nn = torch::nn;

// ResNet's basic block, with GroupNorm where ResNet has BatchNorm: a step sees one frame, and the
// maps must be written with the statistics they were trained with.
struct ResidualBlockImpl : nn::Module {
  ResidualBlockImpl(int in, int out, int stride) {
    conv1 = register_module(
        "conv1", nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(stride).padding(1).bias(false)));
    norm1 = register_module("norm1", nn::GroupNorm(32, out));
    conv2 =
        register_module("conv2", nn::Conv2d(nn::Conv2dOptions(out, out, 3).padding(1).bias(false)));
    norm2 = register_module("norm2", nn::GroupNorm(32, out));
    if (stride != 1 || in != out)
      shortcut = register_module(
          "shortcut",
          nn::Sequential(nn::Conv2d(nn::Conv2dOptions(in, out, 1).stride(stride).bias(false)),
                         nn::GroupNorm(32, out)));
  }
  torch::Tensor forward(const torch::Tensor& x) {
    const auto y = norm2(conv2(torch::relu(norm1(conv1(x)))));
    return torch::relu(y + (shortcut ? shortcut->forward(x) : x));
  }
  nn::Conv2d conv1{nullptr}, conv2{nullptr};
  nn::GroupNorm norm1{nullptr}, norm2{nullptr};
  nn::Sequential shortcut{nullptr};
};
TORCH_MODULE(ResidualBlock);

// ResNet-18's stem and its first three stages: 256 channels at 1/16 of the input's size.
nn::Sequential resNet18Encoder() {
  return nn::Sequential(
      nn::Conv2d(nn::Conv2dOptions(kEncoderInputs, 64, 7).stride(2).padding(3).bias(false)),
      nn::GroupNorm(32, 64), nn::ReLU(),
      nn::MaxPool2d(nn::MaxPool2dOptions(3).stride(2).padding(1)), ResidualBlock(64, 64, 1),
      ResidualBlock(64, 64, 1), ResidualBlock(64, 128, 2), ResidualBlock(128, 128, 1),
      ResidualBlock(128, 256, 2), ResidualBlock(256, 256, 1));
}
constexpr int kResNetChannels = 256;
}  // namespace

UvNetworkImpl::UvNetworkImpl(const FitSettings& s, int frameCount, torch::Generator& generator) {
  frequencies = register_buffer(
      "frequencies",
      torch::randn({2, s.fourierFeatures}, generator, torch::kFloat32) * s.fourierSigma);
  channels = s.featureChannels;
  if (!s.backbone.empty()) {
    // A user's TorchScript feature extractor instead of the built-in encoder: (1, kEncoderInputs,
    // H, W) -> (1, C, h, w). Its weights stay as given (they are the user's, not the fit's).
    try {
      backbone = std::make_shared<torch::jit::Module>(torch::jit::load(s.backbone));
      backbone->eval();
      channels = static_cast<int>(runBackbone(torch::zeros({1, kEncoderInputs, 64, 64})).size(1));
    } catch (const c10::Error& e) {
      throw Error(s.backbone + ": not a usable TorchScript backbone (" +
                  e.what_without_backtrace() + ")");
    }
  } else if (channels > 0 && s.encoder == Encoder::ResNet18) {
    channels = kResNetChannels;
    encoder = register_module("encoder", resNet18Encoder());
    halfResolutionInput = false;
  } else if (channels > 0) {
    encoder = register_module(
        "encoder",
        torch::nn::Sequential(
            torch::nn::Conv2d(torch::nn::Conv2dOptions(kEncoderInputs, 16, 3).padding(1)),
            torch::nn::SiLU(), torch::nn::Conv2d(torch::nn::Conv2dOptions(16, 16, 3).padding(1)),
            torch::nn::SiLU(),
            torch::nn::Conv2d(torch::nn::Conv2dOptions(16, channels, 3).padding(1))));
  }
  if (s.frameCode > 0) {
    codes = register_module("codes", torch::nn::Embedding(std::max(1, frameCount), s.frameCode));
    torch::NoGradGuard guard;
    codes->weight.zero_();  // every frame starts alike; L_tmp and L_geo pull them apart
  }
  torch::nn::Sequential layers;
  int in = 2 * s.fourierFeatures + channels + std::max(0, s.frameCode);
  for (int l = 0; l < s.layers - 1; ++l) {
    layers->push_back(torch::nn::Linear(in, s.width));
    if (s.activation == Activation::Relu)
      layers->push_back(torch::nn::ReLU());
    else
      layers->push_back(torch::nn::SiLU());
    in = s.width;
  }
  torch::nn::Linear last(in, 2);
  proxyResidual = s.proxyResidual;
  if (proxyResidual) {
    torch::NoGradGuard guard;
    last->weight.zero_();  // starts as the proxy itself
    last->bias.zero_();
  }
  layers->push_back(last);
  mlp = register_module("mlp", layers);
}

torch::Tensor UvNetworkImpl::runBackbone(const torch::Tensor& input) {
  torch::NoGradGuard guard;
  if (backboneDevice != input.device()) {
    backbone->to(input.device());
    backboneDevice = input.device();
  }
  const auto out = backbone->forward({input}).toTensor();
  if (out.dim() != 4 || out.size(0) != 1)
    throw Error("the TorchScript backbone must return (1, C, h, w) features, not a tensor of " +
                std::to_string(out.dim()) + " dimensions");
  return out.to(torch::kFloat32).contiguous();
}

torch::Tensor UvNetworkImpl::featureMaps(const torch::Tensor& colour) {
  if (backbone) return runBackbone(colour);
  if (channels == 0) return {};
  if (!halfResolutionInput) return encoder->forward(colour);
  // Features vary slowly over the garment: a half-resolution map keeps the encoder cheap.
  const auto small =
      torch::nn::functional::avg_pool2d(colour, torch::nn::functional::AvgPool2dFuncOptions(2));
  return encoder->forward(small);
}

namespace {
// Bilinear sampling of (1, C, H, W) at normalised positions (B, 2) (align_corners = false,
// clamped at the border), written with plain tensor ops so that autograd can differentiate it
// twice: LibTorch 1.13's grid_sample has no second derivative, and the Jacobian needs one.
torch::Tensor bilinear(const torch::Tensor& map, const torch::Tensor& positions) {
  const int64_t C = map.size(1), H = map.size(2), W = map.size(3);
  const auto px = ((positions.select(1, 0) + 1) * (0.5 * W) - 0.5).clamp(0, W - 1);
  const auto py = ((positions.select(1, 1) + 1) * (0.5 * H) - 0.5).clamp(0, H - 1);
  const auto x0 = px.detach().floor().clamp(0, W - 2), y0 = py.detach().floor().clamp(0, H - 2);
  const auto ax = (px - x0).unsqueeze(1), ay = (py - y0).unsqueeze(1);
  const auto flat = map.view({C, H * W}).t();  // (H*W, C)
  auto at = [&](const torch::Tensor& x, const torch::Tensor& y) {
    return flat.index_select(0, (y * W + x).to(torch::kLong));
  };
  return at(x0, y0) * (1 - ax) * (1 - ay) + at(x0 + 1, y0) * ax * (1 - ay) +
         at(x0, y0 + 1) * (1 - ax) * ay + at(x0 + 1, y0 + 1) * ax * ay;
}
}  // namespace

FrameMaps UvNetworkImpl::frameMaps(const torch::Tensor& encoderInput, const torch::Tensor& proxy,
                                   int frame) {
  FrameMaps maps{featureMaps(encoderInput), proxy, {}};
  if (codes)
    maps.code = codes->forward(
        torch::tensor({static_cast<int64_t>(frame)},
                      torch::TensorOptions(torch::kLong).device(encoderInput.device())));
  return maps;
}

torch::Tensor UvNetworkImpl::forward(const torch::Tensor& positions, const FrameMaps& frame) {
  const auto proxyUv = proxyResidual ? bilinear(frame.proxy, positions) : torch::Tensor();
  const auto phase = torch::matmul(proxyResidual ? proxyUv : positions, frequencies) * (2 * M_PI);
  std::vector<torch::Tensor> inputs{torch::sin(phase), torch::cos(phase)};
  if (frame.features.defined())
    inputs.push_back(bilinear(frame.features, positions));  // J includes df/dx
  if (frame.code.defined())
    inputs.push_back(frame.code.expand({positions.size(0), frame.code.size(1)}));
  const auto out = mlp->forward(torch::cat(inputs, 1));
  return proxyResidual ? proxyUv + out : out;
}

torch::Tensor uvJacobian(UvNetwork& net, const torch::Tensor& positions, const torch::Tensor& uv,
                         const FrameMaps& frame, bool autograd, double step) {
  if (autograd) {
    const auto du = torch::autograd::grad({uv.select(1, 0).sum()}, {positions}, {}, true, true)[0];
    const auto dv = torch::autograd::grad({uv.select(1, 1).sum()}, {positions}, {}, true, true)[0];
    return torch::stack({du, dv}, 1);  // (B, 2 outputs, 2 inputs)
  }
  const auto ex = torch::tensor({step, 0.0}, positions.options()),
             ey = torch::tensor({0.0, step}, positions.options());
  const auto dx = (net->forward(positions + ex, frame) - uv) / step;
  const auto dy = (net->forward(positions + ey, frame) - uv) / step;
  return torch::stack({dx, dy}, 2);
}

}  // namespace weft::uvfit
