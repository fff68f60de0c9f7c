#include "uvfit/UvNetwork.h"

#include <gtest/gtest.h>

using namespace weft;

namespace {

// Central differences of the whole map x -> g(x, f(x)) at each position.
torch::Tensor numericJacobian(uvfit::UvNetwork& net, const torch::Tensor& x, const torch::Tensor& features) {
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

}  // namespace

TEST(UvNetwork, AutogradJacobianIsTheTotalDerivativeThroughTheFeatures) {
  torch::manual_seed(3);
  FitSettings settings = FitSettings::named("preview");
  settings.featureChannels = 4;
  auto generator = at::make_generator<at::CPUGeneratorImpl>(3);
  uvfit::UvNetwork net(settings, generator);
  const auto colour = torch::rand({1, uvfit::kEncoderInputs, 64, 64});
  // A few steps of training first, so the features carry real structure.
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-2));
  for (int k = 0; k < 20; ++k) {
    const auto x = torch::rand({256, 2}) * 2 - 1;
    const auto loss = (net->forward(x, net->featureMaps(colour)) - x.flip(1)).pow(2).mean();
    adam.zero_grad();
    loss.backward();
    adam.step();
  }
  const auto features = net->featureMaps(colour).detach();
  // Positions away from feature-cell edges, where the bilinear features are smooth.
  const auto x = ((torch::randint(4, 12, {64, 2}) + 0.37) / 16.0 * 2 - 1).to(torch::kFloat32).requires_grad_(true);
  const auto uv = net->forward(x, features);
  const auto J = uvfit::uvJacobian(net, x, uv, features, true, 0);
  const auto reference = numericJacobian(net, x.detach(), features);
  EXPECT_LT((J - reference).abs().max().item<double>(), 2e-3 * (1 + reference.abs().max().item<double>()));
  // The features are part of that derivative: a different feature map changes J.
  const auto other = uvfit::uvJacobian(net, x, net->forward(x, features * 3), features * 3, true, 0);
  EXPECT_GT((other - J).abs().max().item<double>(), 1e-4);

  // Forward differences agree to their own truncation error.
  const auto fd = uvfit::uvJacobian(net, x.detach(), uv.detach(), features, false, 1e-3);
  EXPECT_LT((fd - reference).abs().max().item<double>(), 2e-2 * (1 + reference.abs().max().item<double>()));
}
