#pragma once

// The clip's energy as the local/global solver sees it (docs/method.md): per 2x2 quad of working
// pixels the isometry's target J = R A, the proxy as a weak anchor, and flow links between each
// frame and the next, with each frame's block of the global step's matrix factored once.
// Internal to core/uvfit; no torch in it.

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <array>
#include <memory>
#include <vector>

#include "prepare/PreparedClip.h"
#include "uvfit/FitSettings.h"
#include "uvfit/LocalGlobalWindows.h"
#include "uvfit/Trainer.h"

namespace weft::uvfit {

//! Row-major 2x2 matrices.
using Matrix2 = std::array<double, 4>;

//! The rotation (det +1) that maximises tr(R^T S): the closest rotation to S in the Frobenius
//! norm, also where S is a reflection or singular.
Matrix2 closestRotation(const Matrix2& S);
//! The symmetric positive square root A of the metric [[E, F], [F, G]]: A^2 = the metric, so a
//! Jacobian J is an isometry exactly when J = R A for a rotation R.
Matrix2 metricRoot(double E, double F, double G);

class LocalGlobalSystem {
 public:
  //! Builds and factors the system of `window`'s frames (in parallel on `threads`), with `half`
  //! working pixels per normalised unit; refuses a window whose factors would not fit in memory.
  LocalGlobalSystem(const FitSettings& settings, const PreparedClip& prepared, double half,
                    int threads, const FrameWindow& window = {});
  ~LocalGlobalSystem();

  int frames() const { return static_cast<int>(pixel_.size()); }
  int unknowns() const { return offset_.back(); }
  const UvValues& proxy() const { return proxy_; }
  int factorizations() const { return factorizations_; }

  //! The frame the window's frame t is, in the clip.
  const PreparedFrame& frame(int t) const { return prepared_.frames[window_.first + t]; }
  //! Whether frame t is the held frame, whose unknowns the steps leave as they are.
  bool held(int t) const { return t == 0 && window_.held; }

  //! The local step: per quad, the closest rotation to the map's Jacobian against A, into
  //! `rotation` (resized to the quads; a buffer of the right size is reused as it is).
  void rotations(const UvValues& x, std::vector<Matrix2>& rotation) const;
  //! The local step of the flow links: each link's offset (its miss where it lets go, else 0).
  UvValues linkOffsets(const UvValues& x) const;
  //! The global step from x: each frame's block minimised with its neighbours as they are (the
  //! even frames, then the odd ones), then the coarse correction; the energy never rises.
  void globalStep(const std::vector<Matrix2>& rotation, const UvValues& offsets, UvValues& x) const;
  //! The energy of x with the rotations of the local step at x (the links' truncated loss exact).
  FitStep losses(const UvValues& x, const std::vector<Matrix2>& rotation) const;

  //! A 2x2 block of working pixels with its metric root, and a flow link from a pixel of one
  //! frame to the next (defined in the .cpp).
  struct Quad;
  struct Link;

 private:
  using SparseMatrix = Eigen::SparseMatrix<double>;
  using Factor = Eigen::SimplicialLDLT<SparseMatrix>;
  // The coarse space: per frame, bilinear hats on kCoarseSide x kCoarseSide nodes over the
  // working grid. Its exact solve moves what the frame-by-frame solve moves slowly: a stretch
  // or turn that every frame needs alike, which the flow links resist one frame at a time.
  static constexpr int kCoarseSide = 8, kCoarseNodes = kCoarseSide * kCoarseSide;

  void buildTerms();
  void factorFrames();
  SparseMatrix prolongation(int t) const;
  UvValues residual(const UvValues& x, const std::vector<Matrix2>& rotation,
                    const UvValues& offsets) const;
  void coarseCorrection(const std::vector<Matrix2>& rotation, const UvValues& offsets,
                        UvValues& x) const;
  void solveFrame(int t, const std::vector<Matrix2>& rotation, const UvValues& offsets,
                  UvValues& x) const;
  Eigen::RowVector2d miss(const Link& link, const UvValues& x) const;

  const FitSettings& settings_;
  const PreparedClip& prepared_;
  FrameWindow window_;
  int threads_ = 1;
  double half_;
  double flip_ = 1;
  double proxWeight_ = 0, tmpWeight_ = 0;
  std::vector<int> offset_;              // offset_.back() = all unknowns
  std::vector<std::vector<int>> pixel_;  // per frame
  UvValues proxy_;
  std::vector<Quad> quads_;     // in the order of their frames
  std::vector<int> quadStart_;  // frame t's quads: quadStart_[t] to quadStart_[t+1]
  std::vector<Link> links_;     // in the order of their frames
  std::vector<int> linkStart_;  // frame t's links to t+1: linkStart_[t] to linkStart_[t+1]
  std::vector<std::unique_ptr<Factor>> factors_;  // per frame: its block of the clip's matrix
  std::vector<SparseMatrix> prolongation_;        // per frame: coarse nodes to its unknowns
  std::unique_ptr<Factor> coarse_;
  int factorizations_ = 0;
};

}  // namespace weft::uvfit
