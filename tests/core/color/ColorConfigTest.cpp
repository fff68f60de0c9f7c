#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <tuple>

#include "ExpectError.h"
#include "TempDir.h"
#include "color/ColorConfig.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "io/ImageIO.h"

using namespace weft;

namespace {

float srgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

Image allEightBitLevels() {
  Image image = Image::make(256, 1, 3);
  for (int x = 0; x < 256; ++x)
    for (int c = 0; c < 3; ++c) image.at(x, 0, c) = x / 255.0f;
  return image;
}

const char* kMinimalConfig = R"(ocio_profile_version: 2
roles:
  default: plain
  scene_linear: plain
displays:
  monitor:
    - !<View> {name: Plain, colorspace: plain}
colorspaces:
  - !<ColorSpace>
    name: plain
  - !<ColorSpace>
    name: doubled
    to_scene_reference: !<MatrixTransform> {matrix: [0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 1]}
)";

}  // namespace

TEST(ColorConfig, BuiltInSrgbMatchesTheStandardCurve) {
  const auto colors = ColorConfig::builtIn();
  Image image = allEightBitLevels();
  colors->convert(image, "sRGB", colors->linearSpace());
  for (int x = 0; x < 256; ++x) EXPECT_NEAR(image.at(x, 0, 1), srgbToLinear(x / 255.0f), 2e-5) << x;
}

TEST(ColorConfig, SrgbLinearRoundTripIsExactInEightBits) {
  const auto colors = ColorConfig::builtIn();
  Image image = allEightBitLevels();
  colors->convert(image, "sRGB", "Linear Rec.709");
  colors->convert(image, "Linear Rec.709", "sRGB");
  for (int x = 0; x < 256; ++x)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(std::lround(image.at(x, 0, c) * 255.0f), x);
}

// An 8-bit frame converts through the table of its 256 levels to exactly what the per-pixel
// conversion gives, with or without channel mixing (the ACES config's sRGB to ACEScg mixes them)
// and for values that are not 8-bit levels (which take the per-pixel path).
TEST(ColorConfig, EightBitFramesConvertThroughTheTableToTheSameValues) {
  test::TempDir dir;
  // Every level in each channel, the other two channels at other levels; read back from an
  // 8-bit PNG as a frame is.
  Image levels = Image::make(256, 3, 3);
  for (int x = 0; x < 256; ++x)
    for (int y = 0; y < 3; ++y)
      for (int c = 0; c < 3; ++c)
        levels.at(x, y, c) = float((x * (c == y ? 1 : 37 + c)) % 256) / 255;
  writeImage(dir / "levels.png", levels, PixelType::UInt8);
  const Image read = readImage(dir / "levels.png");
  for (float v : read.pixels)
    ASSERT_EQ(v, eightBitLevel(int(std::lround(v * 255))));  // the table's
  Image offLevel = read;
  offLevel.pixels[5] = 0.5f;  // not k / 255
  const auto aces = ColorConfig::load(std::string(WEFT_SHARED_DATA) +
                                      "/ocio/studio-config-v1.0.0_aces-v1.3_ocio-v2.1.ocio");
  for (const auto& [colors, from, to] :
       {std::tuple{ColorConfig::builtIn(), "sRGB", "Linear Rec.709"},
        std::tuple{aces, "sRGB - Texture", "ACEScg"},
        std::tuple{aces, "sRGB - Texture", "Linear Rec.709 (sRGB)"}})
    for (const Image& image : {read, offLevel}) {
      const Image table = colors->convertedEightBit(image, from, to);
      Image perPixel = image;
      colors->convert(perPixel, from, to);
      ASSERT_EQ(table.pixels.size(), perPixel.pixels.size());
      for (size_t i = 0; i < table.pixels.size(); ++i)
        ASSERT_EQ(table.pixels[i], perPixel.pixels[i]) << from << " -> " << to << " sample " << i;
    }
}

TEST(ColorConfig, AlphaIsLeftAlone) {
  const auto colors = ColorConfig::builtIn();
  Image image = Image::make(2, 2, 4, 0.5f);
  colors->convert(image, "sRGB", "Linear Rec.709");
  EXPECT_NEAR(image.at(0, 0, 0), srgbToLinear(0.5f), 1e-5);
  EXPECT_FLOAT_EQ(image.at(0, 0, 3), 0.5f);
}

