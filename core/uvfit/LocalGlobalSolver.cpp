#include "uvfit/LocalGlobalSolver.h"

#include <algorithm>
#include <cmath>

#include "common/Error.h"
#include "uvfit/LocalGlobalSystem.h"

namespace weft::uvfit {

namespace {

// What checkpoints save: the whole clip's unknowns (the trainer's trace holds the losses), and
// for a clip solved in windows, the window being solved and the iterations it has had.
struct State : torch::nn::Module {
  State(int64_t unknowns, bool windowed) {
    uv = register_buffer("uv", torch::zeros({unknowns, 2}, torch::kFloat64));
    if (windowed) window = register_buffer("window", torch::zeros({2}, torch::kInt64));
  }
  torch::Tensor uv, window;
};

// What a window's system may take: 4 GiB, or half of this machine's memory where that is less
// (the 82-frame dress's whole clip counts 2.2 GB).
double windowBudget() {
  const double memory = machineMemoryBytes();
  return std::min(4.0 * (1 << 30), memory > 0 ? 0.5 * memory : 1e300);
}

// Iterations remembered by the acceleration: five took the 82-frame dress to its floor in 30
// iterations where the plain iterations took 54; ten did no better.
constexpr int kHistory = 5;

}  // namespace

// The iterations over the system: the state the checkpoints save and the acceleration's memory.
//
// Anderson acceleration (Walker & Ni 2011; for local/global solvers, Peng et al. 2018): the last
// few iterations' steps f = G(y) - y and results G(y) give the combination of them whose step is
// least, a point ahead of G(y) along the way the iterations have been going. It is taken only
// where its energy is below the state's, so the losses still fall at every iteration. It is not
// checkpointed: a resumed fit rebuilds it from its map and reaches the same floor.
//
// A clip too long for its system to fit in memory at once is solved in windows of frames, one
// after the other (planWindows). Each later window begins at a frame of the one before, held as
// that window left it, and solves the frames after it again: the map carries on from the held
// frame through the flow links, its proxy placed where the held frame has the cloth, and the
// frames where the windows meet see the frames after them. Only the window being solved has a
// system.
struct LocalGlobalSolver::Iterations {
  explicit Iterations(const SolverInputs& in)
      : inputs(in), half(halfSizeOf(in.prepared)), flip(in.prepared.orientation < 0 ? -1 : 1) {
    const std::vector<PreparedFrame>& frames = in.prepared.frames;
    std::vector<std::vector<int>> pixels;
    std::vector<size_t> counts;
    clipOffset.assign(1, 0);
    for (const PreparedFrame& f : frames) {
      pixels.push_back(garmentPixels(f));
      counts.push_back(pixels.back().size());
      clipOffset.push_back(clipOffset.back() + static_cast<int>(counts.back()));
    }
    windows = planWindows(counts, in.settings.windowFrames, windowBudget());
    state = std::make_shared<State>(clipOffset.back(), windows.size() > 1);
    // Every frame starts at its proxy.
    for (size_t t = 0; t < frames.size(); ++t)
      storeRows(clipOffset[t], proxyValues(frames[t], pixels[t], flip));
    if (windowed())  // the layers of the frames waiting for their window, but what no step reads
      for (PreparedFrame& f : in.prepared.frames) f.colour = Image(), f.backFlow = Image();
    build(0, true);
  }

  SolverInputs inputs;
  double half, flip;
  std::vector<int> clipOffset;  // frame t's unknowns in the state: clipOffset[t] onwards
  std::vector<FrameWindow> windows;
  std::unique_ptr<LocalGlobalSystem> system;  // of windows[built]
  int built = -1, windowIterations = 0, factorizations = 0;
  std::shared_ptr<State> state;
  std::vector<UvValues> stepChanges, resultChanges;  // oldest first, at most kHistory
  Eigen::MatrixXd products;                          // of stepChanges with each other
  UvValues lastStep, lastResult;                     // f and G(y) of the last iteration
  std::vector<Matrix2> stateRotations;               // the local step at the state, if known
  std::vector<Matrix2> spareRotations;               // the next state's, in a reused buffer
  double stateEnergy = 0;
  int accelerated = 0;

  bool windowed() const { return windows.size() > 1; }

