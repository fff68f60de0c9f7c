#include "clip/PreviewJob.h"

#include <gtest/gtest.h>

#include "FoldClip.h"
#include "TempDir.h"
#include "clip/Clip.h"
#include "color/ColorConfig.h"
#include "common/Error.h"
#include "io/ImageIO.h"
#include "io/VideoReader.h"

using namespace weft;

TEST(PreviewJob, TintsTheGarmentAndLeavesTheRestBitIdentical) {
  test::TempDir dir;
  test::writeFoldClip(dir / "clip", {});
  const Clip clip = Clip::open(dir / "clip");
  PreviewSettings settings;
  settings.output = (dir / "out/p.####.png").string();
  std::vector<double> fractions;
  runPreview(clip, *ColorConfig::builtIn(), settings, [&](double f, const std::string&) {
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

TEST(PreviewJob, WritesAVideoAndCanBeCancelled) {
  test::TempDir dir;
  test::writeFoldClip(dir / "clip", {});
  const Clip clip = Clip::open(dir / "clip");
  PreviewSettings settings;
  settings.layer = "normals";
  settings.output = (dir / "p.mp4").string();
  runPreview(clip, *ColorConfig::builtIn(), settings, nullptr);
  EXPECT_EQ(VideoReader(dir / "p.mp4").frameCount(), 3);

  settings.output = (dir / "cancelled.mp4").string();
  EXPECT_THROW(runPreview(clip, *ColorConfig::builtIn(), settings,
                          [](double f, const std::string&) { return f < 0.3; }),
               Cancelled);
  EXPECT_FALSE(std::filesystem::exists(dir / "cancelled.mp4"));

  settings.layer = "sparkles";
  settings.output = (dir / "bad.mp4").string();
  EXPECT_THROW(runPreview(clip, *ColorConfig::builtIn(), settings, nullptr), Error);
  settings.layer = "mask";
  settings.lastFrame = 7;
  EXPECT_THROW(runPreview(clip, *ColorConfig::builtIn(), settings, nullptr), Error);
}
