#include <gtest/gtest.h>

#include <cmath>

#include "FoldClip.h"
#include "TempDir.h"
#include "clip/Clip.h"
#include "io/ImageIO.h"
#include "prepare/SurfaceMetric.h"
#include "uvfit/FitJob.h"
#include "uvfit/LocalGlobalSystem.h"

using namespace weft;
namespace fs = std::filesystem;

namespace {

constexpr int kSide = 32, kCrease = 15;  // the crease lies between columns 15 and 16
constexpr float kTilt = 0.7f;            // radians the right facet turns away, over 20 degrees

// Two flat facets meeting along a vertical crease: the left faces the camera, the right is
// turned by kTilt about the vertical.
Image creasedNormals() {
  Image n = Image::make(kSide, kSide, 3);
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      const float a = x > kCrease ? kTilt : 0;
      n.at(x, y, 0) = std::sin(a), n.at(x, y, 2) = std::cos(a);
    }
  return n;
}

// A one-frame fold clip whose garment's normals `change` rewrites, pixel by pixel.
template <typename Change>
Clip oneFrameWithNormals(const fs::path& folder, test::FoldClipOptions options, Change change) {
  options.frames = 1;
  test::writeFoldClip(folder, options);
  const fs::path file = folder / "normals/000000.exr";
  const Image mask = Clip::open(folder).mask(0);
  Image normals = readImage(file);
  for (int y = 0; y < normals.height; ++y)
    for (int x = 0; x < normals.width; ++x)
      if (mask.at(x, y) >= 0.5f) change(x, y, &normals.at(x, y, 0));
  writeImage(file, normals, PixelType::Half);
  return Clip::open(folder);
}

// The same clip as the preparation would leave it: identity proxy, the facets' metric, their
// fold lines, one frame, no flow.
PreparedClip creasedClip() {
  PreparedClip p;
  p.crop.size = kSide;
  PreparedFrame f;
  f.mask = Image::make(kSide, kSide, 1, 1);
  const Image normals = creasedNormals();
  f.metric = clampedSurfaceMetric(normals, NormalConvention{}, f.mask, 0.25);
  f.folds = foldLines(normals, NormalConvention{}, f.mask);
  f.proxy = Image::make(kSide, kSide, 2);
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) f.proxy.at(x, y, 0) = x, f.proxy.at(x, y, 1) = y;
  p.frames.push_back(f);
  return p;
}

// The map's step from (kCrease, y) to (kCrease + 1, y) and from (x, y) to (x + 1, y), after the
// local/global iterations have settled.
struct Steps {
  double acrossCrease, left, right;
};
Steps solvedSteps(double foldHiddenPx) {
  const PreparedClip p = creasedClip();
  FitSettings s = FitSettings::named("local-global");
  s.foldHiddenPx = foldHiddenPx;
  uvfit::LocalGlobalSystem system(s, p, kSide / 2.0, 1);
  uvfit::UvValues x = system.proxy();
  std::vector<uvfit::Matrix2> rotation;
  for (int k = 0; k < 60; ++k) {
    system.rotations(x, rotation);
    system.globalStep(rotation, system.linkOffsets(x), x);
  }
  auto step = [&](int from, int y) {  // every pixel is garment: unknown y * side + x
    return (x.row(y * kSide + from + 1) - x.row(y * kSide + from)).norm();
  };
  const int y = kSide / 2;
  return {step(kCrease, y), step(4, y), step(kSide - 5, y)};
}

}  // namespace

TEST(FoldTest, FoldLinesMarkWhereTheNormalTurnsBeyondTheCreaseAngle) {
  const Image folds =
      foldLines(creasedNormals(), NormalConvention{}, Image::make(kSide, kSide, 1, 1));
  ASSERT_EQ(folds.channels, 2);
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      EXPECT_NEAR(folds.at(x, y, 0), x == kCrease ? kTilt : 0.0f, 1e-5) << x << ", " << y;
      EXPECT_EQ(folds.at(x, y, 1), 0.0f) << x << ", " << y;  // nothing turns downwards
    }
  // A turn under the crease angle is a wrinkle the isometry follows, not a fold line.
  Image gentle = creasedNormals();
  for (int y = 0; y < kSide; ++y)
    for (int x = kCrease + 1; x < kSide; ++x)
      gentle.at(x, y, 0) = std::sin(0.2f), gentle.at(x, y, 2) = std::cos(0.2f);
  const Image none = foldLines(gentle, NormalConvention{}, Image::make(kSide, kSide, 1, 1));
  for (float v : none.pixels) EXPECT_EQ(v, 0.0f);
}

