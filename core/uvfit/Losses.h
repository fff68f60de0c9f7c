#pragma once

// The paper's losses (docs/method.md) on batches of pixels, as LibTorch tensors. Included only by
// the trainer's implementation and its tests: it brings in torch/torch.h.

#include <torch/torch.h>

#include "uvfit/FitSettings.h"

namespace weft::uvfit {

//! (u, v) at a batch of pixels, each (B). One tensor per coordinate rather than a (B, 2) one, so
//! that the field solver's gathers feed the losses without stacking and selecting.
struct UvBatch {
  torch::Tensor u, v;
  //! From a (B, 2) tensor.
  static UvBatch of(const torch::Tensor& uv) { return {uv.select(1, 0), uv.select(1, 1)}; }
};

//! The Jacobian's four entries at a batch of pixels, each (B).
struct Jacobian {
  torch::Tensor ux, uy, vx, vy;
  //! From J (B, 2, 2) with J[b][0] = (u_x, u_y), J[b][1] = (v_x, v_y).
  static Jacobian of(const torch::Tensor& J) {
    const auto u = J.select(1, 0), v = J.select(1, 1);
    return {u.select(1, 0), u.select(1, 1), v.select(1, 0), v.select(1, 1)};
  }
};

//! L_geo: mean over pixels of weight * (r1^2 + r2^2 + r3^2), the residuals of J^T J =
//! [[E,F],[F,G]]; E, F, G, weight are (B).
torch::Tensor geometricLoss(const Jacobian& J, const torch::Tensor& E, const torch::Tensor& F,
                            const torch::Tensor& G, const torch::Tensor& weight,
                            GeoTerms terms = GeoTerms::All);

//! L_prox: mean squared distance to the proxy.
torch::Tensor proximityLoss(const UvBatch& uv, const UvBatch& proxy);

//! L_z: mean of max(0, -s det J): zero while the map keeps the orientation s (+1 or -1).
torch::Tensor orientationLoss(const Jacobian& J, double orientation);

//! L_tmp: mean over valid pixels of |g_t(x) - g_t+1(x + flow)|^2; `valid` is (B) of 0/1. With
//! `letGo` > 0, each pixel's term is min(|d|^2, letGo^2) (a truncated quadratic, in the maps'
//! units): a link that misses by more pulls with no force, so a hand's flow cannot drag the cloth.
torch::Tensor temporalLoss(const UvBatch& now, const UvBatch& next, const torch::Tensor& valid,
                           double letGo = 0);

}  // namespace weft::uvfit
