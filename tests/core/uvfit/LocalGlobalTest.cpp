#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "TempDir.h"
#include "clip/Clip.h"
#include "eval/Evaluator.h"
#include "synth/Developable.h"
#include "uvfit/FitJob.h"
#include "uvfit/LocalGlobalSolver.h"
#include "uvfit/LocalGlobalSystem.h"
#include "uvfit/Trainer.h"

using namespace weft;
namespace fs = std::filesystem;

namespace {

double uvError(const fs::path& result, const Clip& clip) {
  return evaluate(readUvMaps(result / "uv", clip), clip, "fit", nullptr).uvErrorFrameCm;
}

FitSettings localGlobal(int workingSize) {
  FitSettings s = FitSettings::named("local-global");
  s.workingSize = workingSize;
  return s;
}

}  // namespace

TEST(LocalGlobalTest, TheLocalStepNeverReturnsAReflection) {
  std::mt19937 random(3);
  std::normal_distribution<double> normal;
  for (int k = 0; k < 2000; ++k) {
    uvfit::Matrix2 S{normal(random), normal(random), normal(random), normal(random)};
    if (k % 2) S[1] = -S[1], S[3] = -S[3];  // half of them reflections
    const uvfit::Matrix2 R = uvfit::closestRotation(S);
    EXPECT_NEAR(R[0] * R[3] - R[1] * R[2], 1.0, 1e-12);
    EXPECT_NEAR(R[0] * R[0] + R[2] * R[2], 1.0, 1e-12);
    // No rotation does better: tr(R^T S) is the largest over a fine sweep of angles.
    const double best = R[0] * S[0] + R[2] * S[2] + R[1] * S[1] + R[3] * S[3];
    for (int a = 0; a < 360; a += 3) {
      const double c = std::cos(a * M_PI / 180), s = std::sin(a * M_PI / 180);
      EXPECT_LE(c * S[0] + s * S[2] - s * S[1] + c * S[3], best + 1e-9);
    }
  }
}

TEST(LocalGlobalTest, TheMetricRootSquaresToTheMetric) {
  for (const auto& m : {std::array<double, 3>{1, 0, 1}, {2.5, 0.7, 1.3}, {9, -2.9, 1.1}}) {
    const uvfit::Matrix2 A = uvfit::metricRoot(m[0], m[1], m[2]);
    EXPECT_NEAR(A[1], A[2], 1e-12);
    EXPECT_NEAR(A[0] * A[0] + A[1] * A[2], m[0], 1e-9);
    EXPECT_NEAR(A[0] * A[1] + A[1] * A[3], m[1], 1e-9);
    EXPECT_NEAR(A[2] * A[1] + A[3] * A[3], m[2], 1e-9);
  }
}

// The analytic surfaces' exact UV, from the flat map (the identity) to a small fraction of a
// pixel: the local/global solve reaches the minimum its losses have.
TEST(LocalGlobalTest, ASingleFrameReachesTheExactMap) {
  test::TempDir dir;
  for (const std::string preset : {"folds", "tube"}) {
    const fs::path clipPath = dir.path() / preset;
    writeDevelopableClip(preset, 1, 128, clipPath);
    const Clip clip = Clip::open(clipPath);
    runFit(clip, localGlobal(128), dir.path() / (preset + "-fit"), false, nullptr);
    const double flatError = evaluate(identityUvMaps(clip), clip, "flat", nullptr).uvErrorFrameCm;
    const double fitError = uvError(dir.path() / (preset + "-fit"), clip);
    EXPECT_GT(flatError, 1.5) << preset;  // the folds are deep enough to matter
    EXPECT_LT(fitError, 0.02 * flatError) << preset;
    EXPECT_LT(fitError, 0.1) << preset << " (pixels)";
  }
}

