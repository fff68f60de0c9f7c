#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "TempDir.h"
#include "clip/Clip.h"
#include "clip/ClipReport.h"
#include "color/ColorConfig.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "eval/Evaluator.h"
#include "io/FlowIO.h"
#include "io/ImageIO.h"
#include "synth/Developable.h"
#include "synth/SynthJob.h"

using namespace weft;
namespace fs = std::filesystem;

namespace {

// Flow and wrinkles are specified at 256 px; the simulation, not the size, is what costs time.
SynthSettings small(const std::string& preset) {
  SynthSettings s;
  s.preset = preset;
  s.frames = 8;
  s.size = 256;
  s.seed = 3;
  return s;
}

class SynthPreset : public testing::TestWithParam<std::string> {};

}  // namespace

// The generator's own measurements, held to the numbers the benchmark needs.
TEST_P(SynthPreset, IsNearInextensibleTiltedMovingAndOccluded) {
  test::TempDir dir;
  const SynthReport report = runSynth(small(GetParam()), dir / "clip", nullptr);
  EXPECT_LT(report.meanStrain, 0.02);
  EXPECT_GE(report.tiltedFraction, 0.15);
  EXPECT_GE(report.meanFlow, 1.5);
  EXPECT_GT(report.occludedFraction, 0.0);
  EXPECT_GT(report.garmentFraction, 0.05);

  const Clip clip = Clip::open(dir / "clip");
  EXPECT_EQ(clip.frameCount(), 8);
  EXPECT_EQ(clip.width(), 256);
  EXPECT_NEAR(*clip.settings().cmPerPixel, report.cmPerPixel, 1e-6);
  const ClipReport info = inspectClip(clip, *ColorConfig::builtIn());
  EXPECT_TRUE(info.ok()) << info.text();
  EXPECT_EQ(clip.groundTruthLayers(),
            (std::vector<std::string>{"uv", "albedo", "shading", "flow", "occlusion"}));

  // Ground truth against itself: no UV error, the isometry equations nearly solved (far better
  // than by the identity map), flow consistent with the UV.
  const auto truth = readUvMaps(dir / "clip/gt/uv", clip);
  const EvalReport gt = evaluate(truth, clip, "truth", nullptr);
  const EvalReport identity = evaluate(identityUvMaps(clip), clip, "identity", nullptr);
  EXPECT_LT(gt.uvErrorCm, 1e-3);
  EXPECT_DOUBLE_EQ(gt.ap.front(), 1.0);
  EXPECT_LT(gt.geometric, 0.5 * identity.geometric) << gt.geometric << " vs " << identity.geometric;
  EXPECT_LT(gt.temporalPx, 0.5);
  EXPECT_LT(gt.photometric, identity.photometric);
}

INSTANTIATE_TEST_SUITE_P(Presets, SynthPreset,
                         testing::Values("sheet", "skirt", "dress", "tshirt"));

TEST(Synth, IsDeterministicForASeed) {
  test::TempDir dir;
  SynthSettings s = small("sheet");
  s.frames = 2;
  runSynth(s, dir / "a", nullptr);
  runSynth(s, dir / "b", nullptr);
  // Pixels, not bytes: EXR headers carry the time they were written.
  for (const char* file :
       {"frames/000001.png", "normals/000001.exr", "gt/uv/000001.exr", "densepose/000000.png"})
    EXPECT_TRUE(readImage(dir / "a" / file).pixels == readImage(dir / "b" / file).pixels) << file;
  s.seed = 4;
  runSynth(s, dir / "c", nullptr);
  EXPECT_FALSE(readImage(dir / "a/frames/000001.png").pixels ==
               readImage(dir / "c/frames/000001.png").pixels);
}

TEST(Synth, WritesTheDocumentedLayers) {
  test::TempDir dir;
  SynthSettings s = small("skirt");
  s.frames = 2;
  runSynth(s, dir.path(), nullptr);
  const Image uv = readImage(dir / "gt/uv/000000.exr");
  EXPECT_EQ(uv.channels, 4);
  EXPECT_EQ(readImage(dir / "gt/albedo/000000.exr").channels, 3);
  EXPECT_EQ(readImage(dir / "gt/shading/000000.exr").channels, 1);
  EXPECT_EQ(readFlow(dir / "gt/flow/fwd/000000.flo").width, 256);
  EXPECT_EQ(readFlow(dir / "gt/flow/bwd/000001.flo").width, 256);
  EXPECT_EQ(readImage(dir / "gt/occlusion/fwd/000000.png").channels, 1);
  const auto json = nlohmann::json::parse(readTextFile(dir / "gt/synth.json"));
  EXPECT_EQ(json.at("settings").get<SynthSettings>(), s);
  // Frame = albedo x shading (linear light), encoded as sRGB.
  const Clip clip = Clip::open(dir.path());
  Image frame = clip.frame(0);
  ColorConfig::builtIn()->convert(frame, "sRGB", "Linear Rec.709");
  const Image albedo = readImage(dir / "gt/albedo/000000.exr"),
              shading = readImage(dir / "gt/shading/000000.exr");
  const Image mask = clip.mask(0);
  double error = 0;
  int n = 0;
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x)
      if (mask.at(x, y) >= 0.5f) {
        for (int c = 0; c < 3; ++c)
          error += std::abs(frame.at(x, y, c) - albedo.at(x, y, c) * shading.at(x, y));
        n += 3;
      }
  EXPECT_LT(error / n, 0.01);  // 8-bit frames, half-float layers
}

