#include <gtest/gtest.h>

#include "ExpectError.h"
#include "FoldClip.h"
#include "TempDir.h"
#include "clip/Clip.h"
#include "clip/LayerOverlay.h"
#include "clip/UvMap.h"
#include "color/ColorConfig.h"
#include "common/Error.h"
#include "io/ImageIO.h"
#include "io/VideoReader.h"

using namespace weft;

TEST(PreviewJob, TintsTheGarmentAndLeavesTheRestBitIdentical) {
  test::TempDir dir;
  test::writeFoldClip(dir / "clip", {});
  const Clip clip = Clip::open(dir / "clip");
  OverlaySettings settings;
  settings.output = (dir / "out/p.####.png").string();
  std::vector<double> fractions;
  runOverlay(clip, *ColorConfig::builtIn(), settings, [&](double f, const std::string&) {
    fractions.push_back(f);
    return true;
  });
  ASSERT_FALSE(fractions.empty());
  EXPECT_DOUBLE_EQ(fractions.back(), 1.0);
  const Image out = readImage(dir / "out/p.1002.png");
  const Image in = clip.frame(1);
  const Image mask = clip.mask(1);
  int changed = 0, garment = 0;
  for (int y = 0; y < in.height; ++y)
    for (int x = 0; x < in.width; ++x) {
      const bool inside = mask.at(x, y) >= 0.5f;
      garment += inside;
      for (int c = 0; c < 3 && !inside; ++c) {
        ASSERT_FLOAT_EQ(out.at(x, y, c), in.at(x, y, c)) << x << "," << y;
      }
      if (inside && std::abs(out.at(x, y, 0) - in.at(x, y, 0)) > 0.05f) ++changed;
    }
  EXPECT_GT(changed, garment / 2);
}

// The facing-away layer needs no fit: it washes in orange the garment's pixels whose normal
// points away from the camera, in the clip's convention, and leaves every other pixel as it is.
TEST(PreviewJob, TheFacingAwayLayerMarksTheGarmentsBack) {
  test::TempDir dir;
  test::writeFoldClip(dir / "clip", {});
  {
    const Clip clip = Clip::open(dir / "clip");
    Image normals = clip.normals(0);
    for (int y = 0; y < normals.height; ++y)
      for (int x = normals.width / 2; x < normals.width; ++x) normals.at(x, y, 2) *= -1;
    writeImage(dir / "clip/normals/000000.exr", normals, PixelType::Half);
  }
  const Clip clip = Clip::open(dir / "clip");
  const auto colors = ColorConfig::builtIn();
  const Image plain = overlayFrame(clip, *colors, 0, OverlayLayer::None, 1.0f);
  const Image shown = overlayFrame(clip, *colors, 0, OverlayLayer::FacingAway, 1.0f);
  const Image mask = clip.mask(0);
  int back = 0, front = 0;
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x) {
      const bool away = mask.at(x, y) >= 0.5f && x >= mask.width / 2;
      if (away) {
        ++back;
        EXPECT_GT(shown.at(x, y, 0), 0.9f) << x << "," << y;
        EXPECT_LT(shown.at(x, y, 2), 0.2f) << x << "," << y;
      } else {
        front += mask.at(x, y) >= 0.5f;
        for (int c = 0; c < 3; ++c) ASSERT_FLOAT_EQ(shown.at(x, y, c), plain.at(x, y, c));
      }
    }
  EXPECT_GT(back, 50);
  EXPECT_GT(front, 50);
  // A clip whose normals are stored with z away from the camera sees the other half as its back.
  ClipSettings flipped = clip.settings();
  flipped.normals.zTowardsCamera = false;
  EXPECT_TRUE(flipped.normals.facesAway(0.5f));
  EXPECT_FALSE(clip.settings().normals.facesAway(0.5f));
  EXPECT_FALSE(clip.settings().normals.facesAway(0.0f));  // no normal: not its back
}

// The holdout layer tints what the holdout covers (in its own hue), nothing else.
TEST(PreviewJob, TheHoldoutLayerTintsOnlyTheHoldout) {
  test::TempDir dir;
  test::writeFoldClip(dir / "clip", {});
  Image holdout = Image::make(64, 48, 1);
  for (int y = 10; y < 20; ++y)
    for (int x = 20; x < 30; ++x) holdout.at(x, y) = 1;
  writeImage(dir / "clip/holdout/000000.png", holdout, PixelType::UInt8);
  const Clip clip = Clip::open(dir / "clip");
  OverlaySettings settings;
  settings.output = (dir / "out/p.####.png").string();
  settings.layer = OverlayLayer::Holdout;
  settings.lastFrame = 0;
  runOverlay(clip, *ColorConfig::builtIn(), settings, nullptr);
  const Image out = readImage(dir / "out/p.1001.png"), in = clip.frame(0);
  for (int y = 0; y < in.height; ++y)
    for (int x = 0; x < in.width; ++x) {
      const bool held = holdout.at(x, y) > 0;
      const float change =
          std::abs(out.at(x, y, 1) - in.at(x, y, 1)) + std::abs(out.at(x, y, 2) - in.at(x, y, 2));
      if (held)
        EXPECT_GT(change, 0.05f) << x << "," << y;
      else
        ASSERT_FLOAT_EQ(change, 0.0f) << x << "," << y;
    }
}