TEST(ColorConfig, RawAndAliases) {
  const auto colors = ColorConfig::builtIn();
  EXPECT_TRUE(colors->hasColorSpace("linear"));
  EXPECT_TRUE(colors->hasColorSpace("raw"));
  Image image = Image::make(1, 1, 3, 0.5f);
  colors->convert(image, "Raw", "Linear Rec.709");
  EXPECT_FLOAT_EQ(image.at(0, 0), 0.5f);  // data is never converted
}

TEST(ColorConfig, UnknownColourSpaceIsNamed) {
  Image image = Image::make(1, 1, 3);
  try {
    ColorConfig::builtIn()->convert(image, "ACEScg", "sRGB");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'ACEScg' is not in the OCIO config"), std::string::npos);
  }
}

TEST(ColorConfig, DisplayTransformOfLinearGivesSrgb) {
  const auto colors = ColorConfig::builtIn();
  Image image = Image::make(1, 1, 3, srgbToLinear(0.6f));
  colors->toDisplay(image, "Linear Rec.709");
  EXPECT_NEAR(image.at(0, 0), 0.6f, 1e-5);
}

TEST(ColorConfig, UserConfigFileAndEnvironment) {
  test::TempDir dir;
  writeTextAtomically(dir / "config.ocio", kMinimalConfig);
  const auto fromFile = ColorConfig::load((dir / "config.ocio").string());
  EXPECT_EQ(fromFile->source(), (dir / "config.ocio").string());
  EXPECT_EQ(fromFile->colorSpaces(), (std::vector<std::string>{"plain", "doubled"}));
  Image image = Image::make(1, 1, 3, 0.4f);
  fromFile->convert(image, "doubled", "plain");
  EXPECT_FLOAT_EQ(image.at(0, 0), 0.2f);
  // Without a color_picking role, Weft's default for images falls back to the default role.
  EXPECT_EQ(fromFile->spaceOf(color_role::kImages), "plain");

  ::setenv("OCIO", (dir / "config.ocio").c_str(), 1);
  EXPECT_EQ(ColorConfig::load()->source(), (dir / "config.ocio").string());
  ::unsetenv("OCIO");
  EXPECT_EQ(ColorConfig::load()->source(), "built-in");
}

TEST(ColorConfig, BadConfigFilesAreNamed) {
  test::TempDir dir;
  writeTextAtomically(dir / "broken.ocio", "ocio_profile_version: 2\ncolorspaces: [oops\n");
  for (const auto& path : {dir / "broken.ocio", dir / "missing.ocio"}) {
    try {
      ColorConfig::load(path.string());
      FAIL();
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path.filename().string()), std::string::npos);
    }
  }
}

namespace {
std::shared_ptr<const ColorConfig> acesConfig(const std::string& kind) {
  return ColorConfig::load(std::string(WEFT_SHARED_DATA) + "/ocio/" + kind +
                           "-config-v1.0.0_aces-v1.3_ocio-v2.1.ocio");
}

void expectChromaticities(const ColorLabel& label, const std::array<float, 8>& expected) {
  ASSERT_TRUE(label.chromaticities) << label.colorSpace;
  for (int i = 0; i < 8; ++i)
    EXPECT_NEAR((*label.chromaticities)[i], expected[i], 1e-4) << label.colorSpace << " " << i;
}
}  // namespace

TEST(ColorConfig, DefaultRolesNameTheRightSpacesUnderEveryConfig) {
  for (const auto& colors : {ColorConfig::builtIn(), acesConfig("studio"), acesConfig("cg")}) {
    const bool builtIn = colors->source() == "built-in";
    EXPECT_EQ(colors->spaceOf(color_role::kImages), builtIn ? "sRGB" : "sRGB - Texture");
    EXPECT_EQ(colors->spaceOf(color_role::kSceneLinear), builtIn ? "Linear Rec.709" : "ACEScg");
    EXPECT_EQ(colors->spaceOf(color_role::kData), "Raw");
    // The built-in sRGB and the ACES "sRGB - Texture" are the same curve and primaries.
    Image image = allEightBitLevels();
    colors->convert(image, color_role::kImages, builtIn ? "Linear Rec.709" : "lin_rec709");
    for (int x = 0; x < 256; ++x)
      EXPECT_NEAR(image.at(x, 0, 0), srgbToLinear(x / 255.0f), 1e-4) << colors->source() << x;
  }
}

