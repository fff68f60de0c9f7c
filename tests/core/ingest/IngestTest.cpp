#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "ExpectError.h"
#include "TempDir.h"
#include "clip/Clip.h"
#include "common/AtomicFile.h"
#include "eval/Evaluator.h"
#include "ingest/Import.h"
#include "ingest/MaskJob.h"
#include "ingest/Masks.h"
#include "ingest/Normals.h"
#include "io/DensePose.h"
#include "io/FrameWriter.h"
#include "io/ImageIO.h"
#include "io/VideoReader.h"
#include "prepare/DensePoseProxy.h"
#include "retexture/RenderJob.h"
#include "uvfit/FitJob.h"

using namespace weft;
namespace fs = std::filesystem;

namespace {

// A disk of radius r at the image's centre.
Image disk(int w, int h, double r) {
  Image m = Image::make(w, h, 1);
  m.storedType = PixelType::UInt8;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      m.at(x, y) = std::hypot(x + 0.5 - w / 2.0, y + 0.5 - h / 2.0) <= r ? 1.0f : 0.0f;
  return m;
}

size_t count(const Image& mask) {
  size_t n = 0;
  for (float v : mask.pixels) n += v >= 0.5f;
  return n;
}

// Normals of a hemisphere over the disk (x right, y up, z towards the camera), stored as [0,1].
Image hemisphere(int w, int h, double r, bool flipX) {
  Image n = Image::make(w, h, 3);
  n.storedType = PixelType::UInt16;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double dx = (x + 0.5 - w / 2.0) / r, dy = -(y + 0.5 - h / 2.0) / r,
                   d2 = dx * dx + dy * dy;
      const double v[3] = {flipX ? -dx : dx, dy, d2 < 1 ? std::sqrt(1 - d2) : 0};
      for (int c = 0; c < 3; ++c) n.at(x, y, c) = static_cast<float>(0.5 * v[c] + 0.5);
    }
  return n;
}

// A clip of `frames` flat frames of w x h, each with the disk mask.
fs::path makeClip(const test::TempDir& dir, int frames, int w, int h) {
  const fs::path source = dir / "source";
  for (int t = 0; t < frames; ++t)
    writeImage(source / ("f." + std::to_string(100 + t) + ".png"),
               Image::make(w, h, 3, 0.2f + 0.1f * t), PixelType::UInt8);
  runImport((source / "f.###.png").string(), dir / "clip", {}, *ColorConfig::builtIn(), nullptr);
  for (int t = 0; t < frames; ++t)
    writeImage(dir / "masks-src" / (std::to_string(t) + ".png"), disk(w, h, w / 3.0),
               PixelType::UInt8);
  ImportSettings masks;
  masks.layer = ImportLayer::Masks;
  runImport(dir / "masks-src", dir / "clip", masks, *ColorConfig::builtIn(), nullptr);
  return dir / "clip";
}

}  // namespace

TEST(Import, AVideoPanelEveryOtherFrameWithItsFpsAndSound) {
  test::TempDir dir;
  // A 2x2 grid video as some tools write them: the top-right quarter is the picture we want.
  {
    FrameWriter video((dir / "grid.mp4").string(), 64, 48, 24.0);
    for (int t = 0; t < 10; ++t) {
      Image f = Image::make(64, 48, 3, 0.1f);
      for (int y = 0; y < 24; ++y)
        for (int x = 32; x < 64; ++x)
          for (int c = 0; c < 3; ++c)
            f.at(x, y, c) = 0.3f + 0.05f * t;  // grey: no YUV matrix question
      video.write(f);
    }
    video.close();
  }
  ImportSettings s;
  s.crop = {32, 0, 32, 24};
  s.step = 2;
  s.start = 1;
  const ImportReport report =
      runImport(dir / "grid.mp4", dir / "clip", s, *ColorConfig::builtIn(), nullptr);
  EXPECT_EQ(report.frames, 5);
  const Clip clip = Clip::open(dir / "clip");
  EXPECT_EQ(clip.frameCount(), 5);
  EXPECT_EQ(clip.width(), 32);
  EXPECT_EQ(clip.height(), 24);
  EXPECT_NEAR(clip.settings().fps, 12.0, 1e-9);
  EXPECT_NE(clip.settings().audio.file.find("grid.mp4"), std::string::npos);
  EXPECT_NEAR(clip.settings().audio.startSeconds, 1 / 24.0, 1e-9);
  // Frame k is source frame 1 + 2k: its level says which (lossy codec: a few levels off).
  for (int k = 0; k < 5; ++k)
    EXPECT_NEAR(clip.frame(k).at(16, 12, 1), 0.3f + 0.05f * (1 + 2 * k), 0.03f) << k;
  test::expectError(
      [&] { runImport(dir / "grid.mp4", dir / "clip", s, *ColorConfig::builtIn(), nullptr); },
      "already has frames");
  s.crop = {40, 0, 32, 24};
  test::expectError(
      [&] { runImport(dir / "grid.mp4", dir / "other", s, *ColorConfig::builtIn(), nullptr); },
      "does not fit");
}

