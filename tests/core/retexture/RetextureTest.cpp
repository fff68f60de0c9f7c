#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/core/utility.hpp>
#include <random>
#include <utility>

#include "ExpectError.h"
#include "SynthClip.h"
#include "TempDir.h"
#include "clip/Clip.h"
#include "color/ColorConfig.h"
#include "io/ImageIO.h"
#include "prepare/Shading.h"
#include "retexture/ClipFrame.h"
#include "retexture/ExportJob.h"
#include "retexture/FabricTexture.h"
#include "retexture/RenderJob.h"
#include "retexture/Retexture.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {

// A linear texture file of vertical stripes (one bright, one dark column per `period` texels).
fs::path stripes(const fs::path& folder, int size, int period) {
  Image image = Image::make(size, size, 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = (x % period) < period / 2 ? 0.8f : 0.2f;
  const fs::path file = folder / "stripes.exr";
  writeImage(file, image, PixelType::Float);
  return file;
}

TexturePlacement linearPlacement(const fs::path& file, double cmPerRepeat) {
  TexturePlacement p;
  p.file = file.string();
  p.colorSpace = ColorConfig::builtIn()->linearSpace();
  p.cmPerRepeat = cmPerRepeat;
  return p;
}

class RetextureTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    test::makeSynthClip(dir_->path() / "clip", "skirt", 4, 96, 3);
  }
  static void TearDownTestSuite() { delete dir_; }
  static Clip clip() { return Clip::open(dir_->path() / "clip"); }
  // A result folder under `dir` whose uv/ holds the clip's true maps.
  static void resultWithTrueUv(const test::TempDir& dir) {
    fs::create_directories(dir / "result");
    fs::copy(dir_->path() / "clip/gt/uv", dir / "result/uv", fs::copy_options::recursive);
  }
  // Render settings with 8-texel stripes, 10 cm a repeat, through the true maps (resultWithTrueUv).
  static RenderSettings stripedRender(const test::TempDir& dir) {
    resultWithTrueUv(dir);
    RenderSettings s;
    s.texture = linearPlacement(stripes(dir.path(), 64, 8), 10.0);
    return s;
  }
  static inline test::TempDir* dir_ = nullptr;
};

}  // namespace

TEST(FabricTexture, PlacementMovesThePatternAsDocumented) {
  test::TempDir dir;
  const auto colors = ColorConfig::builtIn();
  const fs::path file = stripes(dir.path(), 64, 16);  // 4 stripe pairs per repeat
  TexturePlacement p = linearPlacement(file, 10.0);
  const FabricTexture plain(p, *colors, dir / "cache");
  p.offsetU = 0.125;  // an eighth of a repeat: half a stripe pair
  const FabricTexture shifted(p, *colors, dir / "cache");
  p.offsetU = 0;
  p.rotationDegrees = 90;
  const FabricTexture turned(p, *colors, dir / "cache");
  p.rotationDegrees = 0;
  p.cmPerRepeat = 20;
  const FabricTexture larger(p, *colors, dir / "cache");
  float a[4], b[4];
  int agreeShift = 0, agreeTurn = 0, agreeScale = 0, samples = 0;
  for (float u = 0.3f; u < 10; u += 0.7f)
    for (float v = 0.2f; v < 10; v += 0.9f) {
      ++samples;
      // The shifted pattern at u is the plain one an eighth of a repeat (1.25 cm) further on.
      plain.lookup(u + 1.25f, v, 0, 0, 0, 0, a);
      shifted.lookup(u, v, 0, 0, 0, 0, b);
      agreeShift += std::abs(a[0] - b[0]) < 0.05f;
      // Turned by 90 degrees, stripes across u run across v.
      plain.lookup(u, v, 0, 0, 0, 0, a);
      turned.lookup(v, -u, 0, 0, 0, 0, b);
      agreeTurn += std::abs(a[0] - b[0]) < 0.05f;
      // Twice the cm per repeat: the pattern at 2u is the plain one at u.
      larger.lookup(2 * u, 2 * v, 0, 0, 0, 0, b);
      agreeScale += std::abs(a[0] - b[0]) < 0.05f;
    }
  // Stripe edges fall between texels differently after a move: allow a few samples on edges.
  EXPECT_GT(agreeShift, 0.9 * samples);
  EXPECT_GT(agreeTurn, 0.9 * samples);
  EXPECT_GT(agreeScale, 0.9 * samples);
  plain.lookup(0.3f, 0.2f, 0, 0, 0, 0, a);
  EXPECT_NEAR(a[3], 1.0f, 1e-5);  // an image without alpha is opaque
}

