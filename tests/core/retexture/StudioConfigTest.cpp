// Renders, exports and imports through the ASWF's ACES 1.3 configs (studio and CG, for OCIO 2.1):
// the same pixels as the built-in config, caches that know their config, passes that say their
// colour space.
#include <gtest/gtest.h>

#include <cmath>

#include "ExpectError.h"
#include "TempDir.h"
#include "clip/Clip.h"
#include "clip/ClipSettings.h"
#include "color/ColorConfig.h"
#include "common/Process.h"
#include "ingest/Import.h"
#include "io/ImageIO.h"
#include "retexture/ExportJob.h"
#include "retexture/RenderJob.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {

const fs::path kDefaultClip = WEFT_DEFAULT_CLIP;
const fs::path kChecks = fs::path(WEFT_DEFAULT_CLIP) / "../../textures/checks.png";

std::shared_ptr<const ColorConfig> acesConfig(const std::string& kind) {
  return ColorConfig::load(std::string(WEFT_SHARED_DATA) + "/ocio/" + kind +
                           "-config-v1.0.0_aces-v1.3_ocio-v2.1.ocio");
}

// The bundled clip's true maps as a fit result.
fs::path trueUvResult(const test::TempDir& dir) {
  fs::create_directories(dir / "result");
  fs::copy(kDefaultClip / "gt/uv", dir / "result/uv", fs::copy_options::recursive);
  return dir / "result";
}

RenderSettings checksRender(const fs::path& output) {
  RenderSettings s;
  s.texture.file = kChecks.string();  // its colour space: the default, the config's color_picking
  s.texture.cmPerRepeat = 12;
  s.output = output.string();
  return s;
}

struct Difference {
  double mean = 0, max = 0;
  int pixels = 0;
};

// Over the garment's pixels, in 8-bit levels, after `convert` turns b into a's colour space.
Difference difference(const Clip& clip, int t, const Image& a, Image b) {
  Difference d;
  const Image mask = clip.mask(t);
  double sum = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      if (mask.at(x, y) < 0.5f) continue;
      for (int c = 0; c < 3; ++c) {
        const double e = 255.0 * std::abs(a.at(x, y, c) - b.at(x, y, c));
        sum += e, d.max = std::max(d.max, e);
      }
      ++d.pixels;
    }
  d.mean = sum / (3.0 * std::max(1, d.pixels));
  return d;
}

void expectChromaticities(const ColorLabel& label, const std::array<float, 8>& expected,
                          const std::string& what) {
  ASSERT_TRUE(label.chromaticities) << what;
  for (int i = 0; i < 8; ++i) EXPECT_NEAR((*label.chromaticities)[i], expected[i], 1e-4) << what;
}

const std::array<float, 8> kRec709 = {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f};
const std::array<float, 8> kAp1 = {0.713f, 0.293f, 0.165f,   0.830f,
                                   0.128f, 0.044f, 0.32168f, 0.33767f};

}  // namespace

TEST(StudioConfigs, RendersAgreeWithTheBuiltInConfigWithoutAnyColourOption) {
  test::TempDir dir;
  const Clip clip = Clip::open(kDefaultClip);
  const fs::path result = trueUvResult(dir);
  runRender(clip, *ColorConfig::builtIn(), result / "uv", checksRender(dir / "builtin/f.####.exr"),
            dir / "cache-builtin", nullptr);
  for (const std::string kind : {"studio", "cg"}) {
    const auto aces = acesConfig(kind);
    runRender(clip, *aces, result / "uv", checksRender(dir / kind / "f.####.exr"),
              dir / ("cache-" + kind), nullptr);
    for (int t = 0; t < clip.frameCount(); ++t) {
      const std::string name = "f." + std::to_string(1001 + t) + ".exr";
      const Difference d =
          difference(clip, t, readImage(dir / "builtin" / name), readImage(dir / kind / name));
      ASSERT_GT(d.pixels, 1000);
      EXPECT_LT(d.mean, 0.1) << kind << " frame " << t;  // measured: 0.03 levels
      EXPECT_LT(d.max, 1.0) << kind << " frame " << t;
      // The output is in the clip's encoding, and says so.
      const ColorLabel label = readColorLabel(dir / kind / name);
      EXPECT_EQ(label.colorSpace, "sRGB - Texture");
      expectChromaticities(label, kRec709, kind + " render");
    }
  }
  const ColorLabel builtIn = readColorLabel(dir / "builtin/f.1001.exr");
  EXPECT_EQ(builtIn.colorSpace, "sRGB");
  expectChromaticities(builtIn, kRec709, "built-in render");
}

TEST(StudioConfigs, ATextureCacheMadeUnderAnotherConfigIsNotReused) {
  test::TempDir dir;
  const Clip clip = Clip::open(kDefaultClip);
  const fs::path result = trueUvResult(dir);
  RenderSettings s = checksRender(dir / "shared/f.####.exr");
  s.lastFrame = 1;
  runRender(clip, *ColorConfig::builtIn(), result / "uv", s, dir / "cache", nullptr);
  const auto aces = acesConfig("cg");
  runRender(clip, *aces, result / "uv", s, dir / "cache", nullptr);  // the same cache folder
  s.output = (dir / "fresh/f.####.exr").string();
  runRender(clip, *aces, result / "uv", s, dir / "fresh-cache", nullptr);
  for (const char* name : {"f.1001.exr", "f.1002.exr"}) {
    const Image shared = readImage(dir / "shared" / name), fresh = readImage(dir / "fresh" / name);
    EXPECT_EQ(shared.pixels, fresh.pixels) << name;
  }
  int cached = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir / "cache")) ++cached;
  EXPECT_EQ(cached, 2);  // one MIP-mapped copy per conversion
}