TEST(LocalGlobalTest, TheClipIsFactoredOnceAndTheAccelerationNeverGoesUphill) {
  test::TempDir dir;
  writeDevelopableClip("diagonal-folds", 4, 64, dir.path() / "clip");
  const Clip clip = Clip::open(dir.path() / "clip");
  const FitSettings settings = localGlobal(64);
  PreparedClip prepared =
      PreparedClip::prepare(clip, settings.preparation(), dir.path() / "cache", nullptr);
  // Built directly, to count its factorisations: one per frame and the coarse system's, none
  // per iteration.
  torch::Generator generator = at::make_generator<at::CPUGeneratorImpl>(1);
  uvfit::LocalGlobalSolver solver({settings, prepared, torch::kCPU, generator});
  EXPECT_EQ(solver.factorizations(), 5);
  double last = 1e30;
  for (int k = 0; k < 12; ++k) {
    const FitStep step = solver.iterate();
    EXPECT_LE(step.total, last * (1 + 1e-12)) << "iteration " << k;
    last = step.total;
  }
  EXPECT_EQ(solver.factorizations(), 5);
  EXPECT_GT(solver.accelerated(), 3);  // most iterations took the accelerated start
}

TEST(LocalGlobalTest, TheSameMapOnAnyNumberOfThreads) {
  test::TempDir dir;
  writeDevelopableClip("tube", 5, 64, dir.path() / "clip");
  const Clip clip = Clip::open(dir.path() / "clip");
  FitSettings one = localGlobal(64), two = localGlobal(64);
  one.threads = 1, two.threads = 2;
  one.iterations = two.iterations = 8;
  one.convergeBelow = two.convergeBelow = 0;
  const PreparedClip prepared =
      PreparedClip::prepare(clip, one.preparation(), dir.path() / "cache", nullptr);
  Trainer a(prepared, one), b(prepared, two);
  while (!a.done()) a.step();
  while (!b.done()) b.step();
  for (int t = 0; t < clip.frameCount(); ++t) {
    const UvMap ma = a.uvMap(clip, t), mb = b.uvMap(clip, t);
    ASSERT_EQ(ma.pixels.size(), mb.pixels.size());
    for (size_t i = 0; i < ma.pixels.size(); ++i) ASSERT_EQ(ma.pixels[i], mb.pixels[i]);
  }
}

// The acceleration's memory is not checkpointed: a resumed fit rebuilds it from the saved map
// and converges to the same floor.
TEST(LocalGlobalTest, AResumedFitReachesTheSameMap) {
  test::TempDir dir;
  writeDevelopableClip("diagonal-folds", 4, 64, dir.path() / "clip");
  const Clip clip = Clip::open(dir.path() / "clip");
  FitSettings settings = localGlobal(64);
  settings.convergeBelow = 1e-10;
  const PreparedClip prepared =
      PreparedClip::prepare(clip, settings.preparation(), dir.path() / "cache", nullptr);
  Trainer whole(prepared, settings);
  while (!whole.done()) whole.step();
  Trainer first(prepared, settings);
  for (int k = 0; k < 3; ++k) first.step();
  first.saveCheckpoint(dir.path() / "checkpoint.pt");
  Trainer resumed(prepared, settings);
  resumed.loadCheckpoint(dir.path() / "checkpoint.pt");
  EXPECT_EQ(resumed.iteration(), 3);
  while (!resumed.done()) resumed.step();
  EXPECT_TRUE(whole.converged());
  EXPECT_TRUE(resumed.converged());
  for (int t = 0; t < clip.frameCount(); ++t) {
    const UvMap a = whole.uvMap(clip, t), b = resumed.uvMap(clip, t);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    for (size_t i = 0; i < a.pixels.size(); ++i) ASSERT_NEAR(a.pixels[i], b.pixels[i], 1e-3);
  }
  EXPECT_NEAR(whole.trace().back().total, resumed.trace().back().total,
              1e-8 * whole.trace().back().total);
}