TEST(FabricTexture, FineStripesDoNotAlias) {
  // 2 stripe pairs per pixel: each pixel must come out near the stripes' box-filtered mean (0.5),
  // where point sampling gives 0.2 or 0.8.
  test::TempDir dir;
  const auto colors = ColorConfig::builtIn();
  const FabricTexture texture(linearPlacement(stripes(dir.path(), 256, 4), 10.0), *colors,
                              dir / "cache");
  const float pixel = 10.0f / 256 * 4 * 2;  // cm per pixel: two stripe pairs (of 4 texels each)
  double worst = 0;
  for (int k = 0; k < 50; ++k) {
    float rgba[4];
    texture.lookup(0.37f + k * pixel * 1.31f, 0.5f + k * 0.11f, pixel, 0, 0, pixel, rgba);
    worst = std::max(worst, std::abs(rgba[0] - 0.5));
  }
  EXPECT_LT(
      worst,
      0.1);  // the stated bound: within 0.1 of the box filter's 0.5 (point samples are 0.3 off)
}

// The in-memory filter (MipFilter) against OIIO's TextureSystem reading the same MIP file: a
// non-square, non-power-of-two texture with alpha and hard edges, every wrap, footprints from
// point samples through magnified, minified, sheared and 15x anisotropic ones.
TEST(FabricTexture, TheInMemoryFilterIsOiiosTextureSystem) {
  test::TempDir dir;
  Image image = Image::make(150, 97, 4);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      image.at(x, y, 0) = (x / 5 + y / 7) % 2 ? 0.9f : 0.1f;
      image.at(x, y, 1) = float(x) / image.width;
      image.at(x, y, 2) = (x * x + 3 * y) % 11 / 10.0f;
      image.at(x, y, 3) = (x > 20 && y > 10) ? 1.0f : 0.3f;
    }
  const fs::path file = dir / "texture.exr";
  writeImage(file, image, PixelType::Float);
  const auto colors = ColorConfig::builtIn();
  std::mt19937 random(5);
  std::uniform_real_distribution<float> unit(0, 1), angle(0, 6.2831853f);
  double worst = 0;
  size_t lookups = 0;
  for (const char* wrap : {"periodic", "clamp", "decal"}) {
    TexturePlacement p = linearPlacement(file, 10.0);
    p.wrap = wrap;
    const FabricTexture inMemory(p, *colors, dir / "cache"), oiio(p, *colors, dir / "cache", {}, 0);
    const FabricTexture::Sampler fast(inMemory), reference(oiio);
    for (int k = 0; k < 4000; ++k) {
      // Cloth positions over three repeats and around the image's edges (cm; 10 cm a repeat).
      const float u = -10 + 30 * unit(random), v = -10 + 30 * unit(random);
      // A footprint from 1e-4 to 30 texels wide, up to 20 times longer than wide, at any angle.
      const float size = 10.0f / 150 * std::pow(10.0f, -4 + 5.5f * unit(random)),
                  stretch = std::pow(20.0f, unit(random)), a = angle(random), b = angle(random);
      const float kind = unit(random);
      float dudx = size * stretch * std::cos(a), dvdx = size * stretch * std::sin(a),
            dudy = -size * std::sin(b), dvdy = size * std::cos(b);
      if (kind < 0.05f)
        dudx = dvdx = dudy = dvdy = 0;  // a point sample
      else if (kind < 0.1f)
        dudy = dvdy = 0;  // no extent along y
      float x[4], y[4];
      fast.lookup(u, v, dudx, dvdx, dudy, dvdy, x);
      reference.lookup(u, v, dudx, dvdx, dudy, dvdy, y);
      for (int c = 0; c < 4; ++c) worst = std::max(worst, double(std::abs(x[c] - y[c])));
      ++lookups;
    }
  }
  EXPECT_EQ(lookups, 12000u);
  EXPECT_LT(worst, 1e-4) << "the largest difference of a channel, in linear values 0-1";
  // No position (a map's NaN) shows nothing; a footprint that is not a number, a point sample.
  TexturePlacement p = linearPlacement(file, 10.0);
  const FabricTexture texture(p, *colors, dir / "cache");
  float none[4], point[4], plain[4];
  texture.lookup(NAN, 1, 0, 0, 0, 0, none);
  EXPECT_EQ(std::vector<float>(none, none + 4), std::vector<float>(4, 0.0f));
  texture.lookup(3, 1, NAN, 0, 0, INFINITY, point);
  texture.lookup(3, 1, 0, 0, 0, 0, plain);
  EXPECT_EQ(std::vector<float>(point, point + 4), std::vector<float>(plain, plain + 4));
}

TEST(FabricTexture, BadTexturesAreRefusedByName) {
  test::TempDir dir;
  const auto colors = ColorConfig::builtIn();
  TexturePlacement p;
  p.file = (dir / "missing.png").string();
  test::expectError([&] { FabricTexture(p, *colors, dir / "cache"); }, "missing.png");
  p = linearPlacement(stripes(dir.path(), 16, 4), 0);
  test::expectError([&] { FabricTexture(p, *colors, dir / "cache"); }, "cm per repeat");
  p.cmPerRepeat = 5;
  p.wrap = "mirror";
  test::expectError([&] { FabricTexture(p, *colors, dir / "cache"); }, "wrap");
}