// Off, the map stays continuous across the crease; on, it jumps there by the cloth the fold is
// taken to hide (fold_hidden_px per radian of turn), and each facet keeps its own isometry.
TEST(FoldTest, TheMapJumpsAcrossAFoldLineByWhatItHides) {
  const double right = 1 / std::cos(kTilt);  // the turned facet's arc length per pixel
  const Steps closed = solvedSteps(0), open = solvedSteps(10);
  EXPECT_NEAR(closed.left, 1, 0.02);
  EXPECT_NEAR(closed.right, right, 0.02);
  EXPECT_LT(closed.acrossCrease, right);
  EXPECT_NEAR(open.left, 1, 0.02);
  EXPECT_NEAR(open.right, right, 0.02);
  // What the crease's quads see (between the facets' steps), plus 10 px per radian of its turn.
  EXPECT_GT(closed.acrossCrease, 1.05);
  EXPECT_NEAR(open.acrossCrease, closed.acrossCrease + 10 * kTilt, 0.05);
}

// The result's quality map marks the fold lines (channel 2) on both pixels of each sharp edge.
TEST(FoldTest, TheQualityMapMarksTheFoldLines) {
  test::TempDir dir;
  test::FoldClipOptions options;
  const int crease = options.width / 2;
  const Clip clip = oneFrameWithNormals(dir.path() / "clip", options, [&](int x, int, float* n) {
    const float a = x > crease ? kTilt : 0;
    n[0] = std::sin(a), n[1] = 0, n[2] = std::cos(a);
  });
  const Image mask = clip.mask(0);
  FitSettings settings = FitSettings::named("local-global");
  settings.foldHiddenPx = 10;
  runFit(clip, settings, dir.path() / "fit", false, nullptr);
  const Image quality = readImage(dir.path() / "fit/quality/000000.exr");
  ASSERT_EQ(quality.channels, 4);
  int marked = 0;
  for (int y = 0; y < quality.height; ++y)
    for (int x = 0; x + 1 < quality.width; ++x) {
      const bool onCrease = (x == crease || x == crease + 1) && mask.at(crease, y) >= 0.5f &&
                            mask.at(crease + 1, y) >= 0.5f;
      if (onCrease) {
        EXPECT_NEAR(quality.at(x, y, 2), kTilt, 2e-3) << x << ", " << y;  // stored as half
        ++marked;
      } else {
        EXPECT_EQ(quality.at(x, y, 2), 0.0f) << x << ", " << y;
      }
    }
  EXPECT_GT(marked, 20);
}

// The quality map's fourth channel marks the garment's back: 1 exactly where its normal points
// away from the camera, which the fit does not follow as such.
TEST(FoldTest, TheQualityMapMarksTheClothFacingAway) {
  test::TempDir dir;
  test::FoldClipOptions options;
  const int half = options.width / 2;
  const Clip clip = oneFrameWithNormals(dir.path() / "clip", options, [&](int x, int, float* n) {
    if (x >= half) n[2] *= -1;
  });
  runFit(clip, FitSettings::named("local-global"), dir.path() / "fit", false, nullptr);
  const Image quality = readImage(dir.path() / "fit/quality/000000.exr");
  const Image mask = clip.mask(0);
  ASSERT_EQ(quality.channels, 4);
  int away = 0, facing = 0;
  for (int y = 0; y < quality.height; ++y)
    for (int x = 0; x < quality.width; ++x) {
      const bool back = mask.at(x, y) >= 0.5f && x >= half;
      EXPECT_EQ(quality.at(x, y, 3), back ? 1.0f : 0.0f) << x << ", " << y;
      (back ? away : facing) += mask.at(x, y) >= 0.5f;
    }
  EXPECT_GT(away, 100);
  EXPECT_GT(facing, 100);
}
