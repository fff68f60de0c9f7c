#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "ExpectError.h"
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
float levelOf(int i) {
  return (20.0f + 9.0f * i) / 255.0f;
}

Image flatFrame(int i) {
  return Image::make(64, 48, 3, levelOf(i));
}

float meanOf(const Image& image) {
  double sum = 0;
  for (float v : image.pixels) sum += v;
  return static_cast<float>(sum / image.pixels.size());
}

// ffprobe's "codec_type,codec_name,pix_fmt" line per stream of a file.
std::string streamsOf(const std::filesystem::path& path) {
  const std::string command =
      "ffprobe -v error -show_entries stream=codec_type,codec_name,pix_fmt -of csv=p=0 '" +
      path.string() + "'";
  std::string out;
  if (FILE* pipe = popen(command.c_str(), "r")) {
    char buffer[256];
    while (fgets(buffer, sizeof buffer, pipe)) out += buffer;
    pclose(pipe);
  }
  return out;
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

TEST(Video, MovIsProResFor16BitInputAndKeepsTheLevels) {
  test::TempDir dir;
  const auto path = dir / "edit.mov";
  FrameWriter writer(path.string(), 64, 48, 25.0);
  for (int i = 0; i < 6; ++i) writer.write(flatFrame(i));
  writer.close();
  const std::string streams = streamsOf(path);
  EXPECT_NE(streams.find("prores,video,yuv422p10le"), std::string::npos) << streams;
  VideoReader reader(path);
  ASSERT_EQ(reader.frameCount(), 6);
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(meanOf(reader.frame(i)), levelOf(i), 2.0f / 255.0f) << "frame " << i;
}

TEST(Video, KeepsTheSourcesAudioTrackWhenItHasOne) {
  test::TempDir dir;
  // A 2 s source with a tone, made by ffmpeg itself.
  const std::string make =
      "ffmpeg -v error -y -f lavfi -i sine=frequency=440:duration=2 -f lavfi -i "
      "color=c=gray:s=64x48:r=25:d=2 -c:v libx264 -c:a aac -shortest '" +
      (dir / "source.mp4").string() + "'";
  ASSERT_EQ(std::system(make.c_str()), 0);
  ASSERT_NE(streamsOf(dir / "source.mp4").find("audio"), std::string::npos);
  VideoOptions options;
  options.audioFrom = dir / "source.mp4";
  options.audioStartSeconds = 0.4;  // a farm's second half starts its sound there too
  FrameWriter withAudio((dir / "out.mp4").string(), 64, 48, 25.0, 1001, std::nullopt, options);
  for (int i = 0; i < kFrames; ++i) withAudio.write(flatFrame(i));
  withAudio.close();
  const std::string streams = streamsOf(dir / "out.mp4");
  EXPECT_NE(streams.find("h264,video"), std::string::npos) << streams;
  EXPECT_NE(streams.find("aac,audio"), std::string::npos) << streams;
  EXPECT_EQ(VideoReader(dir / "out.mp4").frameCount(), kFrames);

  // A source without sound gives a video without sound, not an error.
  options.audioFrom = dir / "out-silent-source.mp4";
  {
    FrameWriter silent(options.audioFrom.string(), 64, 48, 25.0);
    silent.write(flatFrame(0));
    silent.close();
  }
  FrameWriter noAudio((dir / "quiet.mp4").string(), 64, 48, 25.0, 1001, std::nullopt, options);
  noAudio.write(flatFrame(1));
  noAudio.close();
  EXPECT_EQ(streamsOf(dir / "quiet.mp4").find("audio"), std::string::npos);
}

namespace {

// Saturated patches side by side (red, green, blue, a skin tone): grey survives any Y'CbCr
// matrix, these do not.
constexpr float kPatches[4][3] = {
    {0.8f, 0.1f, 0.1f}, {0.1f, 0.8f, 0.1f}, {0.1f, 0.1f, 0.8f}, {0.9f, 0.7f, 0.55f}};

// The largest difference, in 8-bit levels, between a patch's colour and its mean in the frame
// (away from the patch edges, where chroma subsampling blurs).
double worstPatchError(const Image& frame) {
  const int w = frame.width / 4;
  double worst = 0;
  for (int p = 0; p < 4; ++p)
    for (int c = 0; c < 3; ++c) {
      double sum = 0;
      int n = 0;
      for (int y = 4; y < frame.height - 4; ++y)
        for (int x = p * w + 4; x < (p + 1) * w - 4; ++x) sum += frame.at(x, y, c), ++n;
      worst = std::max(worst, std::abs(255 * (sum / n - kPatches[p][c])));
    }
  return worst;
}

}  // namespace

TEST(Video, ColoursSurviveTheRoundTripInEveryFormat) {
  test::TempDir dir;
  Image patches = Image::make(128, 32, 3);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 128; ++x)
      for (int c = 0; c < 3; ++c) patches.at(x, y, c) = kPatches[x / 32][c];
  // Weft's exports: BT.709 H.264 and ProRes, BT.601 (JPEG's) MJPEG; the decoder's own
  // conversion is BT.601 (green came back 30 levels too bright from the first two).
  for (const char* name : {"clip.mp4", "clip.mov", "clip.avi"}) {
    FrameWriter writer((dir / name).string(), 128, 32, 25.0);
    for (int i = 0; i < 3; ++i) writer.write(patches);
    writer.close();
    EXPECT_LT(worstPatchError(VideoReader(dir / name).frame(1)), 4.0) << name;
  }
  // Untagged streams (as many cameras and tools write them): BT.709 from 720 lines up, else BT.601.
  struct Untagged {
    const char* size;
    const char* matrix;
  };
  for (const Untagged& u : {Untagged{"1280x720", "bt709"}, Untagged{"128x96", "bt601"}}) {
    const auto png = dir / "patches.png";
    writeImage(png, patches, PixelType::UInt8);
    const auto video = dir / (std::string("untagged-") + u.matrix + ".mp4");
    const std::string make =
        std::string("ffmpeg -v error -y -loop 1 -i '") + png.string() +
        "' -frames:v 3 -vf scale=" + u.size + ":flags=neighbor:out_color_matrix=" + u.matrix +
        ":out_range=tv -c:v libx264 -crf 10 -pix_fmt yuv420p '" + video.string() + "'";
    ASSERT_EQ(std::system(make.c_str()), 0) << make;
    const Image frame = VideoReader(video).frame(1);
    ASSERT_EQ(frame.height,
              std::stoi(std::string(u.size).substr(std::string(u.size).find('x') + 1)));
    EXPECT_LT(worstPatchError(frame), 4.0) << u.matrix << " at " << u.size;
  }
}

