// Damaged and hostile input found by probing Weft as a user would: each is refused with a message
// naming the file or the setting, never an abort, a runaway allocation or a silently wrong result.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>

#include "ExpectError.h"
#include "ExrBytes.h"
#include "SynthClip.h"
#include "TempDir.h"
#include "clip/Clip.h"
#include "clip/ClipReport.h"
#include "clip/ClipSettings.h"
#include "clip/UvMap.h"
#include "color/ColorConfig.h"
#include "common/AtomicFile.h"
#include "common/Process.h"
#include "ingest/Import.h"
#include "io/FlowIO.h"
#include "io/ImageIO.h"
#include "retexture/FabricTexture.h"
#include "retexture/RenderJob.h"
#include "uvfit/FitJob.h"
#include "uvfit/FitSettings.h"
#include "uvfit/MotionHoldout.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {
void writeFloHeader(const fs::path& file, int32_t width, int32_t height, size_t floats) {
  std::ofstream out(file, std::ios::binary);
  const float tag = 202021.25f;
  out.write(reinterpret_cast<const char*>(&tag), 4);
  out.write(reinterpret_cast<const char*>(&width), 4);
  out.write(reinterpret_cast<const char*>(&height), 4);
  const std::vector<float> values(floats, std::numeric_limits<float>::quiet_NaN());
  out.write(reinterpret_cast<const char*>(values.data()), std::streamsize(floats * 4));
}

// The bytes of a small half-float EXR written at `file`, for a test to damage and write back.
std::string writtenExr(const fs::path& file) {
  writeImage(file, Image::make(8, 8, 3, 0.5f), PixelType::Half);
  return readTextFile(file);
}
}  // namespace

TEST(BadInput, FlowFilesDeclaringWhatTheyDoNotHoldAreRefused) {
  test::TempDir dir;
  writeFloHeader(dir / "huge.flo", 65536, 65536, 4);  // OpenCV would allocate 34 GB for it
  test::expectError([&] { readFlow(dir / "huge.flo"); }, "declares 65536x65536");
  writeFloHeader(dir / "negative.flo", -4, 2, 4);
  test::expectError([&] { readFlow(dir / "negative.flo"); }, "negative.flo");
  writeFloHeader(dir / "nan.flo", 2, 2, 8);  // the right size, but NaN vectors
  test::expectError([&] { readFlow(dir / "nan.flo"); }, "NaN");
}

TEST(BadInput, ImagesDeclaringMorePixelsThanTheLimitAreRefusedBeforeReading) {
  test::TempDir dir;
  writeImage(dir / "frame.png", Image::make(40, 30, 3, 0.5f), PixelType::UInt8);
  ::setenv("WEFT_MAX_IMAGE_PIXELS", "1000", 1);
  test::expectError([&] { readImage(dir / "frame.png"); }, "declares 40x30 pixels, more than");
  test::expectError([&] { readImageInfo(dir / "frame.png"); }, "frame.png");
  ::unsetenv("WEFT_MAX_IMAGE_PIXELS");
  EXPECT_EQ(readImage(dir / "frame.png").width, 40);
  EXPECT_EQ(maxImagePixels(), size_t(16384) * 16384);
}

TEST(BadInput, OpenExrHeadersDeclaringMoreThanTheFileHoldsAreRefusedBeforeReading) {
  test::TempDir dir;
  std::string bytes = writtenExr(dir / "normals.exr");
  // The first attribute's size field, after the magic and version, its name and its type: set
  // to 1.7 GB, which OpenEXR allocated before it found the file too short.
  const size_t name = 8, type = bytes.find('\0', name) + 1, size = bytes.find('\0', type) + 1;
  ASSERT_LT(size + 4, bytes.size());
  const uint32_t declared = 0x65676164;
  std::memcpy(&bytes[size], &declared, 4);
  writeTextAtomically(dir / "normals.exr", bytes);
  test::expectError([&] { readImage(dir / "normals.exr"); }, "normals.exr");
  test::expectError([&] { readImageInfo(dir / "normals.exr"); }, "more than the");
}

TEST(BadInput, PngChunksDeclaringMoreThanTheFileHoldsAreRefusedBeforeReading) {
  test::TempDir dir;
  writeImage(dir / "mask.png", Image::make(8, 8, 1, 1.0f), PixelType::UInt8);
  std::string bytes = readTextFile(dir / "mask.png");
  // A text chunk declaring 1.9 GB after the signature and the header chunk (8 + 25 bytes), as a
  // fuzzed input had it: libpng allocated that much before it found the file too short.
  const char text[] = "\x72\x00\x00\x7dtEXtoiio";
  bytes.insert(33, text, sizeof(text) - 1);
  writeTextAtomically(dir / "mask.png", bytes);
  test::expectError([&] { readImage(dir / "mask.png"); }, "chunk 'tEXt' declares 1912602749");
  test::expectError([&] { readImageInfo(dir / "mask.png"); }, "mask.png");
}

