#include "uvfit/NetworkSolver.h"

#include <algorithm>

#include "uvfit/Losses.h"

namespace weft::uvfit {

NetworkSolver::NetworkSolver(const SolverInputs& inputs)
    : in_(inputs), halfSize_(halfSizeOf(inputs.prepared)) {
  const PreparedClip& prepared = in_.prepared;
  const int w = prepared.crop.size;
  for (size_t t = 0; t < prepared.frames.size(); ++t) {
    const PreparedFrame& f = prepared.frames[t];
    FrameData d;
    d.proxyMap = proxyMap(in_, static_cast<int>(t));
    std::vector<float> pos, metric, proxy, target, valid;
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) {
        if (f.mask.at(x, y) < 0.5f) continue;
        pos.push_back((x + 0.5f) / halfSize_ - 1), pos.push_back((y + 0.5f) / halfSize_ - 1);
        for (int c = 0; c < 3; ++c) metric.push_back(f.metric.at(x, y, c));
        metric.push_back(geoWeight(f, x, y, in_.settings.geoRelative));
        proxy.push_back(
            static_cast<float>((f.proxy.at(x, y, 0) - prepared.proxyCentreX) / halfSize_));
        proxy.push_back(
            static_cast<float>((f.proxy.at(x, y, 1) - prepared.proxyCentreY) / halfSize_));
        const bool hasFlow = !f.flow.empty();
        target.push_back(hasFlow ? (x + 0.5f + f.flow.at(x, y, 0)) / halfSize_ - 1 : 0);
        target.push_back(hasFlow ? (y + 0.5f + f.flow.at(x, y, 1)) / halfSize_ - 1 : 0);
        valid.push_back(hasFlow ? f.flowValid.at(x, y) : 0.0f);
      }
    const int64_t n = static_cast<int64_t>(valid.size());
    auto make = [&](std::vector<float>& v, std::vector<int64_t> shape) {
      return torch::from_blob(v.data(), shape, torch::kFloat32).clone().to(in_.device);
    };
    d.positions = make(pos, {n, 2});
    d.metric = make(metric, {n, 4});
    d.proxy = make(proxy, {n, 2});
    d.target = make(target, {n, 2});
    d.valid = make(valid, {n});
    // The encoder's input: RGB normalised, the proxy in the network's units, and the mask.
    Image input = Image::make(w, w, kEncoderInputs);
    for (int i = 0; i < w * w; ++i) {
      const float inside = f.mask.pixels[i] >= 0.5f ? 1.0f : 0.0f;
      for (int ch = 0; ch < 3; ++ch)
        input.pixels[6 * i + ch] = (f.colour.pixels[3 * i + ch] - 0.5f) / 0.25f;
      input.pixels[6 * i + 3] =
          inside * static_cast<float>((f.proxy.pixels[2 * i] - prepared.proxyCentreX) / halfSize_);
      input.pixels[6 * i + 4] =
          inside *
          static_cast<float>((f.proxy.pixels[2 * i + 1] - prepared.proxyCentreY) / halfSize_);
      input.pixels[6 * i + 5] = inside;
    }
    d.colour = tensorOf(input, in_.device).permute({2, 0, 1}).unsqueeze(0).contiguous();
    frames_.push_back(std::move(d));
  }
  net_ = UvNetwork(in_.settings, static_cast<int>(frames_.size()), in_.generator);
  net_->to(in_.device);
}

FrameMaps NetworkSolver::frameMaps(int t) {
  return net_->frameMaps(frames_[t].colour, frames_[t].proxyMap, t);
}

StepLosses NetworkSolver::losses(bool warmup) {
  const FitSettings& c = in_.settings;
  const int frameCount = static_cast<int>(frames_.size());
  const int t = static_cast<int>(torch::randint(0, frameCount, {1}, in_.generator).item<int64_t>());
  const FrameData& f = frames_[t];
  const auto pick =
      torch::randint(0, f.positions.size(0), {c.batch}, in_.generator, torch::kLong).to(in_.device);
  const auto positions = f.positions.index_select(0, pick).detach().requires_grad_(
      c.jacobian == JacobianMethod::Autograd);
  const auto metric = f.metric.index_select(0, pick);
  const FrameMaps now = frameMaps(t);
  const auto uv = net_->forward(positions, now);
  const auto prox = proximityLoss(UvBatch::of(uv), UvBatch::of(f.proxy.index_select(0, pick)));
  StepLosses out{(warmup ? 1.0 : c.weightProx) * prox, {}, c.batch};
  out.values.prox = prox.item<double>();
  if (warmup) return out;
  const auto J = Jacobian::of(uvJacobian(net_, positions, uv, now,
                                         c.jacobian == JacobianMethod::Autograd, 1.0 / halfSize_));
  const auto geo = geometricLoss(J, metric.select(1, 0), metric.select(1, 1), metric.select(1, 2),
                                 metric.select(1, 3), c.geoTerms);
  const auto z = orientationLoss(J, in_.prepared.orientation);
  out.total = out.total + c.weightGeo * geo + c.weightZ * z;
  out.values.geo = geo.item<double>();
  out.values.z = z.item<double>();
  if (c.weightTmp > 0 && t + 1 < frameCount) {
    const auto valid = f.valid.index_select(0, pick);
    const auto next = net_->forward(f.target.index_select(0, pick), frameMaps(t + 1));
    const auto tmp = temporalLoss(UvBatch::of(uv), UvBatch::of(next), valid);
    out.total = out.total + c.weightTmp * tmp;
    out.values.tmp = tmp.item<double>();
  }
  return out;
}

torch::Tensor NetworkSolver::query(int t, const torch::Tensor& positions) {
  const FrameMaps frame = frameMaps(t);
  const int64_t n = positions.size(0);
  std::vector<torch::Tensor> parts;
  for (int64_t b = 0; b < n; b += 65536)
    parts.push_back(net_->forward(positions.slice(0, b, std::min(n, b + 65536)), frame));
  return torch::cat(parts);
}

}  // namespace weft::uvfit