// The MIP-mapped copy halves each level down to 1x1 and keeps the image's mean; making it reports
// its progress and stops when asked, leaving no copy behind, and a later try makes it whole.
TEST(FabricTexture, MipLevelsAreMadeWithProgressAndCanBeStopped) {
  test::TempDir dir;
  const auto colors = ColorConfig::builtIn();
  const TexturePlacement p = linearPlacement(stripes(dir.path(), 200, 8), 10.0);
  std::vector<double> seen;
  auto stopInTheLevels = [&](double f, const std::string& message) {
    seen.push_back(f);
    return message.find("MIP level 1") == std::string::npos;
  };
  EXPECT_THROW(FabricTexture(p, *colors, dir / "cache", stopInTheLevels), Cancelled);
  EXPECT_TRUE(fs::is_empty(dir / "cache"));
  ASSERT_FALSE(seen.empty());
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));

  seen.clear();
  const FabricTexture texture(p, *colors, dir / "cache", [&](double f, const std::string&) {
    seen.push_back(f);
    return true;
  });
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_GT(seen.back(), 0.9);
  const std::vector<Image> levels = texture.mipLevels(0);
  ASSERT_EQ(levels.size(), 8u);  // 200, 100, 50, 25, 12, 6, 3, 1
  for (size_t l = 0; l < levels.size(); ++l) {
    EXPECT_EQ(levels[l].width, l + 1 < levels.size() ? 200 >> l : 1) << l;
    double mean = 0;
    for (int y = 0; y < levels[l].height; ++y)
      for (int x = 0; x < levels[l].width; ++x) mean += levels[l].at(x, y, 0);
    mean /= double(levels[l].width) * levels[l].height;
    EXPECT_NEAR(mean, 0.5, 0.02) << "level " << l;
  }
  EXPECT_EQ(texture.mipLevels(60).front().width, 50);
}

// Placing the same image anew (the GUI's handles) looks up as a texture made with that placement.
TEST(FabricTexture, PlacingAgainEqualsMakingAnew) {
  test::TempDir dir;
  const auto colors = ColorConfig::builtIn();
  TexturePlacement p = linearPlacement(stripes(dir.path(), 64, 4), 10.0);
  FabricTexture moved(p, *colors, dir / "cache");
  p.cmPerRepeat = 7;
  p.rotationDegrees = 25;
  p.offsetU = 0.3;
  p.wrap = "clamp";
  moved.place(p);
  const FabricTexture made(p, *colors, dir / "cache");
  for (int k = 0; k < 20; ++k) {
    float a[4], b[4];
    moved.lookup(k * 1.7f - 10, k * 0.9f, 0.3f, 0, 0, 0.3f, a);
    made.lookup(k * 1.7f - 10, k * 0.9f, 0.3f, 0, 0, 0.3f, b);
    for (int c = 0; c < 4; ++c) EXPECT_EQ(a[c], b[c]) << k;
  }
  p.cmPerRepeat = 0;
  test::expectError([&] { moved.place(p); }, "cm per repeat");
  p.cmPerRepeat = 7;
  p.file = (dir / "other.png").string();
  test::expectError([&] { moved.place(p); }, "another image");
}

