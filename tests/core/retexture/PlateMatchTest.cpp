// The re-texture's grain and motion blur (docs/retexture.md, "Grain" and "Motion blur"): the
// plate's grain measured and matched, the new cloth blurred along the fitted maps' motion, and the
// generator's grain and shutter that the benchmark scores them against.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ExpectError.h"
#include "TempDir.h"
#include "clip/Clip.h"
#include "color/ColorConfig.h"
#include "eval/RetextureScore.h"
#include "io/ImageIO.h"
#include "prepare/Grain.h"
#include "retexture/Answer.h"
#include "retexture/ExportJob.h"
#include "retexture/RenderJob.h"
#include "retexture/Retexture.h"
#include "synth/SynthJob.h"

using namespace weft;
namespace fs = std::filesystem;

namespace {
// Stripes on the left, a gradient on the right, quantised to 8 bits like a frame on disk, with
// noise of `sigma` per channel.
Image stripedFrame(const std::array<double, 3>& sigma) {
  Image im = Image::make(160, 160, 3);
  std::mt19937 random(7);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const float base = x < 80 ? ((x / 8) % 2 ? 0.7f : 0.2f) : 0.3f + 0.4f * y / im.height;
        const float v = base + float(sigma[c]) * normal(random);
        im.at(x, y, c) = std::round(std::clamp(v, 0.0f, 1.0f) * 255) / 255;
      }
  return im;
}
}  // namespace

TEST(Grain, MeasuresTheNoiseOfAFrameWithStructure) {
  const std::array<double, 3> sigma{0.01, 0.02, 0.03};
  const std::array<double, 3> measured = measureGrain(stripedFrame(sigma));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(measured[c], sigma[c], 0.15 * sigma[c]) << c;
  // A clean frame's stripes and quantisation are not grain.
  for (double g : measureGrain(stripedFrame({0, 0, 0}))) EXPECT_LT(g, kGrainFloor);
}

TEST(Grain, TheFieldIsAStandardNormalThatRepeats) {
  double sum = 0, squares = 0, cross = 0;
  const int n = 200 * 200;
  for (uint32_t y = 0; y < 200; ++y)
    for (uint32_t x = 0; x < 200; ++x) {
      const float a = grainNoise(4, x, y, 1), b = grainNoise(5, x, y, 1);
      sum += a, squares += a * a, cross += a * b;
    }
  EXPECT_NEAR(sum / n, 0, 0.02);
  EXPECT_NEAR(std::sqrt(squares / n), 1, 0.02);
  EXPECT_NEAR(cross / n, 0, 0.02);  // another frame, other grain
  EXPECT_EQ(grainNoise(4, 17, 33, 2), grainNoise(4, 17, 33, 2));
  EXPECT_NE(grainNoise(4, 17, 33, 2), grainNoise(4, 17, 33, 1));
}

TEST(MotionBlur, SpreadsALayerAlongItsMotionAndKeepsItsTotal) {
  Image layer = Image::make(64, 8, 4), motion = Image::make(64, 8, 2);
  for (int y = 0; y < 8; ++y) {
    for (int c = 0; c < 4; ++c) layer.at(32, y, c) = 1;
    for (int x = 0; x < 64; ++x) motion.at(x, y, 0) = 8;  // 8 px per frame, to the right
  }
  // Half the frame interval: a path of 4 px in 5 taps, centred on the frame.
  const Image blurred = motionBlurred(layer, motion, 0.5);
  double total = 0;
  for (int x = 0; x < 64; ++x) {
    total += blurred.at(x, 3, 3);
    const float expected = std::abs(x - 32) <= 2 ? 0.2f : 0.0f;
    EXPECT_NEAR(blurred.at(x, 3, 3), expected, 1e-6) << x;
    EXPECT_NEAR(blurred.at(x, 3, 0), expected, 1e-6) << x;
  }
  EXPECT_NEAR(total, 1, 1e-5);
  EXPECT_EQ(motionBlurred(layer, motion, 0).pixels, layer.pixels);
  EXPECT_EQ(motionBlurred(layer, Image::make(64, 8, 2), 0.5).pixels, layer.pixels);
}

