#include "uvfit/LocalGlobalSolver.h"

#include "uvfit/LocalGlobalSystem.h"

namespace weft::uvfit {

namespace {

// What checkpoints save: the unknowns (the trainer's trace holds the losses).
struct State : torch::nn::Module {
  explicit State(int64_t unknowns) {
    uv = register_buffer("uv", torch::zeros({unknowns, 2}, torch::kFloat64));
  }
  torch::Tensor uv;
};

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
struct LocalGlobalSolver::Iterations {
  explicit Iterations(const SolverInputs& in)
      : inputs(in),
        system(in.settings, in.prepared, halfSizeOf(in.prepared), in.settings.threadCount()) {
    state = std::make_shared<State>(system.unknowns());
    store(system.proxy());
  }

  SolverInputs inputs;
  LocalGlobalSystem system;
  std::shared_ptr<State> state;
  std::vector<UvValues> stepChanges, resultChanges;  // oldest first, at most kHistory
  Eigen::MatrixXd products;                          // of stepChanges with each other
  UvValues lastStep, lastResult;                     // f and G(y) of the last iteration
  std::vector<Matrix2> stateRotations;               // the local step at the state, if known
  std::vector<Matrix2> spareRotations;               // the next state's, in a reused buffer
  double stateEnergy = 0;
  int accelerated = 0;

  // The buffer and UvValues share a layout: (u, v) pairs, row by row.
  UvValues current() const {
    const torch::Tensor uv = state->uv.to(torch::kCPU).contiguous();
    return Eigen::Map<const UvValues>(uv.data_ptr<double>(), system.unknowns(), 2);
  }
  void store(const UvValues& x) {
    torch::Tensor uv = torch::empty({system.unknowns(), 2}, torch::kFloat64);
    Eigen::Map<UvValues>(uv.data_ptr<double>(), system.unknowns(), 2) = x;
    state->uv.set_data(uv);
  }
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
  return iterations_->system.factorizations();
}

int LocalGlobalSolver::accelerated() const {
  return iterations_->accelerated;
}

FitStep LocalGlobalSolver::iterate() {
  Iterations& s = *iterations_;
  const LocalGlobalSystem& system = s.system;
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
  s.store(next);
  std::swap(s.stateRotations, rotation);
  s.stateEnergy = reached.total;
  return reached;
}

torch::Tensor LocalGlobalSolver::query(int t, const torch::Tensor& positions) {
  const Iterations& s = *iterations_;
  const LocalGlobalSystem& system = s.system;
  const PreparedClip& p = s.inputs.prepared;
  const int w = p.crop.size;
  const torch::Tensor uv = s.state->uv.to(torch::kCPU).contiguous();
  const double* values = uv.data_ptr<double>();
  Image map = Image::make(w, w, 2);
  const std::vector<int>& pixels = system.pixels(t);
  for (size_t k = 0; k < pixels.size(); ++k) {
    const size_t i = system.offset(t) + k, at = static_cast<size_t>(pixels[k]);
    map.pixels[2 * at] = static_cast<float>((values[2 * i] - p.proxyCentreX) / system.half());
    map.pixels[2 * at + 1] =
        static_cast<float>((system.flip() * values[2 * i + 1] - p.proxyCentreY) / system.half());
  }
  return sampleWorkingMap(map, p.frames[t].mask, positions, s.inputs.device);
}

}  // namespace weft::uvfit
