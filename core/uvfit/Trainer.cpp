#include "uvfit/Trainer.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "clip/Clip.h"
#include "common/AtomicFile.h"
#include "common/ComputeDevice.h"
#include "common/Error.h"
#include "common/LargeBuffers.h"
#include "uvfit/Solver.h"

namespace fs = std::filesystem;

// OpenBLAS's own switch, when LibTorch's BLAS is OpenBLAS (Debian's alternatives decide).
extern "C" void openblas_set_num_threads(int) __attribute__((weak));

namespace weft {

namespace {

// The settings a checkpoint must share with the run that resumes it: all but how long to train,
// how often to checkpoint, and where and on how many threads to run.
std::string fingerprint(const FitSettings& settings) {
  nlohmann::json j = settings;
  for (const char* free : {"iterations", "checkpoint_every", "device", "threads", "preset"})
    j.erase(free);
  return j.dump();
}

torch::Tensor textTensor(const std::string& text) {
  return torch::tensor(std::vector<int64_t>(text.begin(), text.end()), torch::kLong);
}

std::string tensorText(const torch::Tensor& t) {
  std::string text;
  const auto c = t.contiguous();
  for (int64_t i = 0; i < c.numel(); ++i)
    text.push_back(static_cast<char>(c.data_ptr<int64_t>()[i]));
  return text;
}

// How much the last step changed the total loss, relative to where it is now (infinite before two
// steps).
double lastChange(const std::vector<FitStep>& trace) {
  if (trace.size() < 2) return INFINITY;
  const double now = trace.back().total;
  return std::abs(trace[trace.size() - 2].total - now) / std::max(1e-300, now);
}

std::vector<double> totals(const std::vector<FitStep>& trace) {
  std::vector<double> t(trace.size());
  for (size_t i = 0; i < trace.size(); ++i) t[i] = trace[i].total;
  return t;
}

double secondsNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

bool resumableWith(const std::string& stamp, const FitSettings& settings) {
  // Read back as settings, not compared as text: a checkpoint from before a setting was added
  // lacks its key, and its run had that setting's default.
  FitSettings stamped;
  try {
    stamped = nlohmann::json::parse(stamp).get<FitSettings>();
  } catch (const std::exception&) {
    return false;  // unreadable, or from a newer Weft with settings this one does not know
  }
  return fingerprint(stamped) == fingerprint(settings);
}

double lossFall(const std::vector<double>& losses, double span, double window) {
  const int n = static_cast<int>(losses.size());
  if (n < 2) return NAN;
  const int steps = std::max(1, static_cast<int>(window * n)),
            mark = std::max(steps, static_cast<int>((1 - span) * n));
  const auto mean = [&](int end) {
    double sum = 0;
    for (int k = end - steps; k < end; ++k) sum += losses[k];
    return sum / steps;
  };
  const double last = mean(n);
  return (mean(mark) - last) / last;
}

struct Trainer::State {
  FitSettings settings;
  PreparedClip prepared;
  torch::Device device{torch::kCPU};
  torch::Generator generator;
  std::unique_ptr<uvfit::Solver> solver;
  std::unique_ptr<torch::optim::Adam> optimizer;
  std::vector<FitStep> trace;
  int iteration = 0;
  // The best state by the training loss (an average over steps, never the ground truth).
  double bestLoss = 1e30, smoothedLoss = -1;
  std::vector<torch::Tensor> best;
  // Which parameters have changed since `best` was taken: a new best copies those alone (the
  // field solver's steps reach a window of its frames, and a long clip's whole state is
  // gigabytes). Empty: all of them.
  std::vector<char> changedSinceBest;
  // The model's parameters, listed once: Module::parameters() names each one afresh (the field
  // solver has one per frame and level, 4800 at 600 frames: 7 ms of a 32 ms step).
  std::vector<torch::Tensor> parameters;
  bool released = false;  // releaseTraining

  void requireTraining() const {
    if (released) throw Error("the trainer has let its training state go (releaseTraining)");
  }

