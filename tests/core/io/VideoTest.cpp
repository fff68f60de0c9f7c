#include <gtest/gtest.h>

#include <cmath>

#include "TempDir.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "io/FrameWriter.h"
#include "io/ImageIO.h"
#include "io/VideoReader.h"

using namespace weft;

namespace {

constexpr int kFrames = 24;

// Each frame is one flat grey level 9 steps from its neighbours, so a lossy codec (whose 8-bit
// path through OpenCV shifts levels by up to about 3 steps) still tells frames apart.
float levelOf(int i) { return (20.0f + 9.0f * i) / 255.0f; }

Image flatFrame(int i) { return Image::make(64, 48, 3, levelOf(i)); }

float meanOf(const Image& image) {
  double sum = 0;
  for (float v : image.pixels) sum += v;
  return static_cast<float>(sum / image.pixels.size());
}

}  // namespace

TEST(Video, WritesH264AndReadsAnyFrameInAnyOrder) {
  test::TempDir dir;
  const auto path = dir / "clip.mp4";
  FrameWriter writer(path.string(), 64, 48, 25.0);
  for (int i = 0; i < kFrames; ++i) writer.write(flatFrame(i));
  EXPECT_FALSE(std::filesystem::exists(path)) << "the video appears only when it is complete";
  writer.close();
  ASSERT_TRUE(std::filesystem::exists(path));

  VideoReader reader(path);
  EXPECT_EQ(reader.frameCount(), kFrames);
  EXPECT_EQ(reader.width(), 64);
  EXPECT_EQ(reader.height(), 48);
  EXPECT_NEAR(reader.fps(), 25.0, 1e-6);
  // Backwards, far forwards, repeated and sequential reads all land on the right frame.
  for (int i : {18, 3, 4, 5, 23, 0, 12, 12, 13, 22, 1}) {
    EXPECT_NEAR(meanOf(reader.frame(i)), levelOf(i), 4.5f / 255.0f) << "frame " << i;
  }
  try {
    reader.frame(kFrames);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos);
  }
}

TEST(Video, AVideoThatWillNotOpenIsNamed) {
  test::TempDir dir;
  writeTextAtomically(dir / "broken.mp4", "no video in here");
  for (const auto& path : {dir / "broken.mp4", dir / "missing.mp4"}) {
    try {
      VideoReader reader(path);
      FAIL();
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path.filename().string()), std::string::npos) << e.what();
    }
  }
}

TEST(Video, AnUnfinishedVideoLeavesNoFile) {
  test::TempDir dir;
  {
    FrameWriter writer((dir / "a.mp4").string(), 64, 48, 25.0);
    writer.write(flatFrame(0));
  }  // destroyed without close(): an interrupted export
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 0);
}

TEST(Video, FramesOfTheWrongSizeAreRefused) {
  test::TempDir dir;
  FrameWriter writer((dir / "a.mp4").string(), 64, 48, 25.0);
  EXPECT_THROW(writer.write(Image::make(32, 32, 3)), Error);
}

TEST(Sequence, WritesNumberedFramesFromAChosenStart) {
  test::TempDir dir;
  const std::string pattern = (dir / "out/shot.####.png").string();
  FrameWriter writer(pattern, 64, 48, 25.0, 1001);
  for (int i = 0; i < 3; ++i) writer.write(flatFrame(i));
  writer.close();
  for (int i = 0; i < 3; ++i) {
    const auto path = dir / ("out/shot." + std::to_string(1001 + i) + ".png");
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    EXPECT_EQ(writer.pathOf(i), path);
    EXPECT_NEAR(meanOf(readImage(path)), levelOf(i), 1e-6);
  }
  EXPECT_THROW(FrameWriter("out/no-pattern.png", 8, 8, 25.0), Error);
}
