// Coloured light: the generator's lights and its re-texture answer, the shading's colour, and the
// score of a re-texture against the answer.
#include <gtest/gtest.h>

#include <cmath>

#include "ExpectError.h"
#include "TempDir.h"
#include "clip/Clip.h"
#include "color/ColorConfig.h"
#include "eval/RetextureScore.h"
#include "io/ImageIO.h"
#include "prepare/Lighting.h"
#include "prepare/Shading.h"
#include "retexture/Answer.h"
#include "retexture/RenderJob.h"
#include "synth/SynthJob.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {
// A flat garment of colour `albedo` under a light of colour `light`, facing the camera, with a
// bright band: frame = albedo * light * (0.5 or 1).
struct LitFrame {
  Image linear = Image::make(32, 32, 3), mask = Image::make(32, 32, 1),
        normals = Image::make(32, 32, 3);
  LitFrame(std::array<float, 3> albedo, std::array<float, 3> light) {
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        const bool garment = x >= 8 && x < 24 && y >= 8 && y < 24;
        const float s = y < 16 ? 1.0f : 0.5f;
        mask.at(x, y) = garment;
        normals.at(x, y, 2) = 1;
        for (int c = 0; c < 3; ++c)
          linear.at(x, y, c) = (garment ? albedo[c] * s : 0.4f) * light[c];  // a grey wall
      }
  }
  ShadingFrame frame() const { return {linear, mask, nullptr, nullptr}; }
};

double chromaDistance(const std::array<double, 3>& a, const std::array<float, 3>& b) {
  const double y = 0.2126 * b[0] + 0.7152 * b[1] + 0.0722 * b[2];
  double d = 0;
  for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(a[c] - b[c] / y));
  return d;
}
}  // namespace

TEST(LightColor, ThePlateOrTheGarmentsColourGivesTheLight) {
  const std::array<float, 3> pink{1.0f, 0.55f, 0.72f}, red{0.7f, 0.2f, 0.2f};
  const LitFrame lit(red, pink);
  // Grey keeps one channel; the plate's grey wall and the garment's known colour both find pink.
  ShadingEstimator grey(ShadingMethod::BlurredLuminance);
  grey.observe(0, lit.frame());
  grey.finish(nullptr);
  EXPECT_EQ(grey.shading(lit.frame()).channels, 1);
  for (ShadingColor color : {ShadingColor::Plate, ShadingColor::Garment}) {
    ShadingEstimator estimator(ShadingMethod::BlurredLuminance, color, {0.7, 0.2, 0.2});
    estimator.observe(0, lit.frame());
    estimator.finish(nullptr);
    EXPECT_LT(chromaDistance(estimator.lightColor(), pink), 0.15) << nameOf(color);
    const Image s = estimator.shading(lit.frame());
    ASSERT_EQ(s.channels, 3);
    // The light's colour in the shading, not the garment's red.
    EXPECT_GT(s.at(12, 12, 2), s.at(12, 12, 1));
  }
  // A garment colour the light is measured against must be positive.
  test::expectError(
      [] {
        ShadingEstimator(ShadingMethod::Constant, ShadingColor::Garment, {0.5, 0, 0.5});
      },
      "garment's colour");
}

// With normals, a key and a fill of different colours make the shading's colour vary over the
// garment as the light's does.
TEST(LightColor, WithNormalsTheColourFollowsTheLightsOverTheGarment) {
  Image linear = Image::make(40, 40, 3), mask = Image::make(40, 40, 1),
        normals = Image::make(40, 40, 3);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x) {
      // A cylinder's normals across x: facing left on the left, right on the right.
      const double a = (x - 19.5) / 20.0 * 1.3;
      const double n[3] = {std::sin(a), 0, std::cos(a)};
      mask.at(x, y) = 1;
      for (int c = 0; c < 3; ++c) normals.at(x, y, c) = float(n[c]);
      const double warm = std::max(0.0, -n[0] * 0.7 + n[2] * 0.7),
                   cool = std::max(0.0, n[0] * 0.7 + n[2] * 0.7);
      const double light[3] = {0.1 + warm, 0.1 + 0.7 * warm + 0.7 * cool, 0.1 + cool};
      for (int c = 0; c < 3; ++c) linear.at(x, y, c) = float(0.5 * light[c]);
    }
  const ShadingFrame f{linear, mask, nullptr, &normals};
  ShadingEstimator estimator(ShadingMethod::Normals, ShadingColor::Garment, {0.5, 0.5, 0.5});
  estimator.observe(0, f);
  estimator.finish(nullptr);
  const Image s = estimator.shading(f);
  ASSERT_EQ(s.channels, 3);
  EXPECT_GT(s.at(4, 20, 0) / s.at(4, 20, 2), 1.5);     // warm on the left
  EXPECT_LT(s.at(35, 20, 0) / s.at(35, 20, 2), 0.67);  // cool on the right
}