  torch::nn::Module& model() { return solver->model(); }
  const torch::nn::Module& model() const { return solver->model(); }
};

Trainer::Trainer(PreparedClip prepared, FitSettings settings) : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.settings = std::move(settings);
  s.settings.validate();
  s.settings.iterations = s.settings.stepsFor(static_cast<int>(prepared.frames.size()));
  s.prepared = std::move(prepared);
  s.device = torch::Device(resolveDevice(s.settings.device));
  // Measured on 2 cores (200 steps of the default clip): everything on one thread
  // (OMP_NUM_THREADS=1 from the start, as restartWithSingleThreadedMath arranges), 14.9 s; one
  // LibTorch thread over two OpenBLAS threads, 18.4 s; two of each, 27.8 s. The batches are too
  // small for threads to pay for themselves.
  torch::set_num_threads(s.settings.threadCount());
  if (openblas_set_num_threads) openblas_set_num_threads(s.settings.threadCount());
  torch::manual_seed(s.settings.seed);
  s.generator = at::make_generator<at::CPUGeneratorImpl>(s.settings.seed);
  s.solver = uvfit::makeSolver({s.settings, s.prepared, s.device, s.generator});
  s.parameters = s.model().parameters();
  if (!s.solver->keepsSolverLayers())
    for (PreparedFrame& f : s.prepared.frames) f.releaseSolverLayers();
  returnFreedMemory();
  if (!s.solver->updatesItself())
    s.optimizer = std::make_unique<torch::optim::Adam>(
        s.parameters, torch::optim::AdamOptions(s.settings.learningRate));
}

Trainer::~Trainer() = default;

int Trainer::iteration() const {
  return state_->iteration;
}
bool Trainer::done() const {
  return state_->iteration >= iterationLimit() || converged();
}

int Trainer::iterationLimit() const {
  return state_->settings.iterations * state_->solver->windows().count;
}

bool Trainer::converged() const {
  const State& s = *state_;
  if (s.solver->updatesItself()) {
    // Not while windows are still to come, or one has just begun (its start is no change).
    const uvfit::SolverWindows w = s.solver->windows();
    if (w.current + 1 < w.count || (w.count > 1 && w.iterations < 1)) return false;
    return lastChange(s.trace) <= s.settings.convergeBelow;
  }
  return s.settings.plateauBelow > 0 && s.iteration >= kPlateauFirstStep &&
         std::abs(lossFall(totals(s.trace), 0.2, 0.1)) < s.settings.plateauBelow;
}
const FitSettings& Trainer::settings() const {
  return state_->settings;
}
const PreparedClip& Trainer::prepared() const {
  return state_->prepared;
}
const std::vector<FitStep>& Trainer::trace() const {
  return state_->trace;
}

FitStep Trainer::step() {
  State& s = *state_;
  s.requireTraining();
  const FitSettings& c = s.settings;
  const double start = secondsNow();
  if (s.solver->updatesItself()) {
    FitStep result = s.solver->iterate();
    if (!std::isfinite(result.total))
      throw Error("the fit diverged at iteration " + std::to_string(s.iteration) +
                  " (its loss is not a number); the clip's normals are unusable");
    result.iteration = s.iteration++;
    result.pixelsPerSecond = s.prepared.report.garmentPixels / std::max(1e-9, secondsNow() - start);
    s.trace.push_back(result);
    return result;
  }
  // Learning rate: constant, or a cosine down to 5% after the proxy warm-up.
  double lr = c.learningRate;
  if (c.schedule == Schedule::Cosine && s.iteration >= c.proxWarmup) {
    const double progress =
        double(s.iteration - c.proxWarmup) / std::max(1, c.iterations - c.proxWarmup);
    lr = c.learningRate * (0.05 + 0.95 * 0.5 * (1 + std::cos(M_PI * std::min(1.0, progress))));
  }
  for (auto& group : s.optimizer->param_groups())
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);

