#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "TempDir.h"
#include "color/ColorConfig.h"
#include "common/AtomicFile.h"
#include "common/Error.h"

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
