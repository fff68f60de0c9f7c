#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "FoldClip.h"
#include "TempDir.h"
#include "clip/Clip.h"
#include "clip/ClipReport.h"
#include "color/ColorConfig.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "io/ImageIO.h"

using namespace weft;
namespace fs = std::filesystem;

namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::vector<std::string>& lines, const std::string& text) {
  for (const auto& line : lines)
    if (line.find(text) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(Clip, ReadsAnImageSequenceClip) {
  test::TempDir dir;
  test::writeFoldClip(dir.path(), {});
  const Clip clip = Clip::open(dir.path());
  EXPECT_EQ(clip.frameCount(), 3);
  EXPECT_EQ(clip.width(), 64);
  EXPECT_EQ(clip.height(), 48);
  EXPECT_FALSE(clip.isVideo());
  EXPECT_EQ(clip.settings().cmPerPixel, 0.5);
  for (int i : {2, 0, 1}) {
    EXPECT_EQ(clip.frame(i).channels, 3);
    const Image normals = clip.normals(i);
    const Image mask = clip.mask(i);
    EXPECT_EQ(mask.channels, 1);
    for (int y = 0; y < clip.height(); ++y)
      for (int x = 0; x < clip.width(); ++x)
        if (mask.at(x, y) >= 0.5f) {
          const float len =
              std::hypot(normals.at(x, y, 0), normals.at(x, y, 1), normals.at(x, y, 2));
          ASSERT_NEAR(len, 1.0f, 2e-3f);  // half-float EXR
        }
    EXPECT_EQ(clip.densePose(i).part.size(), 64u * 48u);
  }
  EXPECT_EQ(clip.forwardFlow(0).channels, 2);
  EXPECT_NEAR(clip.forwardFlow(1).at(10, 10, 0), 2.0f, 0.0f);
  EXPECT_NEAR(clip.backwardFlow(2).at(10, 10, 0), -2.0f, 0.0f);
  EXPECT_FALSE(clip.has(ClipLayer::FlowForward, 2));
  EXPECT_FALSE(clip.has(ClipLayer::Holdout, 0));
  const ClipReport report = inspectClip(clip, *ColorConfig::builtIn());
  EXPECT_TRUE(report.ok()) << report.text();
  EXPECT_TRUE(contains(report.facts, "masks/: 3 of 3 frames"));
  EXPECT_TRUE(contains(report.facts, "0.5 cm"));
}

TEST(Clip, ReadsAVideoClip) {
  test::TempDir dir;
  test::FoldClipOptions options;
  options.video = true;
  options.frames = 6;
  test::writeFoldClip(dir.path(), options);
  const Clip clip = Clip::open(dir.path());
  EXPECT_TRUE(clip.isVideo());
  EXPECT_EQ(clip.frameCount(), 6);
  EXPECT_EQ(clip.width(), 64);
  // The cloth moves 2 px a frame: frame 5 read after frame 1 shows the right content.
  const Image late = clip.frame(5);
  const Image early = clip.frame(1);
  const Image early2 = clip.frame(1);
  EXPECT_EQ(early.pixels, early2.pixels);
  double diff = 0;
  for (size_t i = 0; i < late.pixels.size(); ++i)
    diff += std::abs(late.pixels[i] - early.pixels[i]);
  EXPECT_GT(diff / late.pixels.size(), 0.01);
  EXPECT_TRUE(inspectClip(clip, *ColorConfig::builtIn()).ok());
}

TEST(Clip, FramesOfDifferentSizesAreNamed) {
  test::TempDir dir;
  test::writeFoldClip(dir.path(), {});
  writeImage(dir / "frames/000001.png", Image::make(32, 32, 3));
  const Clip clip = Clip::open(dir.path());
  EXPECT_NE(
      errorOf([&] { clip.frame(1); }).find("000001.png: is 32x32, but the clip's frames are 64x48"),
      std::string::npos);
  const ClipReport report = inspectClip(clip, *ColorConfig::builtIn());
  EXPECT_FALSE(report.ok());
  EXPECT_TRUE(contains(report.problems, "frames/000001.png: is 32x32"));
}

TEST(Clip, AMaskOfTheWrongSizeIsNamed) {
  test::TempDir dir;
  test::writeFoldClip(dir.path(), {});
  writeImage(dir / "masks/000002.png", Image::make(48, 64, 1, 1.0f));
  const Clip clip = Clip::open(dir.path());
  EXPECT_NE(errorOf([&] { clip.mask(2); }).find("masks/000002.png: is 48x64"), std::string::npos);
  EXPECT_TRUE(contains(inspectClip(clip, *ColorConfig::builtIn()).problems, "masks/000002.png"));
}

TEST(Clip, NanNormalsAreNamed) {
  test::TempDir dir;
  test::writeFoldClip(dir.path(), {});
  Image normals = readImage(dir / "normals/000001.exr");
  normals.at(5, 5, 1) = std::numeric_limits<float>::quiet_NaN();
  writeImage(dir / "normals/000001.exr", normals, PixelType::Float);
  const Clip clip = Clip::open(dir.path());
  EXPECT_NE(
      errorOf([&] { clip.normals(1); }).find("normals/000001.exr: 1 normal components are NaN"),
      std::string::npos);
  EXPECT_TRUE(contains(inspectClip(clip, *ColorConfig::builtIn()).problems, "000001.exr"));
}

TEST(Clip, MissingAndUnreadableInputsAreNamed) {
  test::TempDir dir;
  EXPECT_NE(errorOf([&] { Clip::open(dir / "nothing"); }).find("nothing: not a clip folder"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { Clip::open(dir.path()); }).find("no frames"), std::string::npos);

  test::writeFoldClip(dir.path(), {});
  fs::remove(dir / "masks/000001.png");
  writeTextAtomically(dir / "frames/000002.png", "garbage");
  writeImage(dir / "masks/000009.png", Image::make(64, 48, 1));
  const Clip clip = Clip::open(dir.path());
  EXPECT_NE(errorOf([&] { clip.mask(1); }).find("frame 1 has no file in masks/"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { clip.frame(2); }).find("frames/000002.png: cannot read"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { clip.frame(3); }).find("out of range"), std::string::npos);
  const ClipReport report = inspectClip(clip, *ColorConfig::builtIn());
  EXPECT_TRUE(contains(report.problems, "masks/: missing for frames 1")) << report.text();
  EXPECT_TRUE(contains(report.problems, "frames/000002.png")) << report.text();
  EXPECT_TRUE(contains(report.problems, "masks/000009.png: matches no frame")) << report.text();
}

TEST(Clip, AClipWithoutNormalsOrSettingsSaysSo) {
  test::TempDir dir;
  test::writeFoldClip(dir.path(), {});
  fs::remove_all(dir / "normals");
  fs::remove(dir / "clip.json");
  const Clip clip = Clip::open(dir.path());
  EXPECT_FALSE(clip.hasSettingsFile());
  const ClipReport report = inspectClip(clip, *ColorConfig::builtIn());
  EXPECT_TRUE(report.ok());
  EXPECT_TRUE(contains(report.missing, "normals/ (needed for fitting)"));
  EXPECT_TRUE(contains(report.missing, "clip.json"));
}

TEST(Clip, AnUnknownColourSpaceIsAProblem) {
  test::TempDir dir;
  test::writeFoldClip(dir.path(), {});
  writeTextAtomically(dir / "clip.json", R"({"color_space": "ACEScct"})");
  const Clip clip = Clip::open(dir.path());
  EXPECT_TRUE(contains(inspectClip(clip, *ColorConfig::builtIn()).problems, "'ACEScct'"));
}

TEST(Clip, TheBundledDefaultClipIsComplete) {
  const Clip clip = Clip::open(WEFT_DEFAULT_CLIP);
  EXPECT_EQ(clip.frameCount(), 8);
  const ClipReport report = inspectClip(clip, *ColorConfig::builtIn());
  EXPECT_TRUE(report.ok()) << report.text();
  // Everything but the optional flow, which Weft computes (the true flow is under gt/).
  ASSERT_EQ(report.missing.size(), 1u) << report.text();
  EXPECT_NE(report.missing[0].find("flow"), std::string::npos);
  EXPECT_EQ(clip.groundTruthLayers().size(), 5u);
}
