#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <torch/script.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "ExpectError.h"
#include "FoldClip.h"
#include "SynthClip.h"
#include "TempDir.h"
#include "clip/Clip.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "common/JsonFields.h"
#include "common/Process.h"
#include "eval/Evaluator.h"
#include "io/FlowIO.h"
#include "io/ImageIO.h"
#include "uvfit/FitJob.h"
#include "uvfit/Trainer.h"
#include "uvfit/UvNetwork.h"

using namespace weft;
namespace fs = std::filesystem;

namespace {

// A short clip and small, quick settings shared by the tests of this file.
class TrainerTest : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    test::makeSynthClip(dir_->path() / "clip", "skirt", 2, 96, 11);
  }
  static void TearDownTestSuite() { delete dir_; }

  static FitSettings quick() {
    FitSettings s = FitSettings::named("preview");
    s.workingSize = 64;
    s.batch = 256;
    s.iterations = 60;
    s.proxWarmup = 10;
    s.checkpointEvery = 10;
    return s;
  }
  static Clip clip() { return Clip::open(dir_->path() / "clip"); }
  static PreparedClip prepared(const FitSettings& s) {
    return PreparedClip::prepare(clip(), s.preparation(), dir_->path() / "cache", nullptr);
  }
  static test::TempDir* dir_;
};

test::TempDir* TrainerTest::dir_ = nullptr;

void expectSameTrace(const std::vector<FitStep>& a, const std::vector<FitStep>& b, int from) {
  ASSERT_GE(a.size(), b.size());
  for (size_t i = static_cast<size_t>(from); i < b.size(); ++i) {
    EXPECT_EQ(a[i].iteration, b[i].iteration);
    EXPECT_DOUBLE_EQ(a[i].total, b[i].total) << "step " << i;
  }
}

}  // namespace

TEST_F(TrainerTest, PreparationReportsWhatItFound) {
  const PreparedClip p = prepared(quick());
  EXPECT_EQ(p.frames.size(), 2u);
  EXPECT_EQ(p.crop.size, 64);
  EXPECT_GT(p.report.garmentPixels, 1000u);
  EXPECT_EQ(p.report.proxySource, "densepose");
  EXPECT_TRUE(p.report.flowSource == "DIS" || p.report.flowSource == "cache");
  EXPECT_FALSE(p.frames[0].flow.empty());
  EXPECT_TRUE(p.frames[1].flow.empty());
  EXPECT_GT(p.report.proxyScale, 0.2);
}

TEST_F(TrainerTest, LossesFallAndTheSeedMakesItRepeatable) {
  FitSettings s = quick();
  Trainer a(prepared(s), s), b(prepared(s), s);
  for (int k = 0; k < 40; ++k) {
    a.step();
    b.step();
  }
  expectSameTrace(a.trace(), b.trace(), 0);
  // The default form starts at the proxy (L_prox = 0); training trades a little of it for L_geo.
  auto meanGeo = [&](size_t from, size_t to) {
    double sum = 0;
    for (size_t i = from; i < to; ++i) sum += a.trace()[i].geo;
    return sum / (to - from);
  };
  const size_t first = static_cast<size_t>(s.proxWarmup);
  EXPECT_LT(meanGeo(a.trace().size() - 5, a.trace().size()), 0.8 * meanGeo(first, first + 5));
}

// runFit lets the training state go before it writes a long clip's maps.
TEST_F(TrainerTest, AReleasedTrainerGivesTheSameMapsAndTrainsNoFurther) {
  FitSettings s = quick();
  Trainer a(prepared(s), s), b(prepared(s), s);
  for (int k = 0; k < 20; ++k) a.step(), b.step();
  a.releaseTraining();
  const Clip clip = Clip::open(dir_->path() / "clip");
  EXPECT_EQ(a.uvMap(clip, 1).pixels, b.uvMap(clip, 1).pixels);
  test::expectError([&] { a.step(); }, "let its training state go");
  test::expectError([&] { a.saveCheckpoint(dir_->path() / "late.pt"); }, "training state");
  EXPECT_FALSE(fs::exists(dir_->path() / "late.pt"));
}