TEST(BadInput, AnOpenExrChannelListWithoutItsEndIsRefusedBeforeReading) {
  test::TempDir dir;
  std::string bytes = writtenExr(dir / "normals.exr");
  // The channel list's size field made one byte short, so that its closing null falls outside
  // it: the classic library then read the file's next bytes as more attributes.
  const size_t name = bytes.find(std::string("channels\0chlist\0", 16));
  ASSERT_NE(name, std::string::npos);
  uint32_t declared = 0;
  std::memcpy(&declared, &bytes[name + 16], 4);
  --declared;
  std::memcpy(&bytes[name + 16], &declared, 4);
  writeTextAtomically(dir / "normals.exr", bytes);
  test::expectError([&] { readImage(dir / "normals.exr"); }, "channel list without its end");
}

TEST(BadInput, AScanlineOpenExrCarryingATileDescriptionIsRefusedNotACrash) {
  test::TempDir dir;
  std::string bytes = writtenExr(dir / "normals.exr");
  // A "tiles" attribute (4x4 tiles, one level) added at the end of a scanline file's header:
  // OpenEXR's core library then sized its chunks as tiles and OIIO divided by zero reading it
  // (found by the fuzzer).
  const size_t at = test::exrHeaderEnd(bytes);
  const char tiles[] = "tiles\0tiledesc\0\x09\0\0\0\x04\0\0\0\x04\0\0\0\0";
  bytes.insert(at, tiles, sizeof(tiles) - 1);
  writeTextAtomically(dir / "normals.exr", bytes);
  test::expectError([&] { readImage(dir / "normals.exr"); }, "normals.exr");
}

TEST(BadInput, ClipSettingsOutOfRangeAreRefused) {
  test::TempDir dir;
  writeTextAtomically(dir / "clip.json", R"({"fps": 1e308})");
  test::expectError([&] { readClipSettings(dir / "clip.json"); }, "fps must be above 0");
  writeTextAtomically(dir / "clip.json", R"({"normals": [1, 2, 3]})");
  test::expectError([&] { readClipSettings(dir / "clip.json"); }, "clip.json");
}

TEST(BadInput, AReversedFrameRangeIsCalledReversed) {
  test::TempDir dir;
  test::makeSynthClip(dir / "clip", "sheet", 4, 32, 1);
  const Clip clip = Clip::open(dir / "clip");
  test::expectError([&] { lastFrameOf(clip, 9, 2); }, "is reversed");
  EXPECT_EQ(lastFrameOf(clip, 1, 2), 2);
  EXPECT_EQ(lastFrameOf(clip, 0, -1), 3);
}

TEST(BadInput, PlacementsAndSettingsThatGiveNoPictureAreRefused) {
  test::TempDir dir;
  writeImage(dir / "t.png", Image::make(8, 8, 3, 0.5f), PixelType::UInt8);
  const auto colors = ColorConfig::builtIn();
  TexturePlacement p;
  p.file = (dir / "t.png").string();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& [what, change] :
       std::vector<std::pair<std::string, std::function<void(TexturePlacement&)>>>{
           {"rotation", [&](TexturePlacement& q) { q.rotationDegrees = nan; }},
           {"rotation", [&](TexturePlacement& q) { q.rotationDegrees = 1e308; }},
           {"offset u", [&](TexturePlacement& q) { q.offsetU = nan; }},
           {"cm per repeat", [&](TexturePlacement& q) { q.cmPerRepeat = 1e-300; }}}) {
    TexturePlacement bad = p;
    change(bad);
    test::expectError([&] { FabricTexture(bad, *colors, dir / "cache"); }, what);
  }
  RenderSettings s;
  s.featherPixels = 1e9;
  test::expectError([&] { checkRenderSettings(s); }, "edge feather must be 0-256");
  s.featherPixels = 1.5;
  s.sequenceStart = 2147483645;
  test::expectError([&] { checkRenderSettings(s); }, "first number must be 0-99999999");
}

TEST(BadInput, MasksStoredAsLabelsZeroAndOneAreImportedAndEmptyOnesRefused) {
  test::TempDir dir;
  test::makeSynthClip(dir / "clip", "sheet", 2, 32, 1);
  const Image before = Clip::open(dir / "clip").mask(0);
  // What many ML tools write: 8-bit masks holding 0 and 1.
  for (int t = 0; t < 2; ++t) {
    Image labels = Image::make(32, 32, 1);
    for (int y = 8; y < 24; ++y)
      for (int x = 8; x < 24; ++x) labels.at(x, y) = 1.0f / 255;
    writeImage(dir / "labels" / (std::to_string(t) + ".png"), labels, PixelType::UInt8);
    writeImage(dir / "empty" / (std::to_string(t) + ".png"), Image::make(32, 32, 1),
               PixelType::UInt8);
  }
  ImportSettings masks;
  masks.layer = ImportLayer::Masks;
  test::expectError(
      [&] { runImport(dir / "empty", dir / "clip", masks, *ColorConfig::builtIn(), nullptr); },
      "every imported mask is empty");
  EXPECT_EQ(Clip::open(dir / "clip").mask(0).pixels, before.pixels);  // left as they were
  runImport(dir / "labels", dir / "clip", masks, *ColorConfig::builtIn(), nullptr);
  const Image mask = Clip::open(dir / "clip").mask(1);
  EXPECT_EQ(mask.at(16, 16), 1.0f);
  EXPECT_EQ(mask.at(2, 2), 0.0f);
}