TEST(Import, ImagesFolderAndSequenceWithMaxSize) {
  test::TempDir dir;
  for (int t = 0; t < 3; ++t)
    writeImage(dir / "seq" / ("shot." + std::to_string(1001 + t) + ".png"),
               Image::make(80, 40, 3, 0.1f * t), PixelType::UInt8);
  writeImage(dir / "seq" / "notes.png", Image::make(10, 10, 3),
             PixelType::UInt8);  // not part of the pattern
  ImportSettings s;
  s.maxSize = 40;
  EXPECT_EQ(runImport((dir / "seq/shot.####.png").string(), dir / "a", s, *ColorConfig::builtIn(),
                      nullptr)
                .frames,
            3);
  const Clip a = Clip::open(dir / "a");
  EXPECT_EQ(a.width(), 40);
  EXPECT_EQ(a.height(), 20);
  EXPECT_NEAR(a.frame(2).at(5, 5, 0), 0.2f, 0.01f);  // in number order
  // A folder with a picture of another size is refused, naming it.
  test::expectError(
      [&] { runImport(dir / "seq", dir / "b", {}, *ColorConfig::builtIn(), nullptr); },
      "notes.png");
  test::expectError(
      [&] { runImport(dir / "nothing-here.png", dir / "c", {}, *ColorConfig::builtIn(), nullptr); },
      "nothing-here.png");
}

TEST(Import, LayersMustFitTheFrames) {
  test::TempDir dir;
  const fs::path clip = makeClip(dir, 2, 64, 48);
  ImportSettings masks;
  masks.layer = ImportLayer::Masks;
  // Same aspect, half the size: resized, with a warning naming the file.
  for (int t = 0; t < 2; ++t)
    writeImage(dir / "half" / (std::to_string(t) + ".png"), disk(32, 24, 10), PixelType::UInt8);
  const ImportReport report =
      runImport(dir / "half", clip, masks, *ColorConfig::builtIn(), nullptr);
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_NE(report.warnings[0].find("resized"), std::string::npos);
  EXPECT_NEAR(double(count(Clip::open(clip).mask(0))), 3.14159 * 20 * 20, 60);
  // Another aspect ratio, or another number of frames: refused, naming the file.
  for (int t = 0; t < 2; ++t)
    writeImage(dir / "square" / (std::to_string(t) + ".png"), disk(48, 48, 10), PixelType::UInt8);
  test::expectError(
      [&] { runImport(dir / "square", clip, masks, *ColorConfig::builtIn(), nullptr); },
      "square/0.png");
  test::expectError(
      [&] { runImport(dir / "half/0.png", clip, masks, *ColorConfig::builtIn(), nullptr); },
      "the clip has 2");
  // An IUV with part indices above 24.
  Image iuv = Image::make(64, 48, 3);
  for (int x = 0; x < 64; ++x) iuv.at(x, 10, 0) = iuv.at(x, 10, 2) = 30 / 255.0f;  // no layout fits
  writeImage(dir / "iuv" / "0.png", iuv, PixelType::UInt8);
  writeImage(dir / "iuv" / "1.png", iuv, PixelType::UInt8);
  ImportSettings dp;
  dp.layer = ImportLayer::DensePose;
  test::expectError([&] { runImport(dir / "iuv", clip, dp, *ColorConfig::builtIn(), nullptr); },
                    "iuv/0.png");
}

