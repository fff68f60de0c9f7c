#pragma once

// The local/global solver (docs/method.md): the map's own working pixels, moved by alternating a
// local step (per 2x2 quad of pixels, the rotation R closest to the map's Jacobian against A, the
// symmetric square root of the metric the normals give, so that J = R A is an isometry) and a
// global step (a sparse linear least-squares solve for u and v with R fixed, whose matrix does not
// change between iterations, so that it is factored once), with Anderson acceleration. The energy
// and its factors are uvfit/LocalGlobalSystem.h. Internal to core/uvfit.

#include <memory>

#include "uvfit/Solver.h"

namespace weft::uvfit {

class LocalGlobalSolver : public Solver {
 public:
  explicit LocalGlobalSolver(const SolverInputs& inputs);
  ~LocalGlobalSolver() override;
  torch::nn::Module& model() override;
  torch::Tensor query(int t, const torch::Tensor& positions) override;
  bool updatesItself() const override { return true; }
  FitStep iterate() override;
  SolverWindows windows() const override;
  bool keepsSolverLayers() const override;
  //! Sparse Cholesky factorisations made: one per frame and one of the coarse system (for more
  //! than one frame), all when the solver is built, or in windows, when each window begins.
  int factorizations() const;
  //! Iterations that started from the accelerated point (the others from the last result).
  int accelerated() const;

 private:
  struct Iterations;
  std::unique_ptr<Iterations> iterations_;
};

}  // namespace weft::uvfit