// The best state is kept by copying only what changed since the last best (a field step reaches
// a window of the frames): what run restores must still be the whole state of one step, every
// frame as it was at that step.
TEST_F(TrainerTest, TheRestoredBestIsTheWholeStateOfOneStep) {
  test::TempDir dir;
  test::makeSynthClip(dir / "clip", "skirt", 4, 96, 11);
  const Clip c = Clip::open(dir / "clip");
  FitSettings s = quick();
  s.fieldFrames = 2;   // each step moves two of the four frames
  s.iterations = 160;  // not a multiple of 25: the last state is never the best one kept
  Trainer trainer(PreparedClip::prepare(c, s.preparation(), dir / "cache", nullptr), s);
  std::vector<std::vector<std::vector<float>>> seen;  // per step, each frame's map
  FitPeek everyStep;
  everyStep.seconds = 0;
  everyStep.readMap = [&](const Trainer& t) {
    seen.emplace_back();
    for (int f = 0; f < c.frameCount(); ++f) seen.back().push_back(t.uvMap(c, f).pixels);
  };
  trainer.run({}, nullptr, {}, everyStep);
  ASSERT_EQ(seen.size(), 160u);
  std::vector<std::vector<float>> restored;
  for (int f = 0; f < c.frameCount(); ++f) restored.push_back(trainer.uvMap(c, f).pixels);
  EXPECT_NE(restored, seen.back()) << "the best state was not restored";
  int match = -1;
  for (size_t k = 0; k < seen.size(); ++k)
    if (seen[k] == restored) match = static_cast<int>(k) + 1;  // seen[k] is after step k + 1
  ASSERT_GT(match, 0) << "the restored maps are no one step's";
  // And that step is the best one kept: the lowest running mean of the loss (0.95 of the last,
  // 0.05 of the step's) after the warm-up, looked at every 25 steps.
  double smoothed = -1, lowest = 1e30;
  int best = 0;
  for (const FitStep& r : trainer.trace()) {
    if (r.iteration < s.proxWarmup) continue;
    smoothed = smoothed < 0 ? r.total : 0.95 * smoothed + 0.05 * r.total;
    if ((r.iteration + 1) % 25 == 0 && smoothed < lowest) lowest = smoothed, best = r.iteration + 1;
  }
  EXPECT_GT(best, 25) << "the test needs a best found after the first";
  EXPECT_EQ(match, best);
}

TEST(LossFall, IsTheFallOfTheWindowedMeanOverTheSpan) {
  std::vector<double> falling(100);
  for (int i = 0; i < 100; ++i) falling[i] = 100 - i;
  // Windows of 2 steps: the mean of steps 78-79 (21.5) against that of 98-99 (1.5).
  EXPECT_DOUBLE_EQ(lossFall(falling, 0.2, 0.02), (21.5 - 1.5) / 1.5);
  // Of 10: steps 70-79 (25.5) against 90-99 (5.5).
  EXPECT_DOUBLE_EQ(lossFall(falling, 0.2, 0.1), (25.5 - 5.5) / 5.5);
  std::vector<double> rising(falling.rbegin(), falling.rend());
  EXPECT_LT(lossFall(rising, 0.2, 0.1), 0);
  EXPECT_DOUBLE_EQ(lossFall(std::vector<double>(300, 4.0), 0.2, 0.1), 0);
  EXPECT_TRUE(std::isnan(lossFall({1.0}, 0.2, 0.1)));
}

TEST_F(TrainerTest, AGradientFitStopsOnItsPlateau) {
  FitSettings s = quick();
  s.iterations = 8000;
  s.schedule = Schedule::Constant;
  s.plateauBelow = 0.05;
  Trainer t(prepared(s), s);
  t.run({}, nullptr);
  EXPECT_TRUE(t.converged());
  EXPECT_GE(t.iteration(), Trainer::kPlateauFirstStep);
  EXPECT_LT(t.iteration(), s.iterations) << "the loss never settled to 5% over 20% of the steps";
  std::vector<double> totals;
  for (const FitStep& step : t.trace()) totals.push_back(step.total);
  EXPECT_LT(std::abs(lossFall(totals, 0.2, 0.1)), 0.05);

  // Without plateau_below every step runs.
  s.plateauBelow = 0;
  s.iterations = Trainer::kPlateauFirstStep + 50;
  Trainer all(prepared(s), s);
  all.run({}, nullptr);
  EXPECT_FALSE(all.converged());
  EXPECT_EQ(all.iteration(), s.iterations);
}