TEST(Masks, FromParsingLabelMapsByName) {
  // Label ids 0 (background), 6 (LIP dress) and 5 (LIP upper-clothes) in palette colours and as
  // grey.
  Image colour = Image::make(3, 1, 3), grey = Image::make(3, 1, 1);
  const int ids[3] = {0, 6, 5};
  const float palette[7][3] = {{0, 0, 0},   {128, 0, 0},   {0, 128, 0},  {128, 128, 0},
                               {0, 0, 128}, {128, 0, 128}, {0, 128, 128}};
  for (int x = 0; x < 3; ++x) {
    for (int c = 0; c < 3; ++c) colour.at(x, 0, c) = palette[ids[x]][c] / 255.0f;
    grey.at(x, 0) = ids[x] / 255.0f;
  }
  const std::vector<int> dress = parsingLabelIds("lip", {"dress"});
  ASSERT_EQ(dress, std::vector<int>{6});
  for (const Image* map : {&colour, &grey}) {
    const Image m = maskFromLabels(*map, dress, "map.png");
    EXPECT_EQ(m.pixels, (std::vector<float>{0, 1, 0}));
  }
  EXPECT_EQ(parsingLabelIds("atr", {"upper-clothes", "skirt"}), (std::vector<int>{4, 5}));
  test::expectError([] { parsingLabelIds("lip", {"cape"}); }, "upper-clothes");
  colour.at(0, 0, 0) = 0.3f;  // not a palette colour: a JPEG'd or photographic picture
  test::expectError([&] { maskFromLabels(colour, dress, "map.png"); }, "map.png");
}

TEST(Masks, CleanUpScreenKeyAndGrabCut) {
  // A disk with a hole and a separate speck.
  Image m = disk(64, 64, 20);
  for (int y = 30; y < 34; ++y)
    for (int x = 30; x < 34; ++x) m.at(x, y) = 0;
  m.at(2, 2) = 1;
  MaskCleanup fill;
  fill.fillHoles = true;
  fill.largestOnly = true;
  const Image clean = cleanMask(m, fill);
  EXPECT_EQ(clean.at(31, 31), 1.0f);
  EXPECT_EQ(clean.at(2, 2), 0.0f);
  MaskCleanup grow;
  grow.grow = 3;
  EXPECT_GT(count(cleanMask(clean, grow)), count(clean) + 300);
  MaskCleanup feather;
  feather.feather = 4;
  const Image soft = cleanMask(clean, feather);
  EXPECT_GT(soft.at(32, 32 - 19), 0.0f);
  EXPECT_LT(soft.at(32, 32 - 19), 1.0f);

  // A red disk on a green screen: the key gives the disk.
  Image frame = Image::make(64, 64, 3);
  const Image truth = disk(64, 64, 20);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const bool in = truth.at(x, y) > 0.5f;
      frame.at(x, y, 0) = in ? 0.8f : 0.1f;
      frame.at(x, y, 1) = in ? 0.3f : 0.8f;
      frame.at(x, y, 2) = in ? 0.2f : 0.1f;
    }
  EXPECT_EQ(maskFromScreen(frame, "green").pixels, truth.pixels);
  // GrabCut from a too-small hint finds the disk's edge.
  const Image hint = disk(64, 64, 15);
  const Image cut = grabCutMask(frame, {0, 0, 64, 64}, &hint);
  size_t wrong = 0;
  for (size_t p = 0; p < cut.pixels.size(); ++p)
    wrong += (cut.pixels[p] > 0.5f) != (truth.pixels[p] > 0.5f);
  EXPECT_LT(wrong, 20u);
}

TEST(Masks, FromDensePosePartsIntersected) {
  test::TempDir dir;
  const fs::path clip = makeClip(dir, 1, 64, 48);
  DensePoseIuv iuv;
  iuv.width = 64, iuv.height = 48;
  iuv.part.assign(64 * 48, 0), iuv.u.assign(64 * 48, 0.5f), iuv.v.assign(64 * 48, 0.5f);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      iuv.part[iuv.index(x, y)] = x < 32 ? 2 : 23;  // torso left, head right
  writeDensePose(clip / "densepose" / frameFileName(0, ".png"), iuv);
  MaskSettings s;
  s.parts = {"torso"};
  s.intersect = true;
  runMaskEdit(Clip::open(clip), s, nullptr);
  const Image m = Clip::open(clip).mask(0);
  EXPECT_EQ(m.at(20, 24), 1.0f);  // torso, inside the disk
  EXPECT_EQ(m.at(40, 24), 0.0f);  // head
  EXPECT_EQ(m.at(2, 2), 0.0f);    // torso, outside the disk
  s.parts = {"wings"};
  test::expectError([&] { runMaskEdit(Clip::open(clip), s, nullptr); }, "wings");
}