// The cloth's motion is read off the maps: the same UV is found where the cloth went, and the
// pixels just outside the garment, which it sweeps, move with it rather than with the background.
TEST(MotionBlur, TheClothsMotionFollowsTheMapsAndReachesPastTheGarment) {
  auto map = [](float dx, float dy) {
    UvMap uv = Image::make(48, 48, 4);
    for (int y = 8; y < 40; ++y)
      for (int x = 8; x < 40; ++x) {
        uv.at(x, y, 0) = float(x) - dx, uv.at(x, y, 1) = float(y) - dy, uv.at(x, y, 3) = 1;
      }
    return uv;
  };
  const UvMap previous = map(-3, 2), at = map(0, 0), next = map(3, -2);
  const Image motion = clothMotion(&previous, at, &next);
  EXPECT_EQ(motion.at(20, 20, 2), 1);
  EXPECT_NEAR(motion.at(20, 20, 0), 3, 1e-3);
  EXPECT_NEAR(motion.at(20, 20, 1), -2, 1e-3);
  const Image forwardOnly = clothMotion(nullptr, at, &next);
  EXPECT_NEAR(forwardOnly.at(20, 20, 0), 3, 1e-3);
  EXPECT_EQ(motion.at(2, 2, 2), 0);  // no cloth there
  Image mask = Image::make(48, 48, 1);
  for (int y = 8; y < 40; ++y)
    for (int x = 8; x < 40; ++x) mask.at(x, y) = 1;
  const Image garment = garmentMotion(motion, insideDistance(mask, at));
  EXPECT_NEAR(garment.at(24, 24, 0), 3, 0.05);
  EXPECT_NEAR(garment.at(44, 24, 0), 3, 0.3);  // 5 px outside, on the background
  EXPECT_NEAR(garment.at(44, 24, 1), -2, 0.3);
}

// Two small clips with the generator's grain and shutter: a flat answer (where grain alone
// differs) and a printed one (where the blur shows).
class GrainAndShutterClip : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    const auto colors = ColorConfig::builtIn();
    Image flat = Image::make(16, 16, 3);
    for (size_t p = 0; p < 16 * 16; ++p)
      flat.pixels[3 * p] = 0.6f, flat.pixels[3 * p + 1] = 0.5f, flat.pixels[3 * p + 2] = 0.4f;
    writeImage(dir_->path() / "flat.png", flat, PixelType::UInt8);
    for (const char* name : {"flat", "checks"}) {
      TexturePlacement placement;
      placement.file = name == std::string("flat")
                           ? (dir_->path() / "flat.png").string()
                           : (fs::path(WEFT_TEXTURE_SHELF) / "checks.png").string();
      const FabricTexture answer(placement, *colors, dir_->path() / "cache");
      runSynth(settings(), dir_->path() / name, nullptr, answerRenderer(answer));
      writeAnswerPlacement(dir_->path() / name, placement);
      fs::create_directories(dir_->path() / name / "true");
      fs::copy(dir_->path() / name / "gt/uv", dir_->path() / name / "true/uv",
               fs::copy_options::recursive);
    }
  }
  static void TearDownTestSuite() { delete dir_; }
  static SynthSettings settings() {
    SynthSettings s;
    s.preset = "skirt";
    s.frames = 4;
    s.size = 112;
    s.seed = 2;
    s.fps = 8;  // fast motion, so that the blur is several pixels long
    s.grain = 0.02;
    s.shutterAngle = 270;
    return s;
  }
  static Clip clip(const std::string& name) { return Clip::open(dir_->path() / name); }
  // Renders through the true UV maps and scores against the answer.
  static RetextureScore render(const std::string& name, RenderSettings settings,
                               const std::string& as) {
    const auto colors = ColorConfig::builtIn();
    settings.texture = answerPlacement(clip(name));
    settings.shadingColor = ShadingColor::Plate;
    settings.output = (dir_->path() / as / "f.####.png").string();
    runRender(clip(name), *colors, dir_->path() / name / "true/uv", settings,
              dir_->path() / "cache", nullptr);
    return scoreRetexture(dir_->path() / as, clip(name), *colors);
  }
  static inline test::TempDir* dir_ = nullptr;
};