  const bool warmup = s.iteration < c.proxWarmup;
  uvfit::StepLosses losses = s.solver->losses(warmup);
  FitStep result = losses.values;
  result.iteration = s.iteration;
  if (!std::isfinite(losses.total.item<double>()))
    throw Error("the fit diverged at step " + std::to_string(s.iteration) +
                " (its loss is not a number); the settings or the clip's normals are unusable");
  // Gradients set to none, not zero: Adam then leaves the parameters a step did not reach (the
  // field's frames outside its window) and their moments as they are.
  std::vector<torch::Tensor>& parameters = s.parameters;
  for (auto& p : parameters) p.mutable_grad().reset();
  losses.total.backward();
  if (s.changedSinceBest.size() != parameters.size())
    s.changedSinceBest.assign(parameters.size(), 1);
  for (size_t i = 0; i < parameters.size(); ++i)
    if (parameters[i].grad().defined()) s.changedSinceBest[i] = 1;
  s.optimizer->step();
  result.total = losses.total.item<double>();
  result.pixelsPerSecond = losses.pixels / std::max(1e-9, secondsNow() - start);
  ++s.iteration;
  s.trace.push_back(result);

  if (!warmup) {
    s.smoothedLoss =
        s.smoothedLoss < 0 ? result.total : 0.95 * s.smoothedLoss + 0.05 * result.total;
    if (s.iteration % 25 == 0 && s.smoothedLoss < s.bestLoss) {
      s.bestLoss = s.smoothedLoss;
      s.best.resize(parameters.size());
      for (size_t i = 0; i < parameters.size(); ++i)
        if (s.changedSinceBest[i]) s.best[i] = parameters[i].detach().clone();
      std::fill(s.changedSinceBest.begin(), s.changedSinceBest.end(), 0);
    }
  }
  return result;
}