TEST(ColorConfig, AnUnknownNameSaysWhereItCameFromAndTheNearestNames) {
  const auto aces = acesConfig("cg");
  test::expectError([&] { aces->requireColorSpace("sRGB", "--texture-space"); },
                    "colour space 'sRGB' (from --texture-space) is not in the OCIO config");
  test::expectError([&] { aces->requireColorSpace("sRGB", "--texture-space"); },
                    "nearest names: 'sRGB - Texture'");
  test::expectError([&] { aces->requireColorSpace("ACES cg", "clip.json of x"); },
                    "nearest names: 'ACEScg'");
  test::expectError([&] { ColorConfig::builtIn()->requireColorSpace("Linar Rec709", "project p"); },
                    "nearest names: 'Linear Rec.709'");
  EXPECT_NO_THROW(aces->requireColorSpace("acescg", ""));  // OCIO's names ignore case
}

TEST(ColorConfig, NamesListSpacesRolesAndAliases) {
  const auto aces = acesConfig("studio");
  bool role = false, alias = false, space = false;
  for (const ColorName& n : aces->names()) {
    role |=
        n.kind == ColorName::Kind::Role && n.name == "color_picking" && n.space == "sRGB - Texture";
    alias |= n.kind == ColorName::Kind::Alias && n.name == "lin_ap1" && n.space == "ACEScg";
    space |= n.kind == ColorName::Kind::Space && n.name == "ACEScct";
  }
  EXPECT_TRUE(role && alias && space);
  const std::string text = colorNamesText(*aces);
  EXPECT_NE(text.find("color_picking -> sRGB - Texture"), std::string::npos);
  EXPECT_NE(text.find("ACEScg [ACES - ACEScg, lin_ap1]"), std::string::npos);
  EXPECT_NE(text.find("scene-linear working space: ACEScg"), std::string::npos);
}

TEST(ColorConfig, LabelsGiveTheSpaceAndItsPublishedPrimaries) {
  const std::array<float, 8> rec709 = {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f},
                             ap1 = {0.713f, 0.293f, 0.165f,   0.830f,
                                    0.128f, 0.044f, 0.32168f, 0.33767f},
                             ap0 = {0.7347f, 0.2653f, 0.0f,     1.0f,
                                    0.0001f, -0.077f, 0.32168f, 0.33767f},
                             rec2020 = {0.708f, 0.292f, 0.170f,  0.797f,
                                        0.131f, 0.046f, 0.3127f, 0.3290f};
  const auto builtIn = ColorConfig::builtIn();
  expectChromaticities(builtIn->label("scene_linear"), rec709);
  expectChromaticities(builtIn->label("sRGB"), rec709);
  EXPECT_EQ(builtIn->label("linear").colorSpace, "Linear Rec.709");
  const auto aces = acesConfig("studio");
  expectChromaticities(aces->label("ACEScg"), ap1);
  expectChromaticities(aces->label("ACEScct"), ap1);  // a log curve over the same primaries
  expectChromaticities(aces->label("ACES2065-1"), ap0);
  expectChromaticities(aces->label("Linear Rec.2020"), rec2020);
  expectChromaticities(aces->label("color_picking"), rec709);
  EXPECT_EQ(aces->label("color_picking").colorSpace, "sRGB - Texture");
  const ColorLabel data = aces->label("data");
  EXPECT_EQ(data.colorSpace, "Raw");
  EXPECT_FALSE(data.chromaticities);
}

TEST(ColorConfig, ConversionIdsFollowWhatAConversionDoesNotItsNames) {
  const auto builtIn = ColorConfig::builtIn(), aces = acesConfig("cg");
  const std::string a = builtIn->conversionId(color_role::kImages, builtIn->linearSpace());
  EXPECT_EQ(a, ColorConfig::builtIn()->conversionId("sRGB", "Linear Rec.709"));
  EXPECT_NE(a, aces->conversionId(color_role::kImages, aces->linearSpace()));
  EXPECT_NE(a, builtIn->conversionId("Raw", "Linear Rec.709"));
}

TEST(ColorConfig, LabelsAreWrittenIntoAndReadFromExrHeaders) {
  test::TempDir dir;
  const ColorLabel label = acesConfig("cg")->label("ACEScg");
  writeImage(dir / "a.exr", Image::make(2, 2, 3, 0.5f), PixelType::Half, label);
  const ColorLabel back = readColorLabel(dir / "a.exr");
  EXPECT_EQ(back.colorSpace, "ACEScg");
  ASSERT_TRUE(back.chromaticities);
  EXPECT_EQ(*back.chromaticities, *label.chromaticities);
  writeImage(dir / "b.exr", Image::make(2, 2, 3, 0.5f), PixelType::Half);
  EXPECT_TRUE(readColorLabel(dir / "b.exr").colorSpace.empty());
}