TEST(Video, OddSizesAndUnknownCodecs) {
  test::TempDir dir;
  FrameWriter odd((dir / "odd.mp4").string(), 63, 47, 25.0);  // 4:2:0 needs even sizes: padded
  odd.write(Image::make(63, 47, 3, 0.5f));
  odd.close();
  EXPECT_TRUE(std::filesystem::exists(dir / "odd.mp4"));
  VideoOptions magic;
  magic.codec = "magic";
  test::expectError(
      [&] { FrameWriter((dir / "a.mp4").string(), 64, 48, 25.0, 1001, std::nullopt, magic); },
      "magic");
  VideoOptions prores;
  prores.codec = "prores";
  test::expectError(
      [&] { FrameWriter((dir / "a.mp4").string(), 64, 48, 25.0, 1001, std::nullopt, prores); },
      ".mov");
}

// ffprobe's line about the stream picks the matrix that undoes the decoder's BT.601; whatever the
// line holds (fuzz_video_probe), the answer is a matrix or none.
TEST(Video, TheProbedMatrixPicksTheDecodersCorrection) {
  EXPECT_FALSE(decoderMatrixCorrection("rgb24,gbr\n", 1080));      // RGB: nothing to undo
  EXPECT_FALSE(decoderMatrixCorrection("yuv420p,bt470bg", 1080));  // BT.601 already
  EXPECT_FALSE(decoderMatrixCorrection("yuv420p,unknown", 480));   // untagged SD: BT.601
  const auto hd = decoderMatrixCorrection("yuv420p,unknown\n", 720);
  const auto tagged = decoderMatrixCorrection("yuv420p,bt709", 480);
  ASSERT_TRUE(hd && tagged);
  EXPECT_EQ(*hd, *tagged);  // untagged HD is BT.709
  // Grey stays grey under any correction: each row sums to one.
  for (int r = 0; r < 3; ++r)
    EXPECT_NEAR((*hd)[3 * r] + (*hd)[3 * r + 1] + (*hd)[3 * r + 2], 1.0f, 1e-5f);
  EXPECT_NE(decoderMatrixCorrection("nv12,bt2020nc", 2160), hd);
  EXPECT_FALSE(decoderMatrixCorrection("", 480));
}

TEST(Video, AVideoThatWillNotOpenIsNamed) {
  test::TempDir dir;
  writeTextAtomically(dir / "broken.mp4", "no video in here");
  for (const auto& path : {dir / "broken.mp4", dir / "missing.mp4"}) {
    try {
      VideoReader reader(path);
      FAIL();
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path.filename().string()), std::string::npos)
          << e.what();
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
