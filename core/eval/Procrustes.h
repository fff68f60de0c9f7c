#pragma once

#include <cstddef>

namespace weft {

//! A similarity of the plane: q = scale * R p + t, R a rotation or a reflection.
struct Similarity {
  double scale = 1;
  double r00 = 1, r01 = 0, r10 = 0, r11 = 1;
  double tx = 0, ty = 0;

  void apply(double px, double py, double& qx, double& qy) const {
    qx = scale * (r00 * px + r01 * py) + tx;
    qy = scale * (r10 * px + r11 * py) + ty;
  }
};

//! Accumulates point pairs (p from the prediction, q from the truth) and fits the similarity that
//! takes p closest to q in least squares, with a reflection where that fits better.
class ProcrustesFit {
 public:
  void add(double px, double py, double qx, double qy);
  std::size_t count() const { return n_; }
  Similarity solve() const;

 private:
  std::size_t n_ = 0;
  double sp[2] = {0, 0}, sq[2] = {0, 0};
  double spp = 0;                             // sum |p|^2
  double sxx = 0, sxy = 0, syx = 0, syy = 0;  // sum p_i q_j
};

}  // namespace weft
