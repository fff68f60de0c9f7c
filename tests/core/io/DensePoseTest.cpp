#include <gtest/gtest.h>

#include "TempDir.h"
#include "common/Error.h"
#include "io/DensePose.h"
#include "io/ImageIO.h"

using namespace weft;

namespace {

DensePoseIuv bodyIuv() {
  DensePoseIuv iuv;
  iuv.width = 40;
  iuv.height = 30;
  const size_t n = 40 * 30;
  iuv.part.assign(n, 0);
  iuv.u.assign(n, 0.0f);
  iuv.v.assign(n, 0.0f);
  for (int y = 5; y < 25; ++y)
    for (int x = 8; x < 32; ++x) {
      const size_t i = iuv.index(x, y);
      iuv.part[i] = static_cast<uint8_t>(1 + (x / 2) % 24);
      iuv.u[i] = (x * 9 % 256) / 255.0f;
      iuv.v[i] = (y * 8 % 256) / 255.0f;
    }
  return iuv;
}

}  // namespace

TEST(DensePose, LegacyLayoutRoundTrips) {
  test::TempDir dir;
  const DensePoseIuv iuv = bodyIuv();
  writeDensePose(dir / "iuv.png", iuv);
  const DensePoseIuv read = readDensePose(dir / "iuv.png");
  EXPECT_EQ(read.layout, IuvLayout::LegacyCaffe2);
  EXPECT_EQ(read.part, iuv.part);
  for (size_t i = 0; i < iuv.u.size(); ++i) {
    ASSERT_FLOAT_EQ(read.u[i], iuv.u[i]);
    ASSERT_FLOAT_EQ(read.v[i], iuv.v[i]);
  }
}

TEST(DensePose, Detectron2LayoutIsDetected) {
  test::TempDir dir;
  const DensePoseIuv iuv = bodyIuv();
  writeDensePose(dir / "legacy.png", iuv);
  Image rgb = readImage(dir / "legacy.png");
  for (size_t p = 0; p < rgb.pixels.size(); p += 3) std::swap(rgb.pixels[p], rgb.pixels[p + 2]);
  writeImage(dir / "d2.png", rgb);
  const DensePoseIuv read = readDensePose(dir / "d2.png");
  EXPECT_EQ(read.layout, IuvLayout::Detectron2);
  EXPECT_EQ(read.part, iuv.part);
  for (size_t i = 0; i < iuv.u.size(); ++i) ASSERT_FLOAT_EQ(read.v[i], iuv.v[i]);
}

TEST(DensePose, PartIndicesAbove24AreRejected) {
  test::TempDir dir;
  Image rgb = Image::make(8, 8, 3, 100.0f / 255.0f);
  rgb.storedType = PixelType::UInt8;
  writeImage(dir / "photo.png", rgb);
  try {
    readDensePose(dir / "photo.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("photo.png: not a DensePose IUV"), std::string::npos);
  }
}

TEST(DensePose, JpegDamagedIndicesAreRejected) {
  test::TempDir dir;
  writeDensePose(dir / "iuv.png", bodyIuv());
  writeImage(dir / "iuv.jpg", readImage(dir / "iuv.png"));
  try {
    readDensePose(dir / "iuv.jpg");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("iuv.jpg"), std::string::npos) << e.what();
  }
}

TEST(DensePose, RealSamplesRead) {
  const std::filesystem::path sample = WEFT_SHARED_DATA "/real/densepose/demo_im_IUV.png";
  if (!std::filesystem::exists(sample)) GTEST_SKIP() << "no " << sample;
  const DensePoseIuv iuv = readDensePose(sample);
  EXPECT_EQ(iuv.layout, IuvLayout::LegacyCaffe2);
  size_t body = 0;
  int maxPart = 0;
  for (uint8_t p : iuv.part) {
    body += p > 0;
    maxPart = std::max<int>(maxPart, p);
  }
  EXPECT_GT(body, iuv.part.size() / 50);
  EXPECT_LE(maxPart, 24);
  EXPECT_GE(maxPart, 10);
}
