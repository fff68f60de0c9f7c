#pragma once

// The local/global solver (docs/method.md): the map's own working pixels, moved by alternating a
// local step (per 2x2 quad of pixels, the rotation R closest to the map's Jacobian against A, the
// symmetric square root of the metric the normals give, so that J = R A is an isometry) and a
// global step (a sparse linear least-squares solve for u and v with R fixed, whose matrix does not
// change between iterations, so that it is factored once). Internal to core/uvfit.

#include <array>
#include <memory>

#include "uvfit/Solver.h"

namespace weft::uvfit {

//! Row-major 2x2 matrices.
using Matrix2 = std::array<double, 4>;

//! The rotation (det +1) that maximises tr(R^T S): the closest rotation to S in the Frobenius
//! norm, also where S is a reflection or singular.
Matrix2 closestRotation(const Matrix2& S);
//! The symmetric positive square root A of the metric [[E, F], [F, G]]: A^2 = the metric, so a
//! Jacobian J is an isometry exactly when J = R A for a rotation R.
Matrix2 metricRoot(double E, double F, double G);

class LocalGlobalSolver : public Solver {
 public:
  explicit LocalGlobalSolver(const SolverInputs& inputs);
  ~LocalGlobalSolver() override;
  torch::nn::Module& model() override;
  torch::Tensor query(int t, const torch::Tensor& positions) override;
  bool updatesItself() const override { return true; }
  FitStep iterate() override;
  //! Sparse Cholesky factorisations made: one per frame and one of the coarse system (for more
  //! than one frame), all when the solver is built.
  int factorizations() const;

 private:
  struct System;
  std::unique_ptr<System> system_;
};

}  // namespace weft::uvfit
