#include <gtest/gtest.h>

#include "uvfit/UvNetwork.h"

using namespace weft;

namespace {

// Central differences of the whole map x -> g(x, f(x)) at each position.
torch::Tensor numericJacobian(uvfit::UvNetwork& net, const torch::Tensor& x,
                              const uvfit::FrameMaps& features) {
  torch::NoGradGuard guard;
  const double h = 1e-3;
  std::vector<torch::Tensor> columns;
  for (int axis = 0; axis < 2; ++axis) {
    auto e = torch::zeros({1, 2});
    e[0][axis] = h;
    columns.push_back((net->forward(x + e, features) - net->forward(x - e, features)) / (2 * h));
  }
  return torch::stack(columns, 2);
}

// Trains a small video network for a few steps (so that its features carry structure) and checks
// its Jacobian against central differences of the whole map x -> g(x, f(x)).
void expectTotalDerivative(bool proxyResidual, Encoder encoder = Encoder::Small) {
  torch::manual_seed(3);
  FitSettings settings = FitSettings::named("preview");
  settings.featureChannels = 4;
  settings.encoder = encoder;
  settings.proxyResidual = proxyResidual;
  settings.frameCode =
      proxyResidual ? 4 : 0;  // a frame's code is constant over x: J must not change
  auto generator = at::make_generator<at::CPUGeneratorImpl>(3);
  uvfit::UvNetwork net(settings, 1, generator);
  const auto colour = torch::rand({1, uvfit::kEncoderInputs, 64, 64});
  // A smooth, non-trivial proxy: a rotation with a bend.
  const auto grid = (torch::arange(64, torch::kFloat32) + 0.5) / 32 - 1;
  const auto gy = grid.view({64, 1}).expand({64, 64}), gx = grid.view({1, 64}).expand({64, 64});
  const auto proxy =
      torch::stack({0.8 * gx - 0.3 * gy, 0.3 * gx + 0.8 * gy + 0.2 * gx * gx}).unsqueeze(0);
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-2));
  for (int k = 0; k < 20; ++k) {
    const auto x = torch::rand({256, 2}) * 2 - 1;
    const auto loss = (net->forward(x, net->frameMaps(colour, proxy, 0)) - x.flip(1)).pow(2).mean();
    adam.zero_grad();
    loss.backward();
    adam.step();
  }
  uvfit::FrameMaps frame = net->frameMaps(colour, proxy, 0);
  frame.features = frame.features.detach();
  if (encoder == Encoder::ResNet18)  // the paper's 256 channels, at 1/16 of the grid
    EXPECT_EQ(frame.features.sizes(), (std::vector<int64_t>{1, 256, 4, 4}));
  else
    EXPECT_EQ(frame.features.sizes(), (std::vector<int64_t>{1, 4, 32, 32}));
  // Positions away from feature-cell edges, where the bilinear features are smooth.
  const auto x = ((torch::randint(4, 12, {64, 2}) + 0.37) / 16.0 * 2 - 1)
                     .to(torch::kFloat32)
                     .requires_grad_(true);
  const auto uv = net->forward(x, frame);
  const auto J = uvfit::uvJacobian(net, x, uv, frame, true, 0);
  const auto reference = numericJacobian(net, x.detach(), frame);
  EXPECT_LT((J - reference).abs().max().item<double>(),
            2e-3 * (1 + reference.abs().max().item<double>()));
  // The features are part of that derivative: a different feature map changes J.
  const uvfit::FrameMaps scaled{frame.features * 3, frame.proxy, frame.code};
  const auto other = uvfit::uvJacobian(net, x, net->forward(x, scaled), scaled, true, 0);
  EXPECT_GT((other - J).abs().max().item<double>(), 1e-4);

  // Forward differences agree to their own truncation error.
  const auto fd = uvfit::uvJacobian(net, x.detach(), uv.detach(), frame, false, 1e-3);
  EXPECT_LT((fd - reference).abs().max().item<double>(),
            2e-2 * (1 + reference.abs().max().item<double>()));
}

}  // namespace

TEST(UvNetwork, AutogradJacobianIsTheTotalDerivativeThroughTheFeatures) {
  expectTotalDerivative(false);
}

TEST(UvNetwork, TheProxyResidualFormKeepsTheTotalDerivative) {
  expectTotalDerivative(true);
}

TEST(UvNetwork, TheResNetEncoderKeepsTheTotalDerivative) {
  expectTotalDerivative(false, Encoder::ResNet18);
}

TEST(UvNetwork, TheProxyResidualFormStartsAtTheProxy) {
  FitSettings settings = FitSettings::named("default");
  auto generator = at::make_generator<at::CPUGeneratorImpl>(1);
  uvfit::UvNetwork net(settings, 1, generator);
  const auto proxy = torch::rand({1, 2, 32, 32});
  const auto x = (torch::randint(0, 32, {50, 2}) + 0.5) / 16.0 - 1;
  const auto uv =
      net->forward(x.to(torch::kFloat32),
                   net->frameMaps(torch::rand({1, uvfit::kEncoderInputs, 32, 32}), proxy, 0));
  // Pixel centres: the bilinear sample is the proxy's own value there.
  const auto ix = x.select(1, 0).add(1).mul(16).sub(0.5).round().to(torch::kLong);
  const auto iy = x.select(1, 1).add(1).mul(16).sub(0.5).round().to(torch::kLong);
  const auto expected = torch::stack({proxy[0][0].index({iy, ix}), proxy[0][1].index({iy, ix})}, 1);
  EXPECT_LT((uv - expected).abs().max().item<double>(), 1e-5);
}