TEST(LocalGlobalTest, ItStopsWhenConverged) {
  test::TempDir dir;
  writeDevelopableClip("folds", 1, 64, dir.path() / "clip");
  const Clip clip = Clip::open(dir.path() / "clip");
  const FitSettings settings = localGlobal(64);
  Trainer trainer(
      PreparedClip::prepare(clip, settings.preparation(), dir.path() / "cache", nullptr), settings);
  trainer.run({}, nullptr);
  const auto& trace = trainer.trace();
  ASSERT_GE(trace.size(), 2u);
  EXPECT_LT(static_cast<int>(trace.size()), settings.stepsFor(1));
  const double before = trace[trace.size() - 2].total, after = trace.back().total;
  EXPECT_LE(std::abs(before - after), settings.convergeBelow * after);
}

TEST(LocalGlobalTest, WindowsOverlapAndFitTheBudget) {
  using uvfit::FrameWindow;
  const auto windows = [](const std::vector<size_t>& pixels, int frames, double budget) {
    std::vector<std::array<int, 3>> out;
    for (const FrameWindow& w : uvfit::planWindows(pixels, frames, budget))
      out.push_back({w.first, w.count, w.held});
    return out;
  };
  const std::vector<size_t> ten(10, 1000);
  const double perFrame = uvfit::localGlobalBytes(1000);
  // The whole clip where it fits; else as many frames as do, each window after the first held
  // to a frame of the one before and solving its last quarter again.
  EXPECT_EQ(windows(ten, 0, 10 * perFrame), (std::vector<std::array<int, 3>>{{0, 10, 0}}));
  EXPECT_EQ(windows(ten, 0, 6 * perFrame), (std::vector<std::array<int, 3>>{{0, 6, 0}, {4, 6, 1}}));
  EXPECT_EQ(windows(ten, 4, 1e300),
            (std::vector<std::array<int, 3>>{{0, 4, 0}, {3, 4, 1}, {6, 4, 1}}));
  // Every frame lies in a window, and a window never has less than two frames but the last.
  for (double budget : {0.5, 2.0, 3.0, 7.5})
    for (const FrameWindow& w : uvfit::planWindows(ten, 0, budget * perFrame)) {
      EXPECT_GE(w.count, 1);
      EXPECT_LE(w.first + w.count, 10);
    }
  EXPECT_EQ(uvfit::planWindows(ten, 0, 0.5 * perFrame).back().first +
                uvfit::planWindows(ten, 0, 0.5 * perFrame).back().count,
            10);
}

// A clip solved in windows of frames: near the whole solve's map, with no seam where the windows
// meet, the windows' factors made one window at a time.
TEST(LocalGlobalTest, AClipSolvedInWindowsHasNoSeam) {
  test::TempDir dir;
  writeDevelopableClip("diagonal-folds", 12, 64, dir.path() / "clip");
  const Clip clip = Clip::open(dir.path() / "clip");
  FitSettings whole = localGlobal(64), windowed = localGlobal(64);
  windowed.windowFrames = 6;  // frames 0-5, 4-9 (4 held, 5 solved again), 8-11
  runFit(clip, whole, dir.path() / "whole", false, nullptr);
  runFit(clip, windowed, dir.path() / "windowed", false, nullptr);
  const EvalReport a = evaluate(readUvMaps(dir.path() / "whole" / "uv", clip), clip, "whole",
                                nullptr),
                   b = evaluate(readUvMaps(dir.path() / "windowed" / "uv", clip), clip, "windowed",
                                nullptr);
  const double flat = evaluate(identityUvMaps(clip), clip, "flat", nullptr).uvErrorCm;
  EXPECT_LT(b.uvErrorCm, 0.05 * flat);
  EXPECT_LT(b.uvErrorCm, 1.5 * a.uvErrorCm + 0.05);
  // Where the windows meet the map follows the cloth as well as elsewhere.
  double worst = 0;
  for (size_t t = 0; t + 1 < b.perFrame.size(); ++t)
    worst = std::max(worst, b.perFrame[t].temporalPx / std::max(1e-9, a.perFrame[t].temporalPx));
  EXPECT_LT(b.temporalPx, 1.3 * a.temporalPx + 0.02);
  EXPECT_LT(worst, 2.0);

  PreparedClip prepared =
      PreparedClip::prepare(clip, windowed.preparation(), dir.path() / "cache", nullptr);
  torch::Generator generator = at::make_generator<at::CPUGeneratorImpl>(1);
  uvfit::LocalGlobalSolver solver({windowed, prepared, torch::kCPU, generator});
  EXPECT_EQ(solver.windows().count, 3);
  EXPECT_EQ(solver.factorizations(), 7);  // the first window's 6 frames and its coarse system
  EXPECT_TRUE(solver.keepsSolverLayers());
}