// A checkpoint written before a setting existed lacks its key: it still resumes a fit that has
// that setting at its default, and only then.
TEST(Checkpoint, AStampWithoutALaterSettingResumesAtItsDefault) {
  const FitSettings paper = FitSettings::named("paper");
  nlohmann::json older = paper;
  older.erase("encoder");
  older.erase("plateau_below");
  EXPECT_TRUE(resumableWith(older.dump(), paper));
  FitSettings longer = paper;
  longer.iterations *= 2;
  longer.device = "cuda";
  EXPECT_TRUE(resumableWith(older.dump(), longer));
  FitSettings resnet = paper;
  resnet.encoder = Encoder::ResNet18;
  EXPECT_FALSE(resumableWith(older.dump(), resnet));
  FitSettings wider = paper;
  wider.width = 512;
  EXPECT_FALSE(resumableWith(older.dump(), wider));
  EXPECT_FALSE(resumableWith("not json", paper));
  nlohmann::json newer = paper;
  newer["a_setting_from_a_newer_weft"] = 1;
  EXPECT_FALSE(resumableWith(newer.dump(), paper));
}

TEST_F(TrainerTest, TheDeviceComesFromTheSettings) {
  FitSettings s = quick();
  s.device = "cuda:7";
  EXPECT_THROW(Trainer(prepared(s), s), Error);
  s.device = "cpu";
  EXPECT_NO_THROW(Trainer(prepared(s), s));
}

TEST_F(TrainerTest, CheckpointsResumeTheSameRun) {
  for (SolverKind solver : {SolverKind::Field, SolverKind::Network}) {
    SCOPED_TRACE(nameOf(solver));
    test::TempDir out;
    FitSettings s = quick();
    s.solver = solver;
    Trainer full(prepared(s), s);
    for (int k = 0; k < 30; ++k) full.step();
    full.saveCheckpoint(out / "c.pt");
    for (int k = 0; k < 30; ++k) full.step();
    Trainer resumed(prepared(s), s);
    resumed.loadCheckpoint(out / "c.pt");
    EXPECT_EQ(resumed.iteration(), 30);
    while (resumed.iteration() < 60) resumed.step();
    expectSameTrace(full.trace(), resumed.trace(), 30);

    FitSettings longer = s;  // training for longer is what --resume --iters is for
    longer.iterations = 200;
    Trainer extended(prepared(longer), longer);
    EXPECT_NO_THROW(extended.loadCheckpoint(out / "c.pt"));
    FitSettings other = s;
    other.learningRate = 2e-3;
    Trainer mismatched(prepared(other), other);
    EXPECT_THROW(mismatched.loadCheckpoint(out / "c.pt"), Error);
    writeTextAtomically(out / "junk.pt", "not a checkpoint");
    EXPECT_THROW(resumed.loadCheckpoint(out / "junk.pt"), Error);
  }
}

// Automatic steps: the field solver's grow with the clip (each step sees a window of it).
TEST(FitSettingsTest, AutomaticStepsFollowTheClipsLength) {
  const FitSettings field = FitSettings::named("default");
  EXPECT_EQ(field.iterations, 0);
  EXPECT_EQ(field.stepsFor(1), 300);
  EXPECT_EQ(field.stepsFor(82), 2050);
  EXPECT_EQ(FitSettings::named("network").stepsFor(82), 1500);
  EXPECT_EQ(FitSettings::named("paper").stepsFor(82), 3000);
  FitSettings fixed = field;
  fixed.iterations = 77;
  EXPECT_EQ(fixed.stepsFor(82), 77);
}

// The paper's settings as docs/method.md reads them, on the network solver; their losses fall too.
TEST_F(TrainerTest, ThePaperPresetIsThePapersNetwork) {
  const FitSettings paper = FitSettings::named("paper");
  EXPECT_EQ(paper.solver, SolverKind::Network);
  EXPECT_EQ(paper.layers, 12);
  EXPECT_EQ(paper.width, 256);
  EXPECT_EQ(paper.activation, Activation::Relu);
  EXPECT_FALSE(paper.proxyResidual);
  EXPECT_EQ(paper.jacobian, JacobianMethod::Autograd);
  EXPECT_DOUBLE_EQ(paper.learningRate, 1e-4);
  EXPECT_DOUBLE_EQ(paper.weightProx, 0.2);
  EXPECT_DOUBLE_EQ(paper.weightZ, 0.01);
  EXPECT_DOUBLE_EQ(paper.weightTmp, 0.3);
  EXPECT_EQ(paper.batch, 2048);
  FitSettings s = paper;
  s.workingSize = 64, s.batch = 256, s.layers = 4, s.width = 32, s.iterations = 40,
  s.learningRate = 1e-3;
  Trainer trainer(prepared(s), s);
  for (int k = 0; k < 40; ++k) trainer.step();
  const auto& t = trainer.trace();
  EXPECT_LT(t[35].total + t[36].total + t[37].total + t[38].total + t[39].total,
            0.8 * (t[0].total + t[1].total + t[2].total + t[3].total + t[4].total));
}