TEST_F(RetextureTest, TheOwnTextureTruthUvAndShadingReproduceTheFrame) {
  // The texture: frame 0's true albedo laid out in its true UV space, at 4 texels per UV unit.
  const Clip c = clip();
  const auto colors = ColorConfig::builtIn();
  const UvMap uv = readImage(dir_->path() / "clip/gt/uv/000000.exr");
  const Image albedo = readImage(dir_->path() / "clip/gt/albedo/000000.exr");
  const Image shading = readImage(dir_->path() / "clip/gt/shading/000000.exr");
  float u0 = 1e30f, v0 = 1e30f, u1 = -1e30f, v1 = -1e30f;
  for (int y = 0; y < uv.height; ++y)
    for (int x = 0; x < uv.width; ++x)
      if (uv.at(x, y, 3) > 0.5f && uv.at(x, y, 2) == 0)
        u0 = std::min(u0, uv.at(x, y, 0)), v0 = std::min(v0, uv.at(x, y, 1)),
        u1 = std::max(u1, uv.at(x, y, 0)), v1 = std::max(v1, uv.at(x, y, 1));
  const float extent = std::max(u1 - u0, v1 - v0) + 2;
  const int texels = static_cast<int>(extent * 4);
  Image texture = Image::make(texels, texels, 3), weight = Image::make(texels, texels, 1);
  // Splat every pixel of panel 0 into the texels around its UV position.
  for (int y = 0; y < uv.height; ++y)
    for (int x = 0; x < uv.width; ++x) {
      if (uv.at(x, y, 3) < 0.5f || uv.at(x, y, 2) != 0) continue;
      const int i = static_cast<int>((uv.at(x, y, 0) - u0 + 1) * 4),
                j = static_cast<int>((uv.at(x, y, 1) - v0 + 1) * 4);
      for (int dj = -3; dj <= 3; ++dj)
        for (int di = -3; di <= 3; ++di) {
          if (i + di < 0 || j + dj < 0 || i + di >= texels || j + dj >= texels) continue;
          const float w = 1.0f / (1 + di * di + dj * dj);
          for (int ch = 0; ch < 3; ++ch) texture.at(i + di, j + dj, ch) += w * albedo.at(x, y, ch);
          weight.at(i + di, j + dj) += w;
        }
    }
  for (size_t p = 0; p < weight.pixels.size(); ++p)
    for (int ch = 0; ch < 3; ++ch) texture.pixels[3 * p + ch] /= std::max(weight.pixels[p], 1e-6f);
  test::TempDir dir;
  writeImage(dir / "albedo.exr", texture, PixelType::Float);
  const double cmPerPixel = clothCmPerPixel(c);
  TexturePlacement p = linearPlacement(dir / "albedo.exr", extent * cmPerPixel);
  p.offsetU = -(u0 - 1) / extent;
  p.offsetV = -(v0 - 1) / extent;
  p.wrap = "clamp";
  const FabricTexture fabric(p, *colors, dir / "cache");

  Image linear = c.frame(0);
  colors->convert(linear, c.settings().colorSpace, colors->linearSpace());
  const Image mask = c.mask(0);
  const Image w = compositeWeight(insideDistance(mask, uv), nullptr, 0);
  const Image out = retexturedGarment(linear, shading, uv, w, fabric, cmPerPixel);
  double sum = 0;
  int n = 0;
  for (int y = 0; y < uv.height; ++y)
    for (int x = 0; x < uv.width; ++x) {
      if (w.at(x, y) <= 0 || uv.at(x, y, 2) != 0) continue;
      for (int ch = 0; ch < 3; ++ch) sum += std::abs(out.at(x, y, ch) - linear.at(x, y, ch));
      n += 3;
    }
  ASSERT_GT(n, 300);
  // The stated bound: a mean linear error under 0.05. The frames point-sample their print and the
  // renderer filters over each pixel's footprint, from a texture splatted from one 96 px frame.
  EXPECT_LT(sum / n, 0.05);
}

TEST_F(RetextureTest, ShadingEstimatesAreScoredAgainstTheTruth) {
  const Clip c = clip();
  const auto colors = ColorConfig::builtIn();
  std::vector<Image> linear, masks, truth, normals;
  std::vector<UvMap> uv;
  for (int t = 0; t < c.frameCount(); ++t) {
    Image f = c.frame(t);
    colors->convert(f, c.settings().colorSpace, colors->linearSpace());
    linear.push_back(f);
    masks.push_back(c.mask(t));
    normals.push_back(c.normals(t));
    truth.push_back(readImage(dir_->path() / "clip/gt/shading" / (frameFileName(t, "") + ".exr")));
    uv.push_back(readImage(dir_->path() / "clip/gt/uv" / (frameFileName(t, "") + ".exr")));
  }
  auto error = [&](const std::string& method) {
    return shadingError(
        estimateShading(linear, masks, uv, normals, parseEnum<ShadingMethod>(method), nullptr),
        truth, masks);
  };
  // The default (lighting fitted to the normals) beats both baselines, as the issue asks; the
  // other estimators only have to give a usable answer (docs/benchmarks.md, "shading").
  const double fitted = error("normals"), blurred = error("blurred-luminance"),
               constant = error("constant");
  EXPECT_LT(blurred, 0.8 * constant);
  EXPECT_LT(fitted, 0.5 * blurred);
  for (const char* method : {"texture-median", "bilateral"}) {
    const double e = error(method);
    EXPECT_TRUE(std::isfinite(e) && e < 1.0) << method;
  }
  test::expectError([&] { parseEnum<ShadingMethod>("magic"); }, "magic");
  test::expectError(
      [&] { estimateShading(linear, masks, uv, {}, ShadingMethod::Normals, nullptr); }, "normals");
}

TEST_F(RetextureTest, RenderLeavesPixelsOutsideTheGarmentUntouched) {
  test::TempDir dir;
  const Clip c = clip();
  RenderSettings s = stripedRender(dir);
  s.output = (dir / "out/frame.####.png").string();
  s.firstFrame = 1;
  s.lastFrame = 2;
  runRender(c, *ColorConfig::builtIn(), dir / "result/uv", s, dir / "cache", nullptr);
  for (int t = 1; t <= 2; ++t) {
    const Image in = readImage(dir_->path() / "clip/frames" / (frameFileName(t, "") + ".png"));
    const Image out = readImage(dir / "out" / ("frame." + std::to_string(1000 + t) + ".png"));
    const Image mask = c.mask(t);
    int changedOutside = 0, changedInside = 0;
    for (int y = 0; y < in.height; ++y)
      for (int x = 0; x < in.width; ++x) {
        bool changed = false;
        for (int ch = 0; ch < 3; ++ch) changed |= in.at(x, y, ch) != out.at(x, y, ch);
        (mask.at(x, y) >= 0.5f ? changedInside : changedOutside) += changed;
      }
    EXPECT_EQ(changedOutside, 0);
    EXPECT_GT(changedInside, 100);
  }
  EXPECT_FALSE(
      fs::exists(dir / "out/frame.1000.png"));  // --frames 1-2 starts at the sequence's start
}