// A checkpoint taken in the second window resumes there and ends where the fit run through ends.
TEST(LocalGlobalTest, AWindowedFitResumesInItsWindow) {
  test::TempDir dir;
  writeDevelopableClip("tube", 8, 48, dir.path() / "clip");
  const Clip clip = Clip::open(dir.path() / "clip");
  FitSettings settings = localGlobal(48);
  settings.windowFrames = 5;  // frames 0-4, then 4-7 (4 held)
  settings.convergeBelow = 1e-9;
  const PreparedClip prepared =
      PreparedClip::prepare(clip, settings.preparation(), dir.path() / "cache", nullptr);
  Trainer whole(prepared, settings);
  while (!whole.done()) whole.step();
  EXPECT_TRUE(whole.converged());
  // A few iterations before the end: in the second window, which takes more than that.
  Trainer first(prepared, settings);
  while (first.iteration() < whole.iteration() - 3) first.step();
  ASSERT_FALSE(first.done());
  first.saveCheckpoint(dir.path() / "checkpoint.pt");
  Trainer resumed(prepared, settings);
  resumed.loadCheckpoint(dir.path() / "checkpoint.pt");
  while (!resumed.done()) resumed.step();
  EXPECT_TRUE(resumed.converged());
  for (int t = 0; t < clip.frameCount(); ++t) {
    const UvMap a = whole.uvMap(clip, t), b = resumed.uvMap(clip, t);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    for (size_t i = 0; i < a.pixels.size(); ++i) ASSERT_NEAR(a.pixels[i], b.pixels[i], 1e-3);
  }
}

// A later window's proxy is placed where the held frame has the cloth: the turn and shift that
// take the next frame's proxy onto the held frame's map along the flow.
TEST(LocalGlobalTest, ALaterWindowsProxyStartsWhereTheHeldFrameIs) {
  const int w = 16;
  PreparedFrame held, next;
  held.mask = Image::make(w, w, 1, 1.0f), next.mask = held.mask;
  held.flow = Image::make(w, w, 2), held.flowValid = Image::make(w, w, 1, 1.0f);
  next.proxy = Image::make(w, w, 2);
  for (int y = 0; y < w; ++y)
    for (int x = 0; x < w; ++x) {
      held.flow.at(x, y, 0) = 1;  // the cloth moves a pixel to the right
      next.proxy.at(x, y, 0) = float(x), next.proxy.at(x, y, 1) = float(y);
    }
  // The held map: the next frame's proxy where the flow lands, turned by 0.3 and shifted.
  const double turn = 0.3, c = std::cos(turn), s = std::sin(turn);
  uvfit::UvValues values(w * w, 2);
  for (int y = 0; y < w; ++y)
    for (int x = 0; x < w; ++x) {
      values(y * w + x, 0) = c * (x + 1) - s * y + 5;
      values(y * w + x, 1) = s * (x + 1) + c * y - 2;
    }
  const uvfit::Placement p = uvfit::placeOnHeld(held, values, next, 1);
  EXPECT_NEAR(p.turn, turn, 1e-9);
  EXPECT_NEAR(p.shiftU, 5, 1e-9);
  EXPECT_NEAR(p.shiftV, -2, 1e-9);
  uvfit::UvValues proxy = uvfit::proxyValues(next, uvfit::garmentPixels(next), 1);
  p.apply(proxy);
  EXPECT_NEAR(proxy(0, 0), c * 0 - s * 0 + 5, 1e-9);
  EXPECT_NEAR(proxy(w + 2, 1), s * 2 + c * 1 - 2, 1e-9);
}
