#include "uvfit/Losses.h"

namespace weft::uvfit {

torch::Tensor geometricLoss(const torch::Tensor& J, const torch::Tensor& E, const torch::Tensor& F,
                            const torch::Tensor& G, const torch::Tensor& weight, GeoTerms terms) {
  const auto ux = J.select(1, 0).select(1, 0), uy = J.select(1, 0).select(1, 1);
  const auto vx = J.select(1, 1).select(1, 0), vy = J.select(1, 1).select(1, 1);
  const auto r1 = ux * ux + vx * vx - E;
  const auto r2 = uy * uy + vy * vy - G;
  const auto r3 = ux * uy + vx * vy - F;
  const auto distance = r1 * r1 + r2 * r2, angle = r3 * r3;
  const auto sum = terms == GeoTerms::Distance ? distance : terms == GeoTerms::Angle ? angle : distance + angle;
  return (weight * sum).mean();
}

torch::Tensor proximityLoss(const torch::Tensor& uv, const torch::Tensor& proxy) {
  return (uv - proxy).pow(2).sum(1).mean();
}

torch::Tensor orientationLoss(const torch::Tensor& J, double orientation) {
  const auto det = J.select(1, 0).select(1, 0) * J.select(1, 1).select(1, 1) -
                   J.select(1, 0).select(1, 1) * J.select(1, 1).select(1, 0);
  return torch::relu(-orientation * det).mean();
}

torch::Tensor temporalLoss(const torch::Tensor& now, const torch::Tensor& next, const torch::Tensor& valid) {
  const auto count = valid.sum().clamp_min(1.0);
  return ((now - next).pow(2).sum(1) * valid).sum() / count;
}

}  // namespace weft::uvfit