// A fit in a child process (weft-cli fit), killed with SIGKILL after it wrote a checkpoint, then
// resumed here: the resumed losses are those of an uninterrupted run from that checkpoint on.
TEST_F(TrainerTest, AKilledFitResumesFromItsLastCheckpoint) {
  test::TempDir out;
  FitSettings s = quick();
  s.iterations = 400;  // long enough to be killed in the middle
  writeTextAtomically(out / "settings.json", nlohmann::json(s).dump());
  const fs::path result = out / "result";
  const pid_t child = fork();
  if (child == 0) {
    const std::string clipPath = (dir_->path() / "clip").string(), resultPath = result.string(),
                      settingsPath = (out / "settings.json").string();
    execl(WEFT_CLI_PATH, WEFT_CLI_PATH, "fit", clipPath.c_str(), "--out", resultPath.c_str(),
          "--settings", settingsPath.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(result / "checkpoint.pt") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the fit ended before it could be killed";
  ASSERT_TRUE(fs::exists(result / "checkpoint.pt"));

  const PreparedClip p = PreparedClip::prepare(clip(), s.preparation(), result / "cache", nullptr);
  Trainer resumed(p, s);
  resumed.loadCheckpoint(result / "checkpoint.pt");
  const int from = resumed.iteration();
  ASSERT_GT(from, 0);
  ASSERT_LT(from, s.iterations);
  Trainer uninterrupted(p, s);
  while (uninterrupted.iteration() < from + 20) uninterrupted.step();
  while (resumed.iteration() < from + 20) resumed.step();
  expectSameTrace(uninterrupted.trace(), resumed.trace(), from);
}

TEST_F(TrainerTest, TheFitWritesFullResolutionMapsAndReports) {
  test::TempDir out;
  FitSettings s = quick();
  runFit(clip(), s, out.path(), false, nullptr);
  const Clip c = clip();
  const auto maps = readUvMaps(out / "uv", c);
  EXPECT_EQ(maps[0].width, 96);
  // L_geo, L_tmp, fold lines, facing away
  EXPECT_EQ(readImage(out / "quality/000000.exr").channels, 4);
  EXPECT_TRUE(fs::exists(out / "checkpoint.pt"));
  EXPECT_EQ(nlohmann::json::parse(readTextFile(out / "settings.json")).get<FitSettings>(), s);
  // The losses as the GUI's chart reads them back: every step, in order.
  const std::vector<FitStep> losses = readLossTrace(out.path());
  ASSERT_EQ(losses.size(), 60u);
  EXPECT_EQ(losses.front().iteration, 0);
  EXPECT_EQ(losses.back().iteration, 59);
  EXPECT_GT(losses.back().total, 0);
  const auto report = nlohmann::json::parse(readTextFile(out / "report.json"));
  EXPECT_EQ(report.at("iterations").get<int>(), 60);
  // The phases account for the wall time (the report's own writing aside).
  double phases = 0;
  for (const char* phase : {"prepare", "solver_setup", "train", "maps"}) {
    const double seconds = report.at("phase_seconds").at(phase).get<double>();
    EXPECT_GE(seconds, 0) << phase;
    phases += seconds;
  }
  EXPECT_NEAR(phases, report.at("seconds").get<double>(), 0.05);
  EXPECT_TRUE(std::isfinite(evaluate(maps, c, "fit", nullptr).uvErrorCm));
  // A second fit into the same folder, stopped on the way, leaves the first one's settings.
  FitSettings other = s;
  other.iterations = 999;
  EXPECT_THROW(
      runFit(c, other, out.path(), false, [](double, const std::string&) { return false; }),
      Cancelled);
  EXPECT_EQ(nlohmann::json::parse(readTextFile(out / "settings.json")).get<FitSettings>(), s);
}

TEST(LossTrace, RoundTripsADivergedStepAndNamesADamagedLine) {
  test::TempDir out;
  EXPECT_TRUE(readLossTrace(out.path()).empty());  // no fit yet
  FitStep diverged;
  diverged.iteration = 7, diverged.total = std::nan(""), diverged.geo = 0.25;
  diverged.tmp = std::numeric_limits<double>::infinity();
  writeLossTrace(out.path(), {FitStep{}, diverged});
  const std::vector<FitStep> read = readLossTrace(out.path());
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[1].iteration, 7);
  EXPECT_TRUE(std::isnan(read[1].total));
  EXPECT_TRUE(std::isinf(read[1].tmp));
  EXPECT_EQ(read[1].geo, 0.25);
  writeTextAtomically(out / "losses.csv", readTextFile(out / "losses.csv") + "8,0.1,0.2\n");
  test::expectError([&] { readLossTrace(out.path()); }, "losses.csv: line 4 is not");
  writeTextAtomically(out / "losses.csv", "step,loss\n1,2\n");
  test::expectError([&] { readLossTrace(out.path()); }, "not a losses file");
}

TEST_F(TrainerTest, BadInputsFailBeforeTraining) {
  test::TempDir bad;
  fs::copy(dir_->path() / "clip", bad.path(), fs::copy_options::recursive);
  fs::remove_all(bad / "normals");
  EXPECT_THROW(
      PreparedClip::prepare(Clip::open(bad.path()), quick().preparation(), bad / "cache", nullptr),
      Error);
  fs::copy(dir_->path() / "clip/normals", bad / "normals", fs::copy_options::recursive);
  for (const auto& entry : fs::directory_iterator(bad / "masks")) {
    Image empty = readImage(entry.path());
    std::fill(empty.pixels.begin(), empty.pixels.end(), 0.0f);
    writeImage(entry.path(), empty);
  }
  test::expectError(
      [&] {
        PreparedClip::prepare(Clip::open(bad.path()), quick().preparation(), bad / "cache",
                              nullptr);
      },
      "no garment pixels");
}

TEST_F(TrainerTest, EdgeOnNormalsAreRefused) {
  test::TempDir bad;
  fs::copy(dir_->path() / "clip", bad.path(), fs::copy_options::recursive);
  for (const auto& entry : fs::directory_iterator(bad / "normals")) {
    Image n = readImage(entry.path());
    for (size_t p = 0; p < n.pixels.size(); p += 3)
      n.pixels[p] = 1, n.pixels[p + 1] = 0, n.pixels[p + 2] = 0;
    writeImage(entry.path(), n);
  }
  test::expectError(
      [&] {
        PreparedClip::prepare(Clip::open(bad.path()), quick().preparation(), bad / "cache",
                              nullptr);
      },
      "edge-on");
}

TEST_F(TrainerTest, SettingsTheTrainerCannotUseAreRefused) {
  FitSettings s = quick();
  nlohmann::json j = s;
  j["activation"] = "tanh";
  test::expectError([&] { j.get<FitSettings>(); },
                    "activation 'tanh' is unknown (use silu or relu)");
  j = s;
  j["geo_terms"] = "both";
  test::expectError([&] { j.get<FitSettings>(); }, "geo terms 'both' is unknown");
  j = s;
  j["solver"] = 3;
  test::expectError([&] { j.get<FitSettings>(); },
                    "solver must be a name (field, network or local-global)");
  s = quick();
  s.batch = 0;
  test::expectError([&] { s.validate(); }, "batch");
  // A field window past 32-bit indices: 2 x 4096 x 512^2 = 2^31 map values.
  s = FitSettings::named("default");
  s.fieldFrames = 4096, s.workingSize = 512;
  test::expectError([&] { s.validate(); }, "field_frames and working_size");
  s.fieldFrames = 4095;
  EXPECT_NO_THROW(s.validate());
  s.foldHiddenPx = 1e300;  // not a length of cloth: refused by name, not blamed on the normals
  test::expectError([&] { s.validate(); }, "fold_hidden_px must be from 0 to 4 x working_size");
  s.foldHiddenPx = -1;
  test::expectError([&] { s.validate(); }, "fold_hidden_px");
  s.foldHiddenPx = 40;
  EXPECT_NO_THROW(s.validate());
  s.windowFrames = 1;  // a window after the first would hold its only frame
  test::expectError([&] { s.validate(); }, "window_frames must be 0 (automatic) or at least 2");
  s.windowFrames = 2;
  EXPECT_NO_THROW(s.validate());
  EXPECT_NO_THROW(FitSettings::named("paper").validate());
  EXPECT_NO_THROW(FitSettings::named("default").validate());
}

// paper-warm is the paper's settings and differs only in how it starts and when it stops.
TEST_F(TrainerTest, ThePaperWarmPresetIsThePaperStartedAtTheProxy) {
  const FitSettings warm = FitSettings::named("paper-warm");
  EXPECT_EQ(warm.proxWarmup, 300);
  EXPECT_GT(warm.plateauBelow, 0);
  EXPECT_GT(warm.iterations, FitSettings::named("paper").iterations);
  FitSettings paper = FitSettings::named("paper");
  paper.preset = warm.preset;
  paper.proxWarmup = warm.proxWarmup;
  paper.iterations = warm.iterations;
  paper.plateauBelow = warm.plateauBelow;
  EXPECT_EQ(nlohmann::json(warm), nlohmann::json(paper));
  EXPECT_NO_THROW(warm.validate());
}

TEST_F(TrainerTest, AUsersTorchScriptBackboneGivesTheFeatures) {
  // A tiny backbone made here: a fixed 1x1 convolution to 4 channels at half resolution.
  test::TempDir dir;
  torch::jit::Module backbone("Backbone");
  backbone.register_parameter("w", torch::randn({4, uvfit::kEncoderInputs, 1, 1}), false);
  backbone.define(R"(
    def forward(self, x):
        return torch.avg_pool2d(torch.conv2d(x, self.w), 2)
  )");
  backbone.save((dir / "backbone.pt").string());
  FitSettings s = quick();
  s.solver = SolverKind::Network;  // the backbone feeds the network's features
  s.backbone = (dir / "backbone.pt").string();
  Trainer trainer(prepared(s), s);
  for (int k = 0; k < 15; ++k) trainer.step();
  EXPECT_TRUE(std::isfinite(trainer.trace().back().total));
  EXPECT_EQ(trainer.uvMaps(clip()).size(), 2u);

  std::ofstream(dir / "broken.pt") << "not a model";
  s.backbone = (dir / "broken.pt").string();
  test::expectError([&] { Trainer(prepared(s), s); }, "broken.pt");
}

TEST_F(TrainerTest, TheFlowCacheIsNotReusedForReplacedFrames) {
  test::TempDir copy;
  fs::copy(dir_->path() / "clip", copy.path(), fs::copy_options::recursive);
  const FitSettings s = quick();
  EXPECT_EQ(PreparedClip::prepare(Clip::open(copy.path()), s.preparation(), copy / "cache", nullptr)
                .report.flowSource,
            "DIS");
  EXPECT_EQ(PreparedClip::prepare(Clip::open(copy.path()), s.preparation(), copy / "cache", nullptr)
                .report.flowSource,
            "cache");
  // The same framing, other pictures: frame 1 replaced by a darker copy of itself.
  const fs::path frame = Clip::open(copy.path()).framePath(1);
  Image darker = readImage(frame);
  for (float& v : darker.pixels) v *= 0.5f;
  fs::remove(frame);
  writeImage(frame, darker);
  EXPECT_EQ(PreparedClip::prepare(Clip::open(copy.path()), s.preparation(), copy / "cache", nullptr)
                .report.flowSource,
            "DIS");
}

// Without DensePose the starting map is frame 0's positions carried along the flow; the flow's
// errors must not add up into a crumpled map over the clip.
TEST(PreparedClipTest, TheCarriedProxyStaysSmoothUnderNoisyFlow) {
  test::TempDir dir;
  test::FoldClipOptions o;
  o.frames = 16;
  o.width = 96;
  o.height = 72;
  test::writeFoldClip(dir / "clip", o);
  fs::remove_all(dir / "clip/densepose");
  // Noise of 0.7 px on every flow vector, independent per pixel and frame.
  std::mt19937 random(3);
  std::normal_distribution<float> noise(0.0f, 0.7f);
  for (const char* folder : {"flow/fwd", "flow/bwd"})
    for (const auto& entry : fs::directory_iterator(dir / "clip" / folder)) {
      Image flow = readFlow(entry.path());
      for (float& v : flow.pixels) v += noise(random);
      writeFlow(entry.path(), flow);
    }
  FitSettings s = FitSettings::named("preview");
  s.workingSize = 96;
  const PreparedClip p =
      PreparedClip::prepare(Clip::open(dir / "clip"), s.preparation(), dir / "cache", nullptr);
  ASSERT_EQ(p.report.proxySource, "identity + flow");
  // The carried map's Jacobian on the last frame, against the scaled identity it started as.
  const PreparedFrame& last = p.frames.back();
  double deviation = 0;
  int n = 0;
  for (int y = 1; y + 1 < p.crop.size; ++y)
    for (int x = 1; x + 1 < p.crop.size; ++x) {
      if (last.mask.at(x, y) < 0.5f || last.mask.at(x + 1, y) < 0.5f ||
          last.mask.at(x - 1, y) < 0.5f || last.mask.at(x, y + 1) < 0.5f ||
          last.mask.at(x, y - 1) < 0.5f)
        continue;
      const double s0 = p.report.proxyScale;
      const double J[4] = {(last.proxy.at(x + 1, y, 0) - last.proxy.at(x - 1, y, 0)) / 2 - s0,
                           (last.proxy.at(x, y + 1, 0) - last.proxy.at(x, y - 1, 0)) / 2,
                           (last.proxy.at(x + 1, y, 1) - last.proxy.at(x - 1, y, 1)) / 2,
                           (last.proxy.at(x, y + 1, 1) - last.proxy.at(x, y - 1, 1)) / 2 - s0};
      deviation += (J[0] * J[0] + J[1] * J[1] + J[2] * J[2] + J[3] * J[3]) / (s0 * s0);
      ++n;
    }
  ASSERT_GT(n, 500);
  EXPECT_LT(deviation / n, 0.02) << "mean relative |J - s I|^2 over " << n << " px";
}

namespace {

// Three frames of a still square with flow that says so, whose proxies disagree by a rigid motion
// each: frame t's proxy is the identity turned by angle[t] and shifted by shift[t].
PreparedClip stillSquare(const double angle[3], const double shift[3]) {
  PreparedClip p;
  p.crop.size = 40;
  for (int t = 0; t < 3; ++t) {
    PreparedFrame f;
    f.mask = Image::make(40, 40, 1);
    f.proxy = Image::make(40, 40, 2);
    for (int y = 8; y < 32; ++y)
      for (int x = 8; x < 32; ++x) {
        const double u = x - 20, v = y - 20, c = std::cos(angle[t]), s = std::sin(angle[t]);
        f.mask.at(x, y) = 1;
        f.proxy.at(x, y, 0) = static_cast<float>(20 + c * u - s * v + shift[t]);
        f.proxy.at(x, y, 1) = static_cast<float>(20 + s * u + c * v);
      }
    if (t < 2) {
      f.flow = Image::make(40, 40, 2);
      f.flowValid = f.mask;
    }
    p.frames.push_back(std::move(f));
  }
  return p;
}

// The largest distance between the frames' proxies at the same pixel.
double largestDisagreement(const PreparedClip& p) {
  double worst = 0;
  for (int i = 0; i < 40 * 40; ++i) {
    if (p.frames[0].mask.pixels[i] < 0.5f) continue;
    for (int t = 1; t < 3; ++t)
      worst = std::max(
          worst, double(std::hypot(
                     p.frames[t].proxy.pixels[2 * i] - p.frames[0].proxy.pixels[2 * i],
                     p.frames[t].proxy.pixels[2 * i + 1] - p.frames[0].proxy.pixels[2 * i + 1])));
  }
  return worst;
}

}  // namespace

// Nothing moves, so the flow says every frame shows the same cloth: the proxies, which slid with
// the "body", must come to agree, and where they meet is their average, not one frame's.
TEST(PreparedClipTest, TheProxyFollowsTheFlowNotTheBody) {
  const double none[3] = {0, 0, 0}, shift[3] = {-4, 0, 6}, angle[3] = {0.06, 0, -0.04};
  PreparedClip shifted = stillSquare(none, shift);
  ASSERT_GT(largestDisagreement(shifted), 9.9);
  trackProxyAlongFlow(shifted, 1000, 0.2);
  EXPECT_LT(largestDisagreement(shifted), 0.05);
  // The mean shift (2/3 px) is kept: pixel (20, 20) sits at 20 + 2/3 in every frame.
  const int centre = 20 * 40 + 20;
  for (int t = 0; t < 3; ++t)
    EXPECT_NEAR(shifted.frames[t].proxy.pixels[2 * centre], 20 + 2.0 / 3, 0.05) << t;
  EXPECT_NEAR(shifted.report.proxyFlowShift, (4 + 2.0 / 3 + 2.0 / 3 + 6 - 2.0 / 3) / 3, 0.05);

  PreparedClip turned = stillSquare(angle, none);
  ASSERT_GT(largestDisagreement(turned), 1.5);
  trackProxyAlongFlow(turned, 1000, 0.2);
  EXPECT_LT(largestDisagreement(turned), 0.05);

  // Without L_tmp (or for the paper's preset, which turns it off) nothing moves.
  PreparedClip untouched = stillSquare(none, shift);
  trackProxyAlongFlow(untouched, 0, 0.2);
  EXPECT_GT(largestDisagreement(untouched), 9.9);
  EXPECT_EQ(untouched.report.proxyFlowShift, 0);
  EXPECT_FALSE(FitSettings::named("paper").proxyAlongFlow);
  EXPECT_TRUE(FitSettings::named("default").proxyAlongFlow);
}

// Maps given at full resolution become the proxy on the working grid (here half the size, so
// values halve too), their facing sets the orientation, and a pixel they leave out is filled.
TEST(PreparedClipTest, AFitCanStartFromGivenMaps) {
  auto clipOf = [] {
    PreparedClip p;
    p.crop.size = 20, p.crop.scale = 0.5, p.crop.x0 = 0, p.crop.y0 = 0;
    for (int t = 0; t < 2; ++t) {
      PreparedFrame f;
      f.mask = Image::make(20, 20, 1, 1.0f);
      f.metric = Image::make(20, 20, 4, 1.0f);
      f.proxy = Image::make(20, 20, 2);
      p.frames.push_back(std::move(f));
    }
    return p;
  };
  auto mapsOf = [](float uPerPixel) {
    std::vector<UvMap> maps;
    for (int t = 0; t < 2; ++t) {
      UvMap m = Image::make(40, 40, 4);
      for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 40; ++x) {
          m.at(x, y, 0) = uPerPixel * (x + 0.5f) + 10 * t;
          m.at(x, y, 1) = 3 * (y + 0.5f);
          m.at(x, y, 3) = 1;
        }
      maps.push_back(m);
    }
    for (int y = 20; y < 24; ++y)
      for (int x = 20; x < 24; ++x) maps[1].at(x, y, 3) = 0;  // a hole the maps leave out
    return maps;
  };
  PreparedClip p = clipOf();
  startFromMaps(p, mapsOf(2));
  // Working pixel (3, 4) samples full-resolution pixel (6, 8): u = 2 * 6.5, v = 3 * 8.5, halved.
  EXPECT_NEAR(p.frames[0].proxy.at(3, 4, 0), 6.5f, 1e-4);
  EXPECT_NEAR(p.frames[0].proxy.at(3, 4, 1), 12.75f, 1e-4);
  EXPECT_NEAR(p.frames[1].proxy.at(3, 4, 0), 11.5f, 1e-4);
  // The hole continues its neighbours (there: u 27.5, v 33.75) instead of dropping to zero.
  EXPECT_NEAR(p.frames[1].proxy.at(11, 11, 0), 27.5, 2.0);
  EXPECT_NEAR(p.frames[1].proxy.at(11, 11, 1), 33.75, 3.0);
  EXPECT_EQ(p.orientation, 1.0f);
  EXPECT_NEAR(p.proxyCentreX, 19.5, 1e-3);  // frame 0's mean u over the working grid
  PreparedClip mirrored = clipOf();
  startFromMaps(mirrored, mapsOf(-2));
  EXPECT_EQ(mirrored.orientation, -1.0f);
  PreparedClip short1 = clipOf();
  test::expectError([&] { startFromMaps(short1, {mapsOf(2)[0]}); },
                    "1 maps for a clip of 2 frames");
}