// The render spreads its rows, lookups and colour conversion over the cores: a frame must come
// out the same to the last bit on one thread as on all.
TEST_F(RetextureTest, AFrameIsTheSameOnOneThreadAsOnAll) {
  test::TempDir dir;
  const Clip c = clip();
  RenderSettings s = stripedRender(dir);
  s.shutterAngle = 180;
  const auto colors = ColorConfig::builtIn();
  const FabricTexture texture(s.texture, *colors, dir / "cache");
  const auto shading = clipShading(c, *colors, dir / "result/uv", s, nullptr);
  const std::array<double, 3> grain{0.01, 0.02, 0.03};  // grain added, as on a grainy plate
  auto render = [&](int t) {
    const ClipFrame in(c, *colors, dir / "result/uv", t, true, shading->needsNormals(), true);
    return renderFrame(c, *colors, in, *shading, texture, s, grain);
  };
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const Image one = render(1);
  cv::setNumThreads(threads);
  const Image all = render(1);
  ASSERT_EQ(one.pixels.size(), all.pixels.size());
  for (size_t i = 0; i < one.pixels.size(); ++i) ASSERT_EQ(one.pixels[i], all.pixels[i]) << i;
  EXPECT_NE(render(2).pixels, all.pixels);
}

// A job rendering frame after frame reads each into the memory of the frame before and renders
// it in the same buffers (ClipFrame's storage, RenderBuffers): nothing of the frame before may
// show. The memory left by frame 2 is filled with other values before frame 1 takes it.
TEST_F(RetextureTest, AFrameRenderedInAnotherFramesMemoryIsTheSameAsOneRenderedFresh) {
  test::TempDir dir;
  const Clip c = clip();
  RenderSettings s = stripedRender(dir);
  for (const char* edge : {"background", "frame"}) {
    s.edge = edge;
    const auto colors = ColorConfig::builtIn();
    const FabricTexture texture(s.texture, *colors, dir / "cache");
    const auto shading = clipShading(c, *colors, dir / "result/uv", s, nullptr);
    const std::array<double, 3> grain{0.01, 0.02, 0.03};
    const fs::path uv = dir / "result/uv";
    const bool normals = shading->needsNormals();
    const Image fresh = renderFrame(c, *colors, ClipFrame(c, *colors, uv, 1, true, normals),
                                    *shading, texture, s, grain);
    ClipFrame before(c, *colors, uv, 2, true, normals);
    RenderBuffers buffers;
    buffers.output = renderFrame(c, *colors, before, *shading, texture, s, grain, buffers);
    ASSERT_NE(buffers.output.pixels, fresh.pixels);  // another frame
    for (Image* image : {&before.stored, &before.linear, &before.mask, &before.uv, &before.normals,
                         &buffers.inside, &buffers.edge, &buffers.weight, &buffers.shading,
                         &buffers.cloth, &buffers.clothPixels, &buffers.output})
      std::fill(image->pixels.begin(), image->pixels.end(), 7.0f);
    const float* frameMemory = before.stored.pixels.data();
    const float* clothMemory = buffers.cloth.pixels.data();
    const float* outputMemory = buffers.output.pixels.data();
    const ClipFrame in(c, *colors, uv, 1, true, normals, false, std::move(before));
    EXPECT_EQ(in.stored.pixels.data(), frameMemory);
    const Image reused = renderFrame(c, *colors, in, *shading, texture, s, grain, buffers);
    EXPECT_EQ(buffers.cloth.pixels.data(), clothMemory);
    EXPECT_EQ(reused.pixels.data(), outputMemory);
    ASSERT_EQ(reused.pixels.size(), fresh.pixels.size());
    for (size_t i = 0; i < fresh.pixels.size(); ++i)
      ASSERT_EQ(reused.pixels[i], fresh.pixels[i]) << edge << " " << i;
  }
}