// A bare arm the colour of the shirt beside it: GrabCut alone takes both, DensePose's arm as
// sure background keeps the shirt only; any other source's mask loses the arm too.
TEST(Masks, ExcludedPartsAreNeverGarment) {
  test::TempDir dir;
  const fs::path clip = makeClip(dir, 1, 64, 48);
  Image frame = Image::make(64, 48, 3);
  DensePoseIuv iuv;
  iuv.width = 64, iuv.height = 48;
  iuv.part.assign(64 * 48, 0), iuv.u.assign(64 * 48, 0.5f), iuv.v.assign(64 * 48, 0.5f);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      const bool shirt = x >= 8 && x < 30 && y >= 8 && y < 40,
                 arm = x >= 34 && x < 56 && y >= 8 && y < 40;
      frame.at(x, y, 0) = shirt || arm ? 0.8f : 0.1f;
      frame.at(x, y, 1) = shirt || arm ? 0.3f : 0.8f;
      frame.at(x, y, 2) = 0.2f;
      iuv.part[iuv.index(x, y)] = shirt ? 2 : arm ? 15 : 0;
    }
  writeImage(Clip::open(clip).framePath(0), frame, PixelType::UInt8);
  writeDensePose(clip / "densepose" / frameFileName(0, ".png"), iuv);
  MaskSettings s;
  s.grabCut = {2, 2, 60, 44};
  runMaskEdit(Clip::open(clip), s, nullptr);
  EXPECT_EQ(Clip::open(clip).mask(0).at(45, 24), 1.0f)
      << "without the exclusion GrabCut takes the arm";
  s.excludeParts = {"upper-arms"};
  runMaskEdit(Clip::open(clip), s, nullptr);
  Image m = Clip::open(clip).mask(0);
  EXPECT_EQ(m.at(18, 24), 1.0f);  // shirt
  EXPECT_EQ(m.at(45, 24), 0.0f);  // arm
  EXPECT_EQ(m.at(4, 4), 0.0f);    // background
  MaskSettings parts;             // DensePose's own parts, the arm taken out again
  parts.parts = {"torso", "upper-arms"};
  parts.excludeParts = {"upper-arms"};
  runMaskEdit(Clip::open(clip), parts, nullptr);
  m = Clip::open(clip).mask(0);
  EXPECT_EQ(m.at(18, 24), 1.0f);
  EXPECT_EQ(m.at(45, 24), 0.0f);
  parts.excludeParts = {"tail"};
  test::expectError([&] { runMaskEdit(Clip::open(clip), parts, nullptr); }, "tail");
}

TEST(Masks, PropagateFromKeyframesAlongTheFlow) {
  // A textured disk moving 3 px right per frame over a textured background; keyframe 0 is painted
  // exactly, keyframe 7 with a notch on purpose (it must stay as painted).
  test::TempDir dir;
  const int w = 96, h = 64, frames = 8;
  for (int t = 0; t < frames; ++t) {
    Image f = Image::make(w, h, 3);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double dx = x - (30 + 3 * t), dy = y - 32;
        const bool in = dx * dx + dy * dy <= 15 * 15;
        const float tex = 0.1f * float(((x + (in ? 0 : 3 * t)) / 4 + y / 4) % 2);
        f.at(x, y, 0) = in ? 0.8f + tex : 0.2f + tex;
        f.at(x, y, 1) = in ? 0.3f : 0.5f + tex;
        f.at(x, y, 2) = in ? 0.2f + tex : 0.6f;
      }
    writeImage(dir / "src" / (std::to_string(t) + ".png"), f, PixelType::UInt8);
  }
  runImport(dir / "src", dir / "clip", {}, *ColorConfig::builtIn(), nullptr);
  auto truth = [&](int t, double r) {
    Image m = Image::make(w, h, 1);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        m.at(x, y) = std::hypot(x - (30 + 3 * t), y - 32.0) <= r ? 1.0f : 0.0f;
    return m;
  };
  Image key7 = truth(7, 15);
  for (int y = 30; y < 34; ++y)
    for (int x = 37; x < 41; ++x) key7.at(x, y) = 0;
  for (const std::string method : {"snapcut", "grabcut"}) {
    fs::remove_all(dir / "clip/masks");
    writeImage(dir / "clip/masks" / frameFileName(0, ".png"), truth(0, 15), PixelType::UInt8);
    writeImage(dir / "clip/masks" / frameFileName(7, ".png"), key7, PixelType::UInt8);
    MaskSettings s;
    s.propagateFrom = {0, 7};
    s.propagation = method;
    runMaskEdit(Clip::open(dir / "clip"), s, nullptr);
    const Clip clip = Clip::open(dir / "clip");
    EXPECT_EQ(clip.mask(7).pixels, key7.pixels) << method;
    for (int t : {1, 3, 5}) {
      const Image m = clip.mask(t), want = truth(t, 15);
      size_t both = 0, either = 0;
      for (size_t p = 0; p < m.pixels.size(); ++p)
        both += m.pixels[p] > 0.5f && want.pixels[p] > 0.5f,
            either += m.pixels[p] > 0.5f || want.pixels[p] > 0.5f;
      EXPECT_GT(double(both) / either, method == "snapcut" ? 0.95 : 0.9)
          << method << ", frame " << t;
    }
  }
  MaskSettings unknown;
  unknown.propagateFrom = {0};
  unknown.propagation = "magic";
  test::expectError([&] { runMaskEdit(Clip::open(dir / "clip"), unknown, nullptr); }, "magic");
}

