#include "uvfit/UvField.h"

namespace weft::uvfit {

UvFieldImpl::UvFieldImpl(const torch::Tensor& proxyMaps, int levels) {
  proxy = register_buffer("proxy", proxyMaps);
  const int64_t frames = proxyMaps.size(0), size = proxyMaps.size(2);
  for (int l = 0; l < levels && size % (int64_t(1) << l) == 0 && (size >> l) >= 2; ++l) {
    grids.emplace_back();
    for (int64_t t = 0; t < frames; ++t)
      grids.back().push_back(
          register_parameter("level" + std::to_string(l) + "_frame" + std::to_string(t),
                             torch::zeros({2, size >> l, size >> l}, proxyMaps.options())));
  }
}

torch::Tensor UvFieldImpl::maps(int64_t first, int64_t count) const {
  auto level = [&](size_t l) {
    return torch::stack(
        std::vector<torch::Tensor>(grids[l].begin() + first, grids[l].begin() + first + count));
  };
  namespace F = torch::nn::functional;
  torch::Tensor out = level(grids.size() - 1);
  for (size_t l = grids.size() - 1; l-- > 0;)
    out = F::interpolate(out, F::InterpolateFuncOptions()
                                  .scale_factor(std::vector<double>{2, 2})
                                  .mode(torch::kBilinear)
                                  .align_corners(false)) +
          level(l);
  return out + proxy.slice(0, first, first + count);
}

}  // namespace weft::uvfit