// A plate with alpha (an RGBA PNG or EXR) keeps its alpha through the render: the grain is the
// colour's, and the new cloth is the same as on the plate's RGB alone.
TEST_F(RetextureTest, APlatesAlphaIsKeptAndTakesNoGrain) {
  test::TempDir dir;
  const Clip c = clip();
  const RenderSettings s = stripedRender(dir);
  const auto colors = ColorConfig::builtIn();
  const FabricTexture texture(s.texture, *colors, dir / "cache");
  const auto shading = clipShading(c, *colors, dir / "result/uv", s, nullptr);
  const std::array<double, 3> grain{0.01, 0.02, 0.03};
  ClipFrame in(c, *colors, dir / "result/uv", 1, true, shading->needsNormals());
  const Image rgb = renderFrame(c, *colors, in, *shading, texture, s, grain);
  const auto withAlpha = [](const Image& image) {
    Image rgba = Image::make(image.width, image.height, 4, 0.5f);
    for (size_t p = 0; p < size_t(image.width) * image.height; ++p)
      std::copy_n(&image.pixels[3 * p], 3, &rgba.pixels[4 * p]);
    return rgba;
  };
  in.stored = withAlpha(in.stored), in.linear = withAlpha(in.linear);
  const Image rgba = renderFrame(c, *colors, in, *shading, texture, s, grain);
  ASSERT_EQ(rgba.channels, 4);
  int changed = 0;
  for (size_t p = 0; p < size_t(rgb.width) * rgb.height; ++p) {
    ASSERT_EQ(rgba.pixels[4 * p + 3], 0.5f) << p;
    for (int ch = 0; ch < 3; ++ch) ASSERT_EQ(rgba.pixels[4 * p + ch], rgb.pixels[3 * p + ch]) << p;
    changed += rgb.pixels[3 * p] != in.stored.pixels[4 * p];
  }
  EXPECT_GT(changed, 100);  // the garment was re-textured
}

TEST_F(RetextureTest, TheStMapReproducesTheAlbedoPassWithAPlainWarp) {
  test::TempDir dir;
  const Clip c = clip();
  resultWithTrueUv(dir);
  // A smooth, non-tiled texture: red across, green down.
  const int size = 64;
  Image ramp = Image::make(size, size, 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      ramp.at(x, y, 0) = (x + 0.5f) / size, ramp.at(x, y, 1) = (y + 0.5f) / size,
                    ramp.at(x, y, 2) = 0.5f;
  writeImage(dir / "ramp.exr", ramp, PixelType::Float);
  ExportSettings s;
  s.render.texture =
      linearPlacement(dir / "ramp.exr", 200.0);  // larger than the garment: no repeat
  s.render.texture.wrap = "clamp";
  s.passes = {"stmap", "albedo"};
  s.render.firstFrame = s.render.lastFrame = 1;
  runExport(c, *ColorConfig::builtIn(), dir / "result/uv", s, dir / "passes", dir / "cache",
            nullptr);
  const Image st = readImage(dir / "passes/stmap/stmap.1001.exr");
  const Image albedo = readImage(dir / "passes/albedo/albedo.1001.exr");
  double sum = 0;
  int n = 0;
  for (int y = 0; y < st.height; ++y)
    for (int x = 0; x < st.width; ++x) {
      if (st.at(x, y, 3) < 0.5f || albedo.at(x, y, 3) <= 0) continue;
      // Nuke's warp: (R, G) with the origin at the bottom-left, bilinear between texel centres.
      const float px = st.at(x, y, 0) * size - 0.5f, py = (1 - st.at(x, y, 1)) * size - 0.5f;
      const int x0 = std::clamp(static_cast<int>(std::floor(px)), 0, size - 2),
                y0 = std::clamp(static_cast<int>(std::floor(py)), 0, size - 2);
      const float ax = std::clamp(px - x0, 0.0f, 1.0f), ay = std::clamp(py - y0, 0.0f, 1.0f);
      for (int ch = 0; ch < 3; ++ch) {
        const float warped =
            (1 - ax) * (1 - ay) * ramp.at(x0, y0, ch) + ax * (1 - ay) * ramp.at(x0 + 1, y0, ch) +
            (1 - ax) * ay * ramp.at(x0, y0 + 1, ch) + ax * ay * ramp.at(x0 + 1, y0 + 1, ch);
        sum += std::abs(warped - albedo.at(x, y, ch));
        n += 1;
      }
    }
  ASSERT_GT(n, 300);
  EXPECT_LT(sum / n, 0.01);  // the stated tolerance: the pass filters, the warp does not
  EXPECT_FALSE(fs::exists(dir / "passes/grid"));
  s.passes = {"mattes"};
  test::expectError(
      [&] {
        runExport(c, *ColorConfig::builtIn(), dir / "result/uv", s, dir / "p2", dir / "cache",
                  nullptr);
      },
      "mattes");
}

// At the garment's edge the cloth's coverage comes from the pixel's colour between the cloth
// inside and the background outside, and what lies behind it is that background: a hard edge is
// all cloth (the feather leaves no rim of the old colour), a half-covered pixel half.
TEST(Composite, TheEdgeTellsClothFromWhatLiesBehindIt) {
  const float cloth[3] = {0.7f, 0.2f, 0.2f}, wall[3] = {0.1f, 0.1f, 0.4f};
  Image linear = Image::make(24, 8, 3), mask = Image::make(24, 8, 1);
  UvMap uv = Image::make(24, 8, 4);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 24; ++x) {
      const bool in = x >= 6;
      // Column 6 is half cloth, half wall (a soft edge the mask takes as cloth).
      const float share = x == 6 ? 0.5f : in ? 1.0f : 0.0f;
      for (int c = 0; c < 3; ++c) linear.at(x, y, c) = share * cloth[c] + (1 - share) * wall[c];
      mask.at(x, y) = in;
      uv.at(x, y, 3) = in;
    }
  const Image edge = garmentEdge(linear, linear, insideDistance(mask, uv));
  EXPECT_NEAR(edge.at(6, 4, 3), 0.5f, 0.02);  // the soft edge pixel
  EXPECT_NEAR(edge.at(7, 4, 3), 1.0f, 0.02);  // a hard one, inside
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(edge.at(6, 4, c), wall[c], 1e-6);
  EXPECT_EQ(edge.at(12, 4, 3), 0.0f);  // beyond the band: no say
  const Image feathered = compositeWeight(insideDistance(mask, uv), nullptr, 1.5);
  const Image weight = compositeWeight(insideDistance(mask, uv), nullptr, 1.5, &edge);
  EXPECT_LT(feathered.at(7, 4), 0.9f);  // the plain feather keeps old cloth there
  EXPECT_NEAR(weight.at(7, 4), 1.0f, 0.02);
  // Where cloth and background look alike, the colour says nothing and the feather stays.
  Image alike = linear;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 6; ++x)
      for (int c = 0; c < 3; ++c) alike.at(x, y, c) = cloth[c];
  EXPECT_EQ(garmentEdge(alike, alike, insideDistance(mask, uv)).at(7, 4, 3), 0.0f);
}

