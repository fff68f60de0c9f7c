#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "clip/UvMap.h"
#include "common/Progress.h"
#include "prepare/PreparedClip.h"
#include "uvfit/FitSettings.h"

namespace weft {

class Clip;

//! The losses and speed of one training step.
struct FitStep {
  int iteration = 0;
  double total = 0, geo = 0, prox = 0, z = 0, tmp = 0;
  double pixelsPerSecond = 0;
};

//! How far a training loss still fell over the last `span` (a share) of its steps: the mean of its
//! last `window` (a share) of the steps against the mean of the `window` ending at 1 - span,
//! relative to the last (negative: it rose). Means over windows, since a gradient solver's losses
//! come from random batches. NaN for fewer than two losses.
double lossFall(const std::vector<double>& losses, double span, double window);

//! Whether a checkpoint stamped with these settings (as JSON; keys it lacks have their defaults)
//! can resume a fit with `settings`: all must agree but iterations, checkpoint_every, device,
//! threads and preset.
bool resumableWith(const std::string& stamp, const FitSettings& settings);

//! Sees every tenth step's losses as training runs (the GUI's loss chart).
using FitObserver = std::function<void(const FitStep&)>;

class Trainer;

//! A look at the map while it trains (the GUI's live UV grid): `readMap` is called on the
//! training thread between steps, at most every `seconds`, to read the map through the trainer.
struct FitPeek {
  double seconds = 3;
  std::function<void(const Trainer&)> readMap;
};

//! The core training job: owns the map (network or field), the optimiser and the prepared clip,
//! runs steps, reports, checkpoints and resumes. The GUI drives this same object from a worker
//! thread; the CLI from its main thread. No LibTorch type appears here, so the UI need not include
//! it.
class Trainer {
 public:
  //! Builds the map on the device the settings name; throws weft::Error if it is not there.
  Trainer(PreparedClip prepared, FitSettings settings);
  ~Trainer();
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  //! One optimisation step.
  FitStep step();
  int iteration() const;
  //! Whether the steps are spent or the losses have settled (converged).
  bool done() const;
  //! The steps a fit may take: the settings' iterations, for each window of frames of a direct
  //! solver that solves the clip in windows.
  int iterationLimit() const;
  //! A direct solver's last iteration changed the total loss by at most converge_below
  //! (relative), in its last window of frames; a gradient solver's loss, after kPlateauFirstStep
  //! steps, changed by less than plateau_below over the last 20% of its steps (lossFall: the means
  //! of the last 10% and of the 10% ending at 80%). Never where plateau_below is 0.
  bool converged() const;
  static constexpr int kPlateauFirstStep = 1000;
  const FitSettings& settings() const;
  const PreparedClip& prepared() const;
  //! Every step so far (kept in checkpoints, so a resumed run continues the same trace).
  const std::vector<FitStep>& trace() const;

  //! Runs to the end, reporting to the sink (fraction, losses, pixels/s, ETA) and writing a
  //! checkpoint every settings().checkpointEvery steps (later where the last checkpoint took
  //! more than a ninth of the time since it: a long clip's) and when asked to stop (then
  //! rethrows Cancelled). The best state by the training loss is restored at the end.
  void run(const std::filesystem::path& checkpoint, const ProgressSink& progress,
           const FitObserver& observer = {}, const FitPeek& peek = {});

  //! Lets go of what only training reads (the optimiser's moments, the best state kept aside),
  //! once the last checkpoint is written: a long clip's maps are then written in the memory the
  //! training held. The trainer still gives maps but no longer steps or checkpoints (both throw).
  void releaseTraining();

  //! Writes model, optimiser, step count, random-number state and trace, atomically.
  void saveCheckpoint(const std::filesystem::path& path) const;
  //! Restores all of it; throws weft::Error naming the file if it was made with other settings
  //! (the number of steps, the device and the thread count may differ).
  void loadCheckpoint(const std::filesystem::path& path);

  //! The UV maps of every frame at the clip's full resolution, in full-resolution pixels of arc
  //! length: the network queried at full-resolution pixel centres, or the field sampled there.
  std::vector<UvMap> uvMaps(const Clip& clip) const;
  //! Frame t's map, as uvMaps gives it.
  UvMap uvMap(const Clip& clip, int t) const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace weft