// The arm is in front of the cloth in the middle frames only: the mask keeps the garment's
// silhouette (the user made no holdout), gt/holdout says where the arm is, and there the truth has
// no cloth to score and no flow to follow.
TEST(Synth, AnArmInFrontHidesTheClothWhereItsHoldoutSays) {
  test::TempDir dir;
  SynthSettings s = small("dress");
  runSynth(s, dir / "clean", nullptr);
  s.occluder = "arm";
  s.occluderShare = 0.5;  // frames 2-5 of 8
  const SynthReport report = runSynth(s, dir / "arm", nullptr);
  EXPECT_EQ(report.occluderFrames, 4);
  EXPECT_GT(report.occluderCover, 0.03);
  EXPECT_LT(report.occluderCover, 0.5);
  const Clip clip = Clip::open(dir / "arm"), clean = Clip::open(dir / "clean");
  EXPECT_EQ(clip.layerCount(ClipLayer::Holdout), 0);  // the user's own layer stays empty
  for (int t = 0; t < 8; ++t) {
    const std::string file = frameFileName(t, ".png");
    const Image holdout = readImage(dir / "arm/gt/holdout" / file);
    const Image uv = readImage(dir / "arm/gt/uv" / frameFileName(t, ".exr"));
    const Image occluded =
        t < 7 ? readImage(dir / "arm/gt/occlusion/fwd" / file) : Image::make(256, 256, 1);
    const Image mask = clip.mask(t);
    EXPECT_TRUE(mask.pixels == clean.mask(t).pixels) << "frame " << t;
    int hidden = 0;
    for (int y = 0; y < 256; ++y)
      for (int x = 0; x < 256; ++x) {
        if (holdout.at(x, y) < 0.5f || mask.at(x, y) < 0.5f) continue;
        ++hidden;
        EXPECT_EQ(uv.at(x, y, 3), 0);
        EXPECT_TRUE(t == 7 || occluded.at(x, y) == 1) << x << "," << y << " in frame " << t;
      }
    const bool inView = t >= 2 && t <= 5;
    if (inView) {
      EXPECT_GT(hidden, 200) << "frame " << t;
    } else {
      EXPECT_EQ(hidden, 0) << "frame " << t;
    }
    EXPECT_EQ(clip.frame(t).pixels == clean.frame(t).pixels, !inView) << "frame " << t;
  }
  // The truth against itself, with the arm's pixels left out of every score.
  const EvalReport gt = evaluate(readUvMaps(dir / "arm/gt/uv", clip), clip, "truth", nullptr);
  EXPECT_LT(gt.uvErrorCm, 1e-3);
  EXPECT_LT(gt.temporalPx, 0.5);
}

TEST(Synth, BadSettingsAreRefused) {
  test::TempDir dir;
  SynthSettings s = small("cape");
  EXPECT_THROW(runSynth(s, dir.path(), nullptr), Error);
  s = small("sheet");
  s.frames = 0;
  EXPECT_THROW(runSynth(s, dir.path(), nullptr), Error);
  s = small("sheet");
  s.texture = "tartan";
  EXPECT_THROW(runSynth(s, dir.path(), nullptr), Error);
  s = small("sheet");
  s.occluder = "tentacle";
  EXPECT_THROW(runSynth(s, dir.path(), nullptr), Error);
  s.occluder = "arm";
  s.occluderShare = 1.5;
  EXPECT_THROW(runSynth(s, dir.path(), nullptr), Error);
  s = small("sheet");
  s.background = "jungle";
  EXPECT_THROW(runSynth(s, dir.path(), nullptr), Error);
}

// The analytic surfaces are what they claim: their UV is an isometry of the normals they come
// with (the truth's L_geo is at the level of finite differences), it moves with the exact flow,
// and it is far from the flat map.
TEST(DevelopableTest, TheSurfacesUvIsExact) {
  test::TempDir dir;
  for (const std::string& preset : developablePresets()) {
    writeDevelopableClip(preset, 3, 128, dir.path() / preset);
    const Clip clip = Clip::open(dir.path() / preset);
    EXPECT_TRUE(clip.has(ClipLayer::FlowForward, 0) && clip.has(ClipLayer::FlowBackward, 2))
        << preset;
    const EvalReport truth =
        evaluate(readUvMaps(dir.path() / preset / "gt/uv", clip), clip, "truth", nullptr);
    EXPECT_LT(truth.uvErrorCm, 1e-3) << preset;
    EXPECT_LT(truth.geometric, 0.01) << preset;
    EXPECT_LT(truth.temporalPx, 0.02) << preset;
    const EvalReport flat = evaluate(identityUvMaps(clip), clip, "flat", nullptr);
    EXPECT_GT(flat.uvErrorFrameCm, 1.0) << preset;
    EXPECT_GT(flat.geometric, 20 * truth.geometric) << preset;
  }
  EXPECT_THROW(writeDevelopableClip("pleats", 1, 128, dir.path() / "x"), Error);
}