  // Window k's system in place of the last one's, whose factors go first; the solver layers of
  // the frames no later window solves are let go once it is built.
  void build(int k, bool fresh) {
    system.reset();
    FrameWindow& w = windows[k];
    if (w.held) {
      // Where the held frame puts the proxy: a fresh window starts from the proxy placed so.
      const int t = w.first;
      w.proxyPlacement =
          placeOnHeld(inputs.prepared.frames[t], frameRows(t), inputs.prepared.frames[t + 1], flip);
      // The frames the window before solved start where it left them.
      const int solved = k > 0 ? windows[k - 1].first + windows[k - 1].count : 0;
      if (fresh)
        for (int f = std::max(t + 1, solved); f < t + w.count; ++f) {
          const PreparedFrame& frame = inputs.prepared.frames[f];
          UvValues start = proxyValues(frame, garmentPixels(frame), flip);
          w.proxyPlacement.apply(start);
          storeRows(clipOffset[f], start);
        }
    }
    system = std::make_unique<LocalGlobalSystem>(inputs.settings, inputs.prepared, half,
                                                 inputs.settings.threadCount(), w);
    built = k;
    factorizations += system->factorizations();
    forget();
    stateRotations.clear();
    // The next window holds the frame it begins with (which keeps the layers a held frame
    // reads) and solves the ones after it again.
    const int last =
        k + 1 < static_cast<int>(windows.size()) ? windows[k + 1].first + 1 : w.first + w.count;
    if (windowed())
      for (int t = w.first; t < last; ++t) inputs.prepared.frames[t].releaseSolverLayers();
  }
  // After a checkpoint is loaded: the window it names, with the iterations it had.
  void followState() {
    if (!windowed()) return;
    const torch::Tensor w = state->window.to(torch::kCPU);
    const int k = static_cast<int>(w[0].item<int64_t>());
    if (k < 0 || k >= static_cast<int>(windows.size()))
      throw Error("the checkpoint names window " + std::to_string(k) + " of " +
                  std::to_string(windows.size()));
    if (k != built) build(k, false);
    windowIterations = static_cast<int>(w[1].item<int64_t>());
  }
  void saveWindow() {
    if (windowed())
      state->window.set_data(torch::tensor({int64_t(built), int64_t(windowIterations)}));
  }

  // The state's rows [first, first + count) and new values from row `first` on; the buffer and
  // UvValues share a layout: (u, v) pairs, row by row.
  UvValues rows(int first, int count) const {
    const torch::Tensor uv = state->uv.to(torch::kCPU).contiguous();
    return Eigen::Map<const UvValues>(uv.data_ptr<double>() + 2 * first, count, 2);
  }
  void storeRows(int first, const UvValues& x) {
    torch::Tensor uv = state->uv.to(torch::kCPU).contiguous();  // the buffer itself, on the CPU
    Eigen::Map<UvValues>(uv.data_ptr<double>() + 2 * first, x.rows(), 2) = x;
    if (!uv.is_same(state->uv)) state->uv.set_data(uv.to(state->uv.device()));
  }
  UvValues frameRows(int t) const { return rows(clipOffset[t], clipOffset[t + 1] - clipOffset[t]); }
  // The window being solved.
  UvValues current() const { return rows(clipOffset[windows[built].first], system->unknowns()); }
  void store(const UvValues& x) { storeRows(clipOffset[windows[built].first], x); }
  void forget() {
    stepChanges.clear(), resultChanges.clear();
    products.resize(0, 0);
    lastStep = lastResult = UvValues();
  }