TEST(Normals, ConventionsAreDecodedAndCheckedOnTheData) {
  const Image mask = disk(64, 64, 24);
  std::vector<std::string> warnings;
  const Image right = decodeNormals(hemisphere(64, 64, 24, false), {}, &mask, "n.png", warnings);
  EXPECT_TRUE(warnings.empty());
  EXPECT_TRUE(checkNormalConvention(right, mask, "n.png").empty());
  EXPECT_NEAR(right.at(32 + 12, 32, 0), 0.5f, 0.05f);  // half way to the right edge: x = 0.5
  // Stored with x pointing left: the check names the frame and the axis; --flip-x repairs it.
  const auto flipped = checkNormalConvention(
      decodeNormals(hemisphere(64, 64, 24, true), {}, &mask, "n.png", warnings), mask, "n.png");
  ASSERT_EQ(flipped.size(), 1u);
  EXPECT_NE(flipped[0].find("n.png"), std::string::npos);
  EXPECT_NE(flipped[0].find("flip-x"), std::string::npos);
  NormalEncoding flipX;
  flipX.flipX = true;
  EXPECT_TRUE(checkNormalConvention(
                  decodeNormals(hemisphere(64, 64, 24, true), flipX, &mask, "n.png", warnings),
                  mask, "n.png")
                  .empty());
  NormalEncoding flipZ;
  flipZ.flipZ = true;
  const auto away = checkNormalConvention(
      decodeNormals(hemisphere(64, 64, 24, false), flipZ, &mask, "n.png", warnings), mask, "n.png");
  ASSERT_FALSE(away.empty());
  EXPECT_NE(away[0].find("flip-z"), std::string::npos);

  // A few zero vectors are filled (and reported); many, or NaN, are an error naming the file.
  Image holes = hemisphere(64, 64, 24, false);
  for (int x = 30; x < 34; ++x)
    for (int c = 0; c < 3; ++c) holes.at(x, 32, c) = 0.5f;  // decodes to (0, 0, 0)
  warnings.clear();
  const Image filled = decodeNormals(holes, {}, &mask, "holes.png", warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_GT(filled.at(31, 32, 2), 0.9f);
  Image nan = hemisphere(64, 64, 24, false);
  nan.storedType = PixelType::Float;
  for (int y = 0; y < 64; ++y) nan.at(y, y, 0) = NAN, nan.at(63 - y, y, 1) = NAN;
  for (int y = 20; y < 44; ++y)
    for (int x = 20; x < 44; ++x) nan.at(x, y, 2) = NAN;
  test::expectError([&] { decodeNormals(nan, {}, &mask, "nan.exr", warnings); }, "nan.exr");
}

TEST(Import, AVideoThatBreaksPartWayNamesTheFrame) {
  test::TempDir dir;
  {
    FrameWriter video((dir / "take.avi").string(), 64, 48, 24.0);
    for (int t = 0; t < 40; ++t) video.write(Image::make(64, 48, 3, 0.02f * t));
    video.close();
  }
  // Cut the file in half: the header still promises 40 frames.
  const auto size = fs::file_size(dir / "take.avi");
  fs::resize_file(dir / "take.avi", size / 2);
  try {
    runImport(dir / "take.avi", dir / "clip", {}, *ColorConfig::builtIn(), nullptr);
    FAIL() << "a broken video imported";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("take.avi"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "clip/frames")) << "no half-imported frames left under their name";
}

// The real-photo check on HDNet's TikTok sample (skipped where ../shared/data is absent): imported
// as an artist would, fitted briefly, its geometric error at most 0.3x the DensePose proxy's.
TEST(RealPhoto, HdnetSampleFitsWellBelowItsProxy) {
  const fs::path dir = fs::path(WEFT_SHARED_DATA) / "real/hdnet_tiktok";
  if (!fs::exists(dir / "0043_img.png")) GTEST_SKIP() << "no " << dir;
  test::TempDir work;
  const fs::path clipFolder = work / "clip";
  runImport(dir / "0043_img.png", clipFolder, {}, *ColorConfig::builtIn(), nullptr);
  ImportSettings layer;
  layer.layer = ImportLayer::Masks;
  runImport(dir / "0043_mask.png", clipFolder, layer, *ColorConfig::builtIn(), nullptr);
  layer.layer = ImportLayer::DensePose;
  runImport(dir / "0043_dp.png", clipFolder, layer, *ColorConfig::builtIn(), nullptr);
  MaskSettings top;
  top.parts = {"torso", "upper-arms", "lower-arms"};
  top.intersect = true;
  runMaskEdit(Clip::open(clipFolder), top, nullptr);
  layer.layer = ImportLayer::Normals;
  layer.crop = {512, 0, 256, 256};
  const auto asStored =
      runImport(dir / "0043_results.png", clipFolder, layer, *ColorConfig::builtIn(), nullptr);
  ASSERT_FALSE(asStored.warnings.empty())
      << "HDNet's normal panel has x pointing left; the check should say so";
  layer.normals.flipX = true;
  EXPECT_TRUE(
      runImport(dir / "0043_results.png", clipFolder, layer, *ColorConfig::builtIn(), nullptr)
          .warnings.empty());

  const Clip clip = Clip::open(clipFolder);
  FitSettings settings = FitSettings::named("default");
  settings.iterations = 300;
  runFit(clip, settings, work / "fit", false, nullptr);
  const EvalReport fit =
      evaluateAgainstInputs(readUvMaps(work / "fit/uv", clip), clip, "fit", nullptr);
  const EvalReport proxy = evaluateAgainstInputs(densePoseProxy(clip), clip, "proxy", nullptr);
  EXPECT_LT(fit.geometric, 0.3 * proxy.geometric) << fit.geometric << " vs " << proxy.geometric;
}

// The fallback for a clip without normals: flat (0, 0, 1) on every frame, in Weft's convention.
TEST(Normals, FlatNormalsFillAClipThatHasNone) {
  test::TempDir dir;
  const fs::path clip = makeClip(dir, 2, 64, 48);
  ASSERT_EQ(Clip::open(clip).layerCount(ClipLayer::Normals), 0);
  ClipSettings stored = readClipSettings(clip / "clip.json");
  stored.normals.xRight = false;  // a convention the flat map must not be read in
  writeClipSettings(clip / "clip.json", stored);
  writeFlatNormals(Clip::open(clip));
  const Clip c = Clip::open(clip);
  ASSERT_EQ(c.layerCount(ClipLayer::Normals), 2);
  EXPECT_TRUE(c.settings().normals == NormalConvention{});
  const Image n = c.normals(1);
  EXPECT_EQ(n.at(10, 10, 0), 0.0f);
  EXPECT_EQ(n.at(10, 10, 1), 0.0f);
  EXPECT_EQ(n.at(10, 10, 2), 1.0f);
  // They say nothing of the shading, so the render's automatic shading reads the luminance.
  EXPECT_EQ(shadingMethodFor(c, ShadingMethod::Auto), ShadingMethod::BlurredLuminance);
  Image tilted = n;
  for (size_t p = 0; p < tilted.pixels.size(); p += 3)
    tilted.pixels[p] = 0.6f, tilted.pixels[p + 2] = 0.8f;
  writeImage(c.layerPath(ClipLayer::Normals, 0), tilted, PixelType::Float);
  EXPECT_EQ(shadingMethodFor(Clip::open(clip), ShadingMethod::Auto), ShadingMethod::Normals);
}
