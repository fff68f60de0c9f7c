#include "uvfit/Losses.h"

namespace weft::uvfit {

torch::Tensor geometricLoss(const Jacobian& J, const torch::Tensor& E, const torch::Tensor& F,
                            const torch::Tensor& G, const torch::Tensor& weight, GeoTerms terms) {
  const auto r1 = J.ux * J.ux + J.vx * J.vx - E;
  const auto r2 = J.uy * J.uy + J.vy * J.vy - G;
  const auto r3 = J.ux * J.uy + J.vx * J.vy - F;
  const auto distance = r1 * r1 + r2 * r2, angle = r3 * r3;
  const auto sum = terms == GeoTerms::Distance ? distance
                   : terms == GeoTerms::Angle  ? angle
                                               : distance + angle;
  return (weight * sum).mean();
}

namespace {
torch::Tensor squaredDistance(const UvBatch& a, const UvBatch& b) {
  const auto du = a.u - b.u, dv = a.v - b.v;
  return du * du + dv * dv;
}
}  // namespace

torch::Tensor proximityLoss(const UvBatch& uv, const UvBatch& proxy) {
  return squaredDistance(uv, proxy).mean();
}

torch::Tensor orientationLoss(const Jacobian& J, double orientation) {
  return torch::relu(-orientation * (J.ux * J.vy - J.uy * J.vx)).mean();
}

torch::Tensor temporalLoss(const UvBatch& now, const UvBatch& next, const torch::Tensor& valid,
                           double letGo) {
  const auto count = valid.sum().clamp_min(1.0);
  torch::Tensor miss = squaredDistance(now, next);
  if (letGo > 0) miss = miss.clamp_max(letGo * letGo);
  return (miss * valid).sum() / count;
}

}  // namespace weft::uvfit