void Trainer::run(const fs::path& checkpoint, const ProgressSink& progress,
                  const FitObserver& observer, const FitPeek& peek) {
  State& s = *state_;
  const int first = s.iteration;
  const double start = secondsNow();
  // A direct solver's iteration moves the whole map, and may take a second on a long clip: its
  // map is shown after every iteration and checkpointed every few seconds, and progress (where
  // Cancel is heard) comes at least twice a second whichever the solver.
  const bool direct = s.solver->updatesItself();
  double lastPeek = start, lastReport = start, lastCheckpoint = start;
  // A long clip's checkpoint takes seconds (all its frames' state): one that falls due waits
  // until the fit has run kCheckpointWait times as long as the last took to write, so that
  // checkpoints never take more than a tenth of the fit, whatever the clip's length.
  constexpr double kCheckpointWait = 9;
  double checkpointSeconds = 0;
  bool checkpointPending = false;
  double shown = 0;  // the fraction last reported: progress never runs back
  while (!done()) {
    const FitStep r = step();
    const double now = secondsNow();
    if (peek.readMap && now - lastPeek >= (direct ? std::min(0.1, peek.seconds) : peek.seconds)) {
      peek.readMap(*this);
      lastPeek = secondsNow();
    }
    checkpointPending |=
        direct ? now - lastCheckpoint >= 5 : s.iteration % s.settings.checkpointEvery == 0;
    if (checkpointPending && now - lastCheckpoint >= kCheckpointWait * checkpointSeconds &&
        !checkpoint.empty()) {
      const double writing = secondsNow();
      saveCheckpoint(checkpoint);
      lastCheckpoint = secondsNow();
      checkpointSeconds = lastCheckpoint - writing;
      checkpointPending = false;
    }
    if (s.iteration % 10 == 0 || done() || now - lastReport >= 0.5) {
      lastReport = now;
      if (observer) observer(r);
      double fraction = double(s.iteration) / iterationLimit();
      const uvfit::SolverWindows w = s.solver->windows();
      // The window's own losses (all of them for a clip solved at once): a later window's begin
      // with its start, which the last iteration of the one before reported.
      const size_t begun = w.count > 1
                               ? std::min(s.trace.size(), size_t(w.iterations) + (w.current > 0))
                               : s.trace.size();
      if (direct && begun >= 2) {
        // Converging geometrically: the share of the way, in decades, from the window's first
        // change of the losses to converge_below; the windows before it done.
        const size_t from = s.trace.size() - begun;
        const double change = lastChange(s.trace),
                     first = lastChange({s.trace[from], s.trace[from + 1]}),
                     target = s.settings.convergeBelow;
        if (change > 0 && first > target && target > 0) {
          const double within = std::clamp(std::log(first / change) / std::log(first / target), 0.0,
                                           done() ? 1.0 : 0.99);
          fraction = std::max(fraction, (w.current + within) / w.count);
        }
      }
      if (done()) fraction = 1;
      fraction = shown = std::max(shown, fraction);
      const double rate = (s.iteration - first) / std::max(1e-9, secondsNow() - start);  // steps/s
      char line[240];
      const std::string window = w.count > 1 ? ", window " + std::to_string(w.current + 1) +
                                                   " of " + std::to_string(w.count)
                                             : "";
      if (direct)
        std::snprintf(line, sizeof line,
                      "iteration %d (at most %d%s)%s  loss %.6g (geo %.3g prox %.3g tmp %.3g)  "
                      "%.2f s per iteration",
                      s.iteration, iterationLimit(), window.c_str(),
                      converged() ? ", converged" : "", r.total, r.geo, r.prox, r.tmp,
                      1 / std::max(1e-9, rate));
      else
        std::snprintf(
            line, sizeof line,
            "step %d/%d%s  loss %.4g (geo %.3g prox %.3g z %.2g tmp %.3g)  %.1f steps/s, %.0f px/s",
            s.iteration, s.settings.iterations, converged() ? ", on its plateau" : "", r.total,
            r.geo, r.prox, r.z, r.tmp, rate, r.pixelsPerSecond);
      try {
        reportProgress(progress, fraction, line);
      } catch (const Cancelled&) {
        if (!checkpoint.empty()) saveCheckpoint(checkpoint);
        throw;
      }
    }
  }
  if (!s.best.empty()) {
    torch::NoGradGuard guard;
    for (size_t i = 0; i < s.parameters.size(); ++i) s.parameters[i].copy_(s.best[i]);
  }
  if (!checkpoint.empty()) saveCheckpoint(checkpoint);
}

void Trainer::releaseTraining() {
  State& s = *state_;
  s.optimizer.reset();
  std::vector<torch::Tensor>().swap(s.best);
  s.changedSinceBest.clear();
  s.released = true;
  returnFreedMemory();
}

void Trainer::saveCheckpoint(const fs::path& path) const {
  const State& s = *state_;
  s.requireTraining();
  torch::serialize::OutputArchive archive;
  s.model().save(archive);
  if (s.optimizer) {
    torch::serialize::OutputArchive optimizer;
    s.optimizer->save(optimizer);
    archive.write("optimizer", optimizer);
  }
  archive.write("iteration", torch::tensor(static_cast<int64_t>(s.iteration)));
  archive.write("rng", s.generator.get_state());
  archive.write("best_loss", torch::tensor(s.bestLoss, torch::kFloat64));
  archive.write("smoothed_loss", torch::tensor(s.smoothedLoss, torch::kFloat64));
  std::vector<double> trace;
  for (const auto& r : s.trace)
    trace.insert(trace.end(),
                 {double(r.iteration), r.total, r.geo, r.prox, r.z, r.tmp, r.pixelsPerSecond});
  archive.write("trace", torch::tensor(trace, torch::kFloat64));
  for (size_t i = 0; i < s.best.size(); ++i) archive.write("best_" + std::to_string(i), s.best[i]);
  archive.write("settings", textTensor(fingerprint(s.settings)));
  writeAtomically(path, [&](const fs::path& temporary) {
    try {
      archive.save_to(temporary.string());
    } catch (const c10::Error& e) {
      throw Error(path.string() + ": cannot write the checkpoint (" + e.what_without_backtrace() +
                  ")");
    }
  });
}