// The distance and edge are worked out on a box around the garment: they must be what the
// whole frame gives. Four one-pixel specks of garment in the corners make the box the whole
// frame; they are too far from the blob to change anything of it.
TEST(Composite, TheEdgeAndDistanceAreTheWholeFramesOnTheBoxAroundTheGarment) {
  const int w = 120, h = 90;
  Image linear = Image::make(w, h, 3), mask = Image::make(w, h, 1);
  UvMap uv = Image::make(w, h, 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // A blob with a wavy edge, a thin strap off it, over a wall whose colour changes every
      // pixel, so that which background pixel is nearest shows in the edge's colour.
      const double ex = (x - 60) / 22.0, ey = (y - 45) / 17.0;
      const double r = std::hypot(ex, ey) * (1 + 0.15 * std::sin(5 * std::atan2(ey, ex)));
      const bool in = r < 1 || (y >= 44 && y <= 45 && x > 60 && x < 95);
      mask.at(x, y) = in, uv.at(x, y, 3) = in;
      const uint32_t noise = (uint32_t(x) * 73856093u) ^ (uint32_t(y) * 19349663u);
      for (int c = 0; c < 3; ++c)
        linear.at(x, y, c) = in ? 0.6f + 0.1f * c : float((noise >> (4 * c)) % 97) / 97.0f;
    }
  Image specked = mask;
  UvMap speckedUv = uv;
  for (const auto& [x, y] :
       {std::pair{0, 0}, std::pair{w - 1, 0}, std::pair{0, h - 1}, std::pair{w - 1, h - 1}})
    specked.at(x, y) = 1, speckedUv.at(x, y, 3) = 1;
  const Image inside = insideDistance(mask, uv), whole = insideDistance(specked, speckedUv);
  const Image edge = garmentEdge(linear, linear, inside),
              wholeEdge = garmentEdge(linear, linear, whole);
  int band = 0;
  for (int y = 10; y < h - 10; ++y)
    for (int x = 10; x < w - 10; ++x) {
      ASSERT_EQ(inside.at(x, y), whole.at(x, y)) << x << "," << y;
      for (int c = 0; c < 4; ++c)
        ASSERT_EQ(edge.at(x, y, c), wholeEdge.at(x, y, c)) << x << "," << y;
      band += edge.at(x, y, 3) > 0;
    }
  EXPECT_GT(band, 100);  // the band was there to compare
  // A frame with alpha (an RGBA PNG) gives the same edge.
  Image rgba = Image::make(w, h, 4, 1.0f);
  for (size_t p = 0; p < size_t(w) * h; ++p)
    std::copy_n(&linear.pixels[3 * p], 3, &rgba.pixels[4 * p]);
  EXPECT_EQ(garmentEdge(rgba, rgba, inside).pixels, edge.pixels);
}