TEST_F(GrainAndShutterClip, TheFramesCarryTheGeneratorsGrainAndTheTruthIsSharp) {
  for (double g : clipGrain(clip("flat"))) EXPECT_NEAR(g, 0.02, 0.004);
  // The same clip without grain or shutter: the same true UV, other frames, no grain.
  SynthSettings s = settings();
  s.grain = 0;
  s.shutterAngle = 0;
  runSynth(s, dir_->path() / "sharp", nullptr);
  EXPECT_EQ(readImage(dir_->path() / "sharp/gt/uv/000001.exr").pixels,
            readImage(dir_->path() / "flat/gt/uv/000001.exr").pixels);
  EXPECT_NE(readImage(dir_->path() / "sharp/frames/000001.png").pixels,
            readImage(dir_->path() / "flat/frames/000001.png").pixels);
  for (double g : clipGrain(clip("sharp"))) EXPECT_EQ(g, 0);
  s.grain = 0.7;
  test::expectError([&] { runSynth(s, dir_->path() / "bad", nullptr); }, "--grain");
}

TEST_F(GrainAndShutterClip, MatchedGrainIsTheAnswersGrain) {
  RenderSettings settings;
  settings.grain = false;
  const RetextureScore clean = render("flat", settings, "flat-clean");
  settings.grain = true;
  const RetextureScore grainy = render("flat", settings, "flat-grainy");
  EXPECT_NEAR(grainy.answerGrain, 0.02, 0.004);
  EXPECT_LT(clean.grain, 0.3 * clean.answerGrain);
  EXPECT_NEAR(grainy.grain, grainy.answerGrain, 0.2 * grainy.answerGrain);
}

TEST_F(GrainAndShutterClip, TheBlurBringsTheRenderCloserToTheAnswer) {
  RenderSettings settings;
  settings.grain = false;
  const RetextureScore sharp = render("checks", settings, "checks-sharp");
  settings.shutterAngle = 270;
  const RetextureScore blurred = render("checks", settings, "checks-blurred");
  EXPECT_LT(blurred.error, 0.85 * sharp.error);
  EXPECT_GT(blurred.ssim, sharp.ssim);
  settings.shutterAngle = 400;
  test::expectError([&] { render("checks", settings, "bad"); }, "shutter angle");
}

// The export's grain pass is what the render adds; its motion pass is the blur's motion in
// Nuke's convention (y up, backward the opposite of forward).
TEST_F(GrainAndShutterClip, TheExportsGrainAndMotionPassesAreTheRenders) {
  const auto colors = ColorConfig::builtIn();
  ExportSettings s;
  s.render.texture = answerPlacement(clip("flat"));
  s.render.lastFrame = 1;
  s.passes = {"grain", "motion", "matte"};
  runExport(clip("flat"), *colors, dir_->path() / "flat/true/uv", s, dir_->path() / "passes",
            dir_->path() / "cache", nullptr);
  const Image grain = readImage(dir_->path() / "passes/grain/grain.1002.exr");
  const Image motion = readImage(dir_->path() / "passes/motion/motion.1002.exr");
  const Image matte = readImage(dir_->path() / "passes/matte/matte.1002.exr");
  const std::array<double, 3> plate = clipGrain(clip("flat"));
  double spread = 0, moving = 0;
  size_t n = 0;
  for (int y = 0; y < grain.height; ++y)
    for (int x = 0; x < grain.width; ++x) {
      if (matte.at(x, y, 3) < 1) {
        if (matte.at(x, y, 3) <= 0) {
          EXPECT_EQ(grain.at(x, y, 1), 0);
        }
        continue;
      }
      EXPECT_FLOAT_EQ(grain.at(x, y, 1), float(plate[1]) * grainNoise(1, x, y, 1));
      EXPECT_FLOAT_EQ(motion.at(x, y, 2), -motion.at(x, y, 0));
      EXPECT_FLOAT_EQ(motion.at(x, y, 3), -motion.at(x, y, 1));
      spread += grain.at(x, y, 1) * grain.at(x, y, 1);
      moving += std::hypot(motion.at(x, y, 0), motion.at(x, y, 1));
      ++n;
    }
  ASSERT_GT(n, 1000u);
  EXPECT_NEAR(std::sqrt(spread / n), plate[1], 0.1 * plate[1]);
  EXPECT_GT(moving / n, 1.0);  // px per frame: the skirt sways
}