  // The next start: the result moved by the least-squares combination of the remembered steps,
  // or nothing while there is no history.
  UvValues accelerate(const UvValues& start, const UvValues& result) {
    UvValues step = result - start;
    if (lastStep.size()) {
      if (static_cast<int>(stepChanges.size()) == kHistory) {  // the oldest makes room
        stepChanges.erase(stepChanges.begin());
        resultChanges.erase(resultChanges.begin());
        const Eigen::MatrixXd kept = products.bottomRightCorner(kHistory - 1, kHistory - 1);
        products = kept;
      }
      stepChanges.push_back(step - lastStep);
      resultChanges.push_back(result - lastResult);
      // The new difference's products with the others: the rest are as they were.
      const int m = static_cast<int>(stepChanges.size());
      products.conservativeResize(m, m);
      for (int a = 0; a < m; ++a)
        products(a, m - 1) = products(m - 1, a) =
            (stepChanges[a].array() * stepChanges[m - 1].array()).sum();
    }
    lastStep = std::move(step);
    lastResult = result;
    const int m = static_cast<int>(stepChanges.size());
    if (m == 0) return UvValues();
    // The normal equations of min |f - dF gamma|, with a small ridge for near-parallel steps.
    Eigen::MatrixXd normal = products;
    Eigen::VectorXd right(m);
    for (int a = 0; a < m; ++a) right(a) = (stepChanges[a].array() * lastStep.array()).sum();
    normal.diagonal().array() += 1e-10 * std::max(1e-300, normal.diagonal().maxCoeff());
    const Eigen::VectorXd gamma = normal.ldlt().solve(right);
    UvValues next = result;
    for (int a = 0; a < m; ++a) next -= gamma(a) * resultChanges[a];
    return next;
  }
};

LocalGlobalSolver::LocalGlobalSolver(const SolverInputs& inputs)
    : iterations_(std::make_unique<Iterations>(inputs)) {}

LocalGlobalSolver::~LocalGlobalSolver() = default;

torch::nn::Module& LocalGlobalSolver::model() {
  return *iterations_->state;
}

int LocalGlobalSolver::factorizations() const {
  return iterations_->factorizations;
}

SolverWindows LocalGlobalSolver::windows() const {
  const Iterations& s = *iterations_;
  return {static_cast<int>(s.windows.size()), s.built, s.windowIterations};
}

bool LocalGlobalSolver::keepsSolverLayers() const {
  return iterations_->windowed();
}

int LocalGlobalSolver::accelerated() const {
  return iterations_->accelerated;
}

FitStep LocalGlobalSolver::iterate() {
  Iterations& s = *iterations_;
  s.followState();
  const LocalGlobalSystem& system = *s.system;
  const UvValues start = s.current();
  if (s.stateRotations.empty()) {  // the first iteration, or the first after a resume
    system.rotations(start, s.stateRotations);
    s.stateEnergy = system.losses(start, s.stateRotations).total;
  }
  // Global step from the state with its local step's rotations and the links' offsets.
  UvValues x = start;
  system.globalStep(s.stateRotations, system.linkOffsets(start), x);
  // The next state: the accelerated point where its energy (after its local step) is below the
  // state's, else the global step's result, whose energy cannot be above the state's.
  UvValues next = s.accelerate(start, x);
  std::vector<Matrix2>& rotation = s.spareRotations;
  FitStep reached;
  if (next.size()) {
    system.rotations(next, rotation);
    reached = system.losses(next, rotation);
    if (reached.total < s.stateEnergy)
      ++s.accelerated;
    else
      s.forget(), next = UvValues();
  }
  if (!next.size()) {
    next = std::move(x);
    system.rotations(next, rotation);
    reached = system.losses(next, rotation);
  }
  const double before = s.stateEnergy;
  s.store(next);
  std::swap(s.stateRotations, rotation);
  s.stateEnergy = reached.total;
  ++s.windowIterations;
  // A window that has settled (by the trainer's rule) or reached its limit hands over to the
  // next, whose start is what this iteration reports.
  const bool settled = s.windowIterations >= 2 &&
                       std::abs(before - reached.total) <=
                           s.inputs.settings.convergeBelow * std::max(1e-300, reached.total);
  const int limit = s.inputs.settings.stepsFor(static_cast<int>(s.clipOffset.size()) - 1);
  if (s.built + 1 < static_cast<int>(s.windows.size()) &&
      (settled || s.windowIterations >= limit)) {
    s.build(s.built + 1, true);
    s.windowIterations = 0;
    const UvValues begin = s.current();
    s.system->rotations(begin, s.stateRotations);
    reached = s.system->losses(begin, s.stateRotations);
    s.stateEnergy = reached.total;
  }
  s.saveWindow();
  return reached;
}

torch::Tensor LocalGlobalSolver::query(int t, const torch::Tensor& positions) {
  const Iterations& s = *iterations_;
  const PreparedClip& p = s.inputs.prepared;
  const int w = p.crop.size;
  const torch::Tensor uv = s.state->uv.to(torch::kCPU).contiguous();
  const double* values = uv.data_ptr<double>();
  Image map = Image::make(w, w, 2);
  const std::vector<int> pixels = garmentPixels(p.frames[t]);
  for (size_t k = 0; k < pixels.size(); ++k) {
    const size_t i = s.clipOffset[t] + k, at = static_cast<size_t>(pixels[k]);
    map.pixels[2 * at] = static_cast<float>((values[2 * i] - p.proxyCentreX) / s.half);
    map.pixels[2 * at + 1] =
        static_cast<float>((s.flip * values[2 * i + 1] - p.proxyCentreY) / s.half);
  }
  return sampleWorkingMap(map, p.frames[t].mask, positions, s.inputs.device);
}

}  // namespace weft::uvfit