TEST(PreviewJob, WritesAVideoAndCanBeCancelled) {
  test::TempDir dir;
  test::writeFoldClip(dir / "clip", {});
  const Clip clip = Clip::open(dir / "clip");
  OverlaySettings settings;
  settings.layer = OverlayLayer::Normals;
  settings.output = (dir / "p.mp4").string();
  runOverlay(clip, *ColorConfig::builtIn(), settings, nullptr);
  EXPECT_EQ(VideoReader(dir / "p.mp4").frameCount(), 3);

  settings.output = (dir / "cancelled.mp4").string();
  EXPECT_THROW(runOverlay(clip, *ColorConfig::builtIn(), settings,
                          [](double f, const std::string&) { return f < 0.3; }),
               Cancelled);
  EXPECT_FALSE(std::filesystem::exists(dir / "cancelled.mp4"));

  test::expectError([] { parseEnum<OverlayLayer>("sparkles"); },
                    "preview layer 'sparkles' is unknown (use none, mask, holdout, normals, "
                    "facing-away, uv-grid, uv-colours, fit-quality or fold-lines)");
  settings.output = (dir / "bad.mp4").string();
  settings.layer = OverlayLayer::Mask;
  settings.lastFrame = 7;
  EXPECT_THROW(runOverlay(clip, *ColorConfig::builtIn(), settings, nullptr), Error);
}

// UV as colours runs red along u and green along v over the garment; the quality map turns a
// large residual red and none green; pixels without a map keep the frame.
TEST(PreviewJob, UvColoursAndFitQualityColourTheGarmentByTheirMaps) {
  test::TempDir dir;
  test::writeFoldClip(dir / "clip", {});
  const Clip clip = Clip::open(dir / "clip");
  const auto colors = ColorConfig::builtIn();
  const std::vector<UvMap> maps = identityUvMaps(clip);
  const Image& uv = maps[0];
  const Image plain = overlayFrame(clip, *colors, 0, OverlayLayer::None, 1.0f);
  const Image colours =
      overlayFrame(clip, *colors, 0, OverlayLayer::UvColours, 1.0f, OverlayMaps{&uv});
  // The garment's widest row, its ends.
  int left = -1, right = -1, y0 = -1;
  for (int y = 0; y < uv.height; ++y) {
    int first = -1, last = -1;
    for (int x = 0; x < uv.width; ++x)
      if (uv.at(x, y, 3) > 0.5f) {
        if (first < 0) first = x;
        last = x;
      }
    if (first >= 0 && last - first > right - left) left = first, right = last, y0 = y;
  }
  ASSERT_GE(y0, 0);
  EXPECT_GT(colours.at(right, y0, 0), colours.at(left, y0, 0) + 0.3f);  // red grows with u
  Image quality = Image::make(uv.width, uv.height, 2);
  quality.at(left, y0, 0) = 2.0f;    // far from isometric: red
  quality.at(right, y0, 0) = 0.01f;  // nearly isometric: green
  const Image shown = overlayFrame(clip, *colors, 0, OverlayLayer::FitQuality, 1.0f,
                                   OverlayMaps{nullptr, &quality});
  EXPECT_GT(shown.at(left, y0, 0), 0.9f);
  EXPECT_LT(shown.at(left, y0, 1), 0.1f);
  EXPECT_GT(shown.at(right, y0, 1), 0.9f);
  for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(shown.at(0, 0, c), plain.at(0, 0, c));
  EXPECT_THROW(overlayFrame(clip, *colors, 0, OverlayLayer::FitQuality, 1.0f), Error);
  // Fold lines (the quality map's third channel) in magenta; a quality map of an older fit,
  // without that channel, is refused by name.
  EXPECT_THROW(
      overlayFrame(clip, *colors, 0, OverlayLayer::FoldLines, 1.0f, OverlayMaps{nullptr, &quality}),
      Error);
  Image folds = Image::make(uv.width, uv.height, 3);
  folds.at(left, y0, 2) = 0.6f;
  const Image lines =
      overlayFrame(clip, *colors, 0, OverlayLayer::FoldLines, 1.0f, OverlayMaps{nullptr, &folds});
  EXPECT_GT(lines.at(left, y0, 0), 0.9f);
  EXPECT_LT(lines.at(left, y0, 1), 0.2f);
  EXPECT_GT(lines.at(left, y0, 2), 0.8f);
  for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(lines.at(right, y0, c), plain.at(right, y0, c));
  // A wider grid draws fewer line pixels.
  int fine = 0, coarse = 0;
  const Image a =
      overlayFrame(clip, *colors, 0, OverlayLayer::UvGrid, 1.0f, OverlayMaps{&uv, nullptr, 4});
  const Image b =
      overlayFrame(clip, *colors, 0, OverlayLayer::UvGrid, 1.0f, OverlayMaps{&uv, nullptr, 16});
  for (int y = 0; y < uv.height; ++y)
    for (int x = 0; x < uv.width; ++x) {
      fine += std::abs(a.at(x, y, 2) - plain.at(x, y, 2)) > 0.02f;
      coarse += std::abs(b.at(x, y, 2) - plain.at(x, y, 2)) > 0.02f;
    }
  EXPECT_GT(fine, coarse * 2) << fine << " " << coarse;
}