TEST(StudioConfigs, ExportPassesAgreeAndSayTheirColourSpace) {
  test::TempDir dir;
  const Clip clip = Clip::open(kDefaultClip);
  const fs::path result = trueUvResult(dir);
  ExportSettings s;
  s.render = checksRender("");
  s.render.lastFrame = 1;
  s.passes = {"stmap", "uv", "albedo", "shading", "matte"};
  runExport(clip, *ColorConfig::builtIn(), result / "uv", s, dir / "builtin", dir / "cache-builtin",
            nullptr);
  const auto aces = acesConfig("studio");
  runExport(clip, *aces, result / "uv", s, dir / "aces", dir / "cache-aces", nullptr);
  for (const char* pass : {"stmap", "uv"}) {
    const fs::path file = dir / "aces" / pass / (std::string(pass) + ".1001.exr");
    const ColorLabel label = readColorLabel(file);
    EXPECT_EQ(label.colorSpace, "Raw") << pass;
    EXPECT_FALSE(label.chromaticities) << pass;
    EXPECT_EQ(readImage(file).pixels,
              readImage(dir / "builtin" / pass / (std::string(pass) + ".1001.exr")).pixels)
        << pass;
  }
  for (const char* pass : {"albedo", "shading", "matte"}) {
    const std::string name = std::string(pass) + ".1001.exr";
    const ColorLabel acesLabel = readColorLabel(dir / "aces" / pass / name);
    EXPECT_EQ(acesLabel.colorSpace, "ACEScg") << pass;
    expectChromaticities(acesLabel, kAp1, pass);
    const ColorLabel builtInLabel = readColorLabel(dir / "builtin" / pass / name);
    EXPECT_EQ(builtInLabel.colorSpace, "Linear Rec.709") << pass;
    expectChromaticities(builtInLabel, kRec709, pass);
    if (std::string(pass) == "shading") continue;  // a ratio: the same in either primaries
    // In Rec.709 primaries, the ACEScg pass is the built-in one.
    Image converted = readImage(dir / "aces" / pass / name);
    aces->convert(converted, "ACEScg", "lin_rec709");
    const Image builtIn = readImage(dir / "builtin" / pass / name);
    const Difference d = difference(clip, 0, builtIn, converted);
    EXPECT_LT(d.mean, 0.05) << pass;
    EXPECT_LT(d.max, 0.5) << pass;
  }
  const ColorLabel uvMap = readColorLabel(result / "uv/000001.exr");
  EXPECT_TRUE(uvMap.colorSpace.empty());  // the copied truth; a fit writes its own maps as data
}

TEST(StudioConfigs, AClipImportedUnderAnAcesConfigRendersWithoutColourOptions) {
  test::TempDir dir;
  const auto aces = acesConfig("cg");
  runImport(kDefaultClip / "frames", dir / "clip", ImportSettings{}, *aces, nullptr);
  fs::copy(kDefaultClip / "masks", dir / "clip/masks", fs::copy_options::recursive);
  EXPECT_EQ(readClipSettings(dir / "clip/clip.json").colorSpace, "color_picking");
  const fs::path result = trueUvResult(dir);
  // As a user would: $OCIO names the config, and no colour option is given.
  const ProgramRun run = runProgram(
      {"env", "OCIO=" WEFT_SHARED_DATA "/ocio/cg-config-v1.0.0_aces-v1.3_ocio-v2.1.ocio",
       WEFT_CLI_PATH, "render", (dir / "clip").string(), "--uv", result.string(), "--texture",
       kChecks.string(), "--frames", "0-1", "--out", (dir / "out/f.####.png").string()},
      true);
  EXPECT_EQ(run.status, 0) << run.output;
  EXPECT_TRUE(fs::exists(dir / "out/f.1002.png"));
}

TEST(StudioConfigs, AForeignNameSaysWhereItCameFromAndOffersTheNearest) {
  test::TempDir dir;
  fs::create_directories(dir / "clip");
  fs::copy(kDefaultClip / "frames", dir / "clip/frames", fs::copy_options::recursive);
  fs::copy(kDefaultClip / "masks", dir / "clip/masks", fs::copy_options::recursive);
  ClipSettings settings;
  settings.colorSpace = "sRGB";  // what clips made before the defaults came from the config say
  writeClipSettings(dir / "clip/clip.json", settings);
  const Clip clip = Clip::open(dir / "clip");
  const fs::path result = trueUvResult(dir);
  const auto aces = acesConfig("studio");
  const auto render = [&] {
    runRender(clip, *aces, result / "uv", checksRender(dir / "out/f.####.png"), dir / "cache",
              nullptr);
  };
  test::expectError(render, "(from clip.json of " + (dir / "clip").string() + ")");
  test::expectError(render, "'sRGB - Texture'");
  RenderSettings s = checksRender(dir / "out/f.####.png");
  s.texture.colorSpace = "srgb texture";  // one step from the alias srgb_texture
  test::expectError(
      [&] { runRender(Clip::open(kDefaultClip), *aces, result / "uv", s, dir / "cache", nullptr); },
      "nearest names: 'srgb_texture' (sRGB - Texture), 'sRGB - Texture'");
}