TEST(Composite, TheWeightFeathersInsideTheGarmentAndHoldoutsCutIt) {
  Image mask = Image::make(20, 10, 1), holdout = Image::make(20, 10, 1);
  UvMap uv = Image::make(20, 10, 4);
  for (int y = 0; y < 10; ++y)
    for (int x = 2; x < 18; ++x) {
      mask.at(x, y) = 1;
      uv.at(x, y, 3) = 1;
      if (x >= 14) holdout.at(x, y) = 1;  // a hand over the right side
    }
  const Image weight = compositeWeight(insideDistance(mask, uv), &holdout, 2.0);
  EXPECT_EQ(weight.at(1, 5), 0.0f);              // outside
  EXPECT_NEAR(weight.at(2, 5), 1.0f / 3, 1e-5);  // the edge pixel: 1 px from outside, feather 2
  EXPECT_EQ(weight.at(8, 5), 1.0f);              // deep inside
  EXPECT_EQ(weight.at(15, 5), 0.0f);             // under the holdout
}

TEST_F(RetextureTest, TheMattePassIsThePremultipliedGarment) {
  test::TempDir dir;
  const Clip c = clip();
  resultWithTrueUv(dir);
  ExportSettings s;
  s.render.texture = linearPlacement(stripes(dir.path(), 64, 8), 10.0);
  s.passes = {"matte"};
  s.render.firstFrame = s.render.lastFrame = 0;
  runExport(c, *ColorConfig::builtIn(), dir / "result/uv", s, dir / "passes", dir / "cache",
            nullptr);
  const Image matte = readImage(dir / "passes/matte/matte.1001.exr");
  const Image mask = c.mask(0);
  int opaque = 0;
  for (int y = 0; y < matte.height; ++y)
    for (int x = 0; x < matte.width; ++x) {
      const float a = matte.at(x, y, 3);
      if (mask.at(x, y) < 0.5f) {
        EXPECT_EQ(a, 0.0f);
      }
      for (int ch = 0; ch < 3; ++ch)
        EXPECT_LE(matte.at(x, y, ch), a * 1.0001f + 1e-6f);  // premultiplied
      opaque += a == 1.0f;
    }
  EXPECT_GT(opaque, 200);
}

// Unpremultiplied, the matte is the new cloth alone, at the feathered edge too (not the cloth
// already blended with the frame, which the comp would then blend again): a flat fabric under
// constant shading comes out flat wherever the matte has any weight.
TEST_F(RetextureTest, TheMattesColourIsTheNewClothAlone) {
  test::TempDir dir;
  const Clip c = clip();
  resultWithTrueUv(dir);
  Image flat = Image::make(16, 16, 3, 0.6f);
  writeImage(dir / "flat.exr", flat, PixelType::Float);
  ExportSettings s;
  s.render.texture = linearPlacement(dir / "flat.exr", 10.0);
  s.render.shading = ShadingMethod::Constant;
  s.passes = {"matte"};
  s.render.firstFrame = s.render.lastFrame = 0;
  runExport(c, *ColorConfig::builtIn(), dir / "result/uv", s, dir / "passes", dir / "cache",
            nullptr);
  const Image matte = readImage(dir / "passes/matte/matte.1001.exr");
  int soft = 0;
  double worst = 0;
  for (int y = 0; y < matte.height; ++y)
    for (int x = 0; x < matte.width; ++x) {
      const float a = matte.at(x, y, 3);
      if (a <= 0) continue;
      soft += a < 1;
      for (int ch = 0; ch < 3; ++ch)
        worst = std::max(worst, std::abs(double(matte.at(x, y, ch)) / a - 0.6));
    }
  EXPECT_GT(soft, 20);             // the edge is feathered
  EXPECT_LT(worst, 2e-3) << soft;  // half-float output
}

// The viewer's handles: a rotation or rescale about a point keeps the pattern there; a drag moves
// the pattern's point with it.
TEST(TexturePlacement, HandlesKeepTheirPointAndDragsMoveThePattern) {
  TexturePlacement p;
  p.cmPerRepeat = 12;
  p.rotationDegrees = 10;
  p.offsetU = 0.3;
  auto at = [](const TexturePlacement& q, double u, double v) {
    const auto m = textureCoordinateMap(q);
    return std::array<double, 2>{m[0] * u + m[1] * v + m[2], m[3] * u + m[4] * v + m[5]};
  };
  TexturePlacement turned = p;
  turned.rotationDegrees += 35;
  turned.cmPerRepeat *= 1.7;
  const TexturePlacement kept = keepingPointFixed(p, turned, 40, -15);
  EXPECT_NEAR(at(kept, 40, -15)[0], at(p, 40, -15)[0], 1e-12);
  EXPECT_NEAR(at(kept, 40, -15)[1], at(p, 40, -15)[1], 1e-12);
  EXPECT_EQ(kept.rotationDegrees, turned.rotationDegrees);
  EXPECT_GT(std::abs(at(kept, 0, 0)[0] - at(p, 0, 0)[0]), 0.1);  // elsewhere the pattern turned
  const TexturePlacement dragged = draggedBy(p, 5, 2);
  EXPECT_NEAR(at(dragged, 45, -13)[0], at(p, 40, -15)[0], 1e-12);
  EXPECT_NEAR(at(dragged, 45, -13)[1], at(p, 40, -15)[1], 1e-12);
}