void Trainer::loadCheckpoint(const fs::path& path) {
  State& s = *state_;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string() + ": no checkpoint to resume from");
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path.string(), s.device);
    torch::Tensor stamp;
    archive.read("settings", stamp);
    if (!resumableWith(tensorText(stamp), s.settings))
      throw Error(path.string() +
                  ": the checkpoint was made with other fit settings (only the number "
                  "of steps, the device and the threads may change on resuming)");
    s.model().load(archive);
    if (s.optimizer) {
      torch::serialize::InputArchive optimizer;
      archive.read("optimizer", optimizer);
      s.optimizer->load(optimizer);
    }
    torch::Tensor iteration, rng, best, smoothed, trace;
    archive.read("iteration", iteration);
    archive.read("rng", rng);
    archive.read("best_loss", best);
    archive.read("smoothed_loss", smoothed);
    archive.read("trace", trace);
    s.iteration = static_cast<int>(iteration.item<int64_t>());
    s.generator.set_state(rng);
    s.bestLoss = best.item<double>();
    s.smoothedLoss = smoothed.item<double>();
    s.trace.clear();
    const auto values = trace.contiguous();
    const double* v = values.data_ptr<double>();
    for (int64_t k = 0; k + 6 < values.numel(); k += 7)
      s.trace.push_back(
          {static_cast<int>(v[k]), v[k + 1], v[k + 2], v[k + 3], v[k + 4], v[k + 5], v[k + 6]});
    s.best.clear();
    s.changedSinceBest.clear();
    for (size_t i = 0; i < s.parameters.size(); ++i) {
      torch::Tensor p;
      if (!archive.try_read("best_" + std::to_string(i), p)) break;
      s.best.push_back(p);
    }
  } catch (const c10::Error& e) {
    throw Error(path.string() + ": not a readable Weft checkpoint (" + e.what_without_backtrace() +
                ")");
  }
}

std::vector<UvMap> Trainer::uvMaps(const Clip& clip) const {
  std::vector<UvMap> maps;
  for (int t = 0; t < clip.frameCount(); ++t) maps.push_back(uvMap(clip, t));
  return maps;
}

UvMap Trainer::uvMap(const Clip& clip, int t) const {
  const State& s = *state_;
  torch::NoGradGuard guard;
  const CropTransform& crop = s.prepared.crop;
  const double halfSize = uvfit::halfSizeOf(s.prepared);
  const Image mask = clip.mask(t);
  std::vector<float> pos;
  std::vector<int> where;
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x) {
      if (mask.at(x, y) < 0.5f) continue;
      pos.push_back(static_cast<float>(((x + 0.5) - crop.x0) * crop.scale / halfSize - 1));
      pos.push_back(static_cast<float>(((y + 0.5) - crop.y0) * crop.scale / halfSize - 1));
      where.push_back(y * mask.width + x);
    }
  UvMap map = Image::make(mask.width, mask.height, 4);
  const int64_t n = static_cast<int64_t>(where.size());
  if (n > 0) {
    const auto all = torch::from_blob(pos.data(), {n, 2}, torch::kFloat32).to(s.device);
    torch::Tensor uv = s.solver->query(t, all);
    uv = uv.to(torch::kCPU).contiguous();
    const float* g = uv.data_ptr<float>();
    for (int64_t i = 0; i < n; ++i) {
      // Normalised -> working pixels -> full-resolution pixels of arc length.
      map.pixels[4 * where[i]] =
          static_cast<float>((g[2 * i] * halfSize + s.prepared.proxyCentreX) / crop.scale);
      map.pixels[4 * where[i] + 1] =
          static_cast<float>((g[2 * i + 1] * halfSize + s.prepared.proxyCentreY) / crop.scale);
      map.pixels[4 * where[i] + 3] = 1;
    }
  }
  return map;
}

}  // namespace weft