// Garment pixels without a usable normal take the mean of the fitted shading over the others,
// summed in scan order; where every pixel has one, none is set to that mean.
TEST(Lighting, PixelsWithoutANormalTakeTheMeanOfTheRest) {
  Image linear = Image::make(40, 30, 3), mask = Image::make(40, 30, 1),
        normals = Image::make(40, 30, 3);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) {
      const double a = (x - 19.5) / 20.0, b = (y - 14.5) / 15.0;
      const double len = std::sqrt(a * a + b * b + 1);
      const double n[3] = {a / len, b / len, 1 / len};
      mask.at(x, y) = x >= 3 && x < 37 ? 1.0f : 0.0f;
      for (int c = 0; c < 3; ++c) normals.at(x, y, c) = float(n[c]);
      for (int c = 0; c < 3; ++c)
        linear.at(x, y, c) = float(0.2 + 0.6 * std::max(0.0, n[2] - 0.3 * n[0]));
    }
  const Image whole = lighting::fitLighting(ShadingFrame{linear, mask, nullptr, &normals}, -1);
  for (int y = 10; y < 13; ++y)
    for (int x = 20; x < 24; ++x)
      for (int c = 0; c < 3; ++c) normals.at(x, y, c) = 0;  // no normal here
  const Image holed = lighting::fitLighting(ShadingFrame{linear, mask, nullptr, &normals}, -1);
  double sum = 0;
  size_t count = 0;
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x)
      if (mask.at(x, y) >= 0.5f && !(y >= 10 && y < 13 && x >= 20 && x < 24))
        sum += holed.at(x, y), ++count;
  const float mean = float(sum / count);
  for (int y = 10; y < 13; ++y)
    for (int x = 20; x < 24; ++x) EXPECT_EQ(holed.at(x, y), mean) << x << "," << y;
  // With every normal there, those pixels are fitted like the rest (and differ from that mean).
  EXPECT_NE(whole.at(21, 11), mean);
  EXPECT_GT(whole.at(21, 11), 0.0f);
  EXPECT_EQ(holed.at(0, 0), 0.0f);  // outside the garment
}

class ColouredLightClip : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    SynthSettings s;
    s.preset = "skirt";
    s.frames = 2;
    s.size = 96;
    s.seed = 3;
    s.light = "coloured";
    placement_.file = (fs::path(WEFT_TEXTURE_SHELF) / "checks.png").string();
    const FabricTexture answer(placement_, *ColorConfig::builtIn(), dir_->path() / "cache");
    runSynth(s, dir_->path() / "clip", nullptr, answerRenderer(answer));
    writeAnswerPlacement(dir_->path() / "clip", placement_);
    fs::create_directories(dir_->path() / "true");
    fs::copy(dir_->path() / "clip/gt/uv", dir_->path() / "true/uv", fs::copy_options::recursive);
  }
  static void TearDownTestSuite() { delete dir_; }
  static Clip clip() { return Clip::open(dir_->path() / "clip"); }
  static RetextureScore render(RenderSettings settings, const std::string& name) {
    const auto colors = ColorConfig::builtIn();
    settings.texture = placement_;
    settings.output = (dir_->path() / name / "f.####.png").string();
    runRender(clip(), *colors, dir_->path() / "true/uv", settings, dir_->path() / "cache", nullptr);
    return scoreRetexture(dir_->path() / name, clip(), *colors);
  }
  static inline test::TempDir* dir_ = nullptr;
  static inline TexturePlacement placement_;
};

TEST_F(ColouredLightClip, TheTrueShadingIsRgbAndTheAnswerItsOwnPerfectScore) {
  const Image shading = readImage(dir_->path() / "clip/gt/shading/000000.exr");
  EXPECT_EQ(shading.channels, 3);
  EXPECT_EQ(answerPlacement(clip()).file, placement_.file);
  const RetextureScore self =
      scoreRetexture(dir_->path() / "clip/gt/answer", clip(), *ColorConfig::builtIn());
  EXPECT_EQ(self.error, 0);
  EXPECT_NEAR(self.ssim, 1, 1e-6);
  // The frames as they came (the old print) are far from it.
  const RetextureScore old =
      scoreRetexture(dir_->path() / "clip/frames", clip(), *ColorConfig::builtIn());
  EXPECT_GT(old.error, 0.05);
  EXPECT_LT(old.ssim, 0.9);
  fs::create_directories(dir_->path() / "empty");
  test::expectError(
      [&] { scoreRetexture(dir_->path() / "empty", clip(), *ColorConfig::builtIn()); },
      "0 re-textured frames");
}

// Under pink light the shading that takes the light's colour is closer to the answer than the
// grey one; the garment's known colour closer still.
TEST_F(ColouredLightClip, ColouredShadingIsCloserToTheAnswerThanGrey) {
  RenderSettings settings;
  const double grey = render(settings, "grey").error;
  settings.shadingColor = ShadingColor::Plate;
  const double plate = render(settings, "plate").error;
  EXPECT_LT(plate, 0.8 * grey);
}

TEST(Synth, WhiteLightIsTheLightBeforeColoursAndBadLightsAreRefused) {
  test::TempDir dir;
  SynthSettings s;
  s.preset = "sheet";
  s.frames = 1;
  s.size = 48;
  runSynth(s, dir / "default", nullptr);
  s.light = "white";
  runSynth(s, dir / "white", nullptr);
  EXPECT_EQ(readImage(dir / "default/frames/000000.png").pixels,
            readImage(dir / "white/frames/000000.png").pixels);
  EXPECT_EQ(readImage(dir / "white/gt/shading/000000.exr").channels, 1);
  s.light = "purple";
  test::expectError([&] { runSynth(s, dir / "bad", nullptr); }, "light 'purple'");
}
