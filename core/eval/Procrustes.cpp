#include "eval/Procrustes.h"

#include <cmath>

namespace weft {

void ProcrustesFit::add(double px, double py, double qx, double qy) {
  ++n_;
  sp[0] += px, sp[1] += py, sq[0] += qx, sq[1] += qy;
  spp += px * px + py * py;
  sxx += px * qx, sxy += px * qy, syx += py * qx, syy += py * qy;
}

Similarity ProcrustesFit::solve() const {
  Similarity best;
  if (n_ == 0) return best;
  const double n = static_cast<double>(n_);
  const double mp[2] = {sp[0] / n, sp[1] / n}, mq[2] = {sq[0] / n, sq[1] / n};
  // Centred cross terms C_ij = sum (p_i - mp_i)(q_j - mq_j) and the spread of p.
  const double cxx = sxx - n * mp[0] * mq[0], cxy = sxy - n * mp[0] * mq[1];
  const double cyx = syx - n * mp[1] * mq[0], cyy = syy - n * mp[1] * mq[1];
  const double var = spp - n * (mp[0] * mp[0] + mp[1] * mp[1]);
  if (var <= 0) {
    best.scale = 0;
    best.tx = mq[0], best.ty = mq[1];
    return best;
  }
  // Rotation by a: gain = cos a (cxx + cyy) + sin a (cxy - cyx). Reflection (p_y negated first):
  // gain = cos a (cxx - cyy) + sin a (cxy + cyx). The larger gain wins; scale = gain / var.
  const double rotA = std::atan2(cxy - cyx, cxx + cyy), rotGain = std::hypot(cxx + cyy, cxy - cyx);
  const double refA = std::atan2(cxy + cyx, cxx - cyy), refGain = std::hypot(cxx - cyy, cxy + cyx);
  const bool reflect = refGain > rotGain;
  const double a = reflect ? refA : rotA, c = std::cos(a), s = std::sin(a);
  // R = rot(a) * diag(1, reflect ? -1 : 1)
  best.r00 = c, best.r10 = s;
  best.r01 = reflect ? s : -s, best.r11 = reflect ? -c : c;
  best.scale = (reflect ? refGain : rotGain) / var;
  best.tx = mq[0] - best.scale * (best.r00 * mp[0] + best.r01 * mp[1]);
  best.ty = mq[1] - best.scale * (best.r10 * mp[0] + best.r11 * mp[1]);
  return best;
}

}  // namespace weft
