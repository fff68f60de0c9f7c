#pragma once

// The seam between the trainer and what represents the map. Internal to core/uvfit and its
// tests: it brings in torch/torch.h.

#include <torch/torch.h>

#include <memory>
#include <vector>

#include "io/Image.h"
#include "prepare/PreparedClip.h"
#include "uvfit/FitSettings.h"
#include "uvfit/Trainer.h"

namespace weft::uvfit {

//! What a solver is built on. The trainer owns all of it for the whole fit; one random stream
//! draws every batch, so that a resumed fit draws the same ones as an uninterrupted fit. A
//! solver copies what its steps read out of `prepared` and may release each frame's solver
//! layers (PreparedFrame::releaseSolverLayers) as soon as it has; the trainer releases them all
//! once the solver is built.
struct SolverInputs {
  const FitSettings& settings;
  PreparedClip& prepared;
  torch::Device device;
  torch::Generator& generator;
};

//! A step's losses before the optimiser sees them.
struct StepLosses {
  torch::Tensor total;
  FitStep values;
  int64_t pixels = 0;
};

//! Where a direct solver that solves the clip window after window stands: the trainer stops
//! when the last window's losses settle, and allows its iteration limit per window.
struct SolverWindows {
  int count = 1;       //!< windows of frames
  int current = 0;     //!< the one being solved
  int iterations = 0;  //!< iterations it has had so far
};

//! One way of representing and training the map (settings.solver names it). The trainer keeps
//! the loop, the schedule, the best state, checkpoints, progress and peeks; a solver keeps its
//! per-frame data, its losses and its map query. A new solver is a new file pair, a value of
//! SolverKind and a line in makeSolver.
//!
//! Two kinds: a gradient solver gives the trainer its losses and Adam steps its parameters; a
//! direct solver (updatesItself) moves its map itself, one iteration at a time, until the
//! trainer sees its losses settle (converge_below).
class Solver {
 public:
  virtual ~Solver() = default;
  //! What checkpoints save: the parameters the optimiser trains, or a direct solver's state.
  virtual torch::nn::Module& model() = 0;
  //! Frame t's map at `positions` (n, 2), both in the working grid's normalised units.
  virtual torch::Tensor query(int t, const torch::Tensor& positions) = 0;

  virtual bool updatesItself() const { return false; }
  //! Direct solvers that solve the clip in windows of frames, one after another: where they are.
  virtual SolverWindows windows() const { return {}; }
  //! Whether the solver reads the frames' solver layers after it is built (it then releases
  //! them itself as it goes); else the trainer releases them once it is built.
  virtual bool keepsSolverLayers() const { return false; }
  //! Gradient solvers: the losses of one step; during the warm-up, L_prox alone.
  virtual StepLosses losses(bool warmup);
  //! Direct solvers: one iteration, and the losses it reached.
  virtual FitStep iterate();
};

std::unique_ptr<Solver> makeSolver(const SolverInputs& inputs);

// ---- shared by the solvers ----------------------------------------------------------------------

//! Half the working grid's side: the normalised unit, in working pixels.
double halfSizeOf(const PreparedClip& prepared);
torch::Tensor tensorOf(const Image& image, const torch::Device& device);
//! Each pixel outside the mask takes the values of the nearest garment pixel (with `linearly`,
//! plus that pixel's differences times the offset: the map's first-order continuation), so that
//! bilinear samples at the mask's edge read the garment rather than zeros or values no loss saw.
Image extendPastMask(const Image& values, const Image& mask, bool linearly = false);
//! A pixel's weight in L_geo: the preparation's, over ((E + G) / 2)^2 with relative weights.
float geoWeight(const PreparedFrame& f, int x, int y, bool relative);
//! Frame t's proxy in normalised units, extended past its mask, as a (1, 2, W, W) tensor.
torch::Tensor proxyMap(const SolverInputs& inputs, int t);
//! A working-grid map (2 channels, normalised units, valid inside `mask`) continued past the
//! mask to first order and sampled bilinearly at `positions` (n, 2) on `device`: (n, 2).
torch::Tensor sampleWorkingMap(const Image& values, const Image& mask,
                               const torch::Tensor& positions, const torch::Device& device);

}  // namespace weft::uvfit