// A settings file changes only the keys it has: over --preset paper, the paper's network stays.
TEST_F(TrainerTest, ASettingsFileIsReadOverThePreset) {
  test::TempDir out;
  writeTextAtomically(out / "settings.json", R"({"iterations": 3, "working_size": 64})");
  const ProgramRun run = runProgram(
      {WEFT_CLI_PATH, "fit", (dir_->path() / "clip").string(), "--preset", "paper", "--out",
       (out / "result").string(), "--settings", (out / "settings.json").string()},
      true);
  ASSERT_EQ(run.status, 0) << run.output;
  FitSettings ran;
  readSettingsFile(out / "result" / "settings.json", "fit settings", ran);
  FitSettings expected = FitSettings::named("paper");
  expected.iterations = 3;
  expected.workingSize = 64;
  EXPECT_TRUE(ran == expected) << nlohmann::json(ran).dump();
}

// A misspelt key in a settings file is refused, naming the file and the key, before any work.
TEST_F(TrainerTest, AnUnknownSettingIsRefusedByName) {
  test::TempDir out;
  writeTextAtomically(out / "settings.json", R"({"weight_prox": 0.5, "weightTmp": 7})");
  const ProgramRun run =
      runProgram({WEFT_CLI_PATH, "fit", (dir_->path() / "clip").string(), "--out",
                  (out / "result").string(), "--settings", (out / "settings.json").string()},
                 true);
  EXPECT_NE(run.status, 0);
  EXPECT_NE(run.output.find("settings.json: fit settings: unknown key 'weightTmp'"),
            std::string::npos)
      << run.output;
  EXPECT_FALSE(fs::exists(out / "result" / "uv"));
}
