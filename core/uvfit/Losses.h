#pragma once

// The paper's losses (METHOD.md) on batches of pixels, as LibTorch tensors. Included only by the
// trainer's implementation and its tests: it brings in torch/torch.h.

#include <torch/torch.h>

namespace weft::uvfit {

//! Which residuals of J^T J = [[E,F],[F,G]] L_geo sums (the paper's ablation): all three, the
//! distance terms r1 (E) and r2 (G) only, or the angle term r3 (F) only.
enum class GeoTerms { All, Distance, Angle };

//! L_geo: mean over pixels of weight * (r1^2 + r2^2 + r3^2), the residuals of J^T J = [[E,F],[F,G]].
//! J is (B, 2, 2) with J[b][0] = (u_x, u_y), J[b][1] = (v_x, v_y); E, F, G, weight are (B).
torch::Tensor geometricLoss(const torch::Tensor& J, const torch::Tensor& E, const torch::Tensor& F,
                            const torch::Tensor& G, const torch::Tensor& weight, GeoTerms terms = GeoTerms::All);

//! L_prox: mean squared distance to the proxy, (B, 2) each.
torch::Tensor proximityLoss(const torch::Tensor& uv, const torch::Tensor& proxy);

//! L_z: mean of max(0, -s det J): zero while the map keeps the orientation s (+1 or -1).
torch::Tensor orientationLoss(const torch::Tensor& J, double orientation);

//! L_tmp: mean over valid pixels of |g_t(x) - g_t+1(x + flow)|^2; `valid` is (B) of 0/1.
torch::Tensor temporalLoss(const torch::Tensor& now, const torch::Tensor& next, const torch::Tensor& valid);

}  // namespace weft::uvfit