// A job whose output cannot be made ends with the path and the system's reason, not an abort.
TEST(BadInput, AnOutputThatCannotBeMadeIsNamedWithTheReason) {
  test::TempDir dir;
  writeTextAtomically(dir / "taken", "a file, not a folder");
  const ProgramRun run = runProgram({WEFT_CLI_PATH, "fit", WEFT_DEFAULT_CLIP, "--iters", "1",
                                     "--out", (dir / "taken/result").string()},
                                    true);
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.output.find("taken"), std::string::npos) << run.output;
  EXPECT_EQ(readTextFile(dir / "taken"), "a file, not a folder");
}

TEST(BadInput, InfoFindsATruncatedFrameAndNormalsThatAreAllZero) {
  test::TempDir dir;
  test::makeSynthClip(dir / "clip", "sheet", 3, 32, 1);
  const Clip before = Clip::open(dir / "clip");
  ASSERT_TRUE(inspectClip(before, *ColorConfig::builtIn()).ok());
  const fs::path frame = before.framePath(1);
  const std::string bytes = readTextFile(frame);
  {
    std::ofstream cut(frame, std::ios::binary | std::ios::trunc);
    cut.write(bytes.data(), std::streamsize(bytes.size() / 2));
  }
  writeImage(before.layerPath(ClipLayer::Normals, 2), Image::make(32, 32, 3), PixelType::Float);
  const ClipReport report = inspectClip(Clip::open(dir / "clip"), *ColorConfig::builtIn());
  EXPECT_FALSE(report.ok());
  std::string problems;
  for (const std::string& p : report.problems) problems += p + "\n";
  EXPECT_NE(problems.find(frame.filename().string()), std::string::npos) << problems;
  EXPECT_NE(problems.find("every normal is zero"), std::string::npos) << problems;
}

// A gap in a sequence's numbering is a problem to info and a refusal to fit, which would tie the
// frames on either side of it with the flow as if they were neighbours.
TEST(BadInput, AFitRefusesASequenceWhoseNumberingJumps) {
  test::TempDir dir;
  test::makeSynthClip(dir / "clip", "sheet", 3, 32, 1);
  for (const char* folder : {"frames", "masks"}) {
    const fs::path from = dir / "clip" / folder / "000002.png";
    fs::rename(from, dir / "clip" / folder / "000005.png");
  }
  fs::remove_all(dir / "clip/normals");
  fs::remove_all(dir / "clip/densepose");
  const Clip clip = Clip::open(dir / "clip");
  EXPECT_EQ(numberingGap(clip), "frames/: numbering jumps before frame 5");
  FitSettings quick = FitSettings::named("preview");
  quick.iterations = 1;
  test::expectError([&] { runFit(clip, quick, dir / "fit", false, nullptr); },
                    "numbering jumps before frame 5: the flow would tie");
  EXPECT_FALSE(fs::exists(dir / "fit/settings.json"));
}

// Found while writing the fuzz targets: a fit result's settings.json that is not JSON reached the
// holdout-from-motion job as nlohmann's bare message, naming no file; and a UV map holding NaN
// coordinates was read, for the texture lookup to turn NaN into an integer.
TEST(BadInput, AResultsDamagedSettingsOrNonFiniteMapsAreRefusedNamingTheFile) {
  test::TempDir dir;
  test::makeSynthClip(dir / "clip", "sheet", 2, 32, 1);
  const Clip clip = Clip::open(dir / "clip");
  writeTextAtomically(dir / "fit/settings.json", "{\"iterations\": 3");
  test::expectError(
      [&] { runHoldoutFromMotion(clip, dir / "fit", MotionHoldoutSettings{}, nullptr); },
      (dir / "fit/settings.json").string() + ": malformed fit settings");
  std::vector<UvMap> maps = identityUvMaps(clip);
  maps[1].at(5, 7, 0) = std::numeric_limits<float>::quiet_NaN();
  maps[1].at(5, 7, 3) = 1;
  writeUvMaps(dir / "fit/uv", clip, maps);
  EXPECT_NO_THROW(readUvMap(dir / "fit/uv", clip, 0));
  test::expectError([&] { readUvMap(dir / "fit/uv", clip, 1); },
                    "000001.exr: holds NaN or infinite UV coordinates");
}
