#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <vector>

#include "ExpectError.h"
#include "ExrBytes.h"
#include "TempDir.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "io/ImageIO.h"

using namespace weft;

namespace {

// A 64x48 map that is 0 but in a 21x20 box at (20, 10), as writeImageCropped crops it.
Image garmentBox() {
  Image map = Image::make(64, 48, 4);
  for (int y = 10; y < 30; ++y)
    for (int x = 20; x < 41; ++x)
      for (int c = 0; c < 4; ++c) map.at(x, y, c) = float(x * 100 + y) + 0.25f * c;
  return map;
}

// Samples that an 8-bit or 16-bit file holds exactly.
Image pattern(int channels, PixelType type) {
  Image image = Image::make(13, 7, channels);
  image.storedType = type;
  const float levels = type == PixelType::UInt8 ? 255.0f : 65535.0f;
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    const float v = static_cast<float>((i * 7919) % 1000) / 999.0f;
    image.pixels[i] = type == PixelType::Float  ? v * 3.0f - 1.0f
                      : type == PixelType::Half ? std::round(v * 1024.0f) / 1024.0f
                                                : std::round(v * levels) / levels;
  }
  return image;
}

struct FormatCase {
  const char* extension;
  int channels;
  PixelType type;
};

std::string caseName(const testing::TestParamInfo<FormatCase>& info) {
  static const char* const types[] = {"u8", "u16", "half", "float"};
  return std::string(info.param.extension + 1) + "_" + std::to_string(info.param.channels) + "ch_" +
         types[static_cast<int>(info.param.type)];
}

class ImageRoundTrip : public testing::TestWithParam<FormatCase> {};

}  // namespace

TEST_P(ImageRoundTrip, IsExact) {
  const FormatCase c = GetParam();
  test::TempDir dir;
  const Image original = pattern(c.channels, c.type);
  const auto path = dir / (std::string("image") + c.extension);
  writeImage(path, original);
  const Image read = readImage(path);
  EXPECT_EQ(read.width, original.width);
  EXPECT_EQ(read.height, original.height);
  EXPECT_EQ(read.channels, original.channels);
  EXPECT_EQ(read.storedType, original.storedType);
  ASSERT_EQ(read.pixels.size(), original.pixels.size());
  for (size_t i = 0; i < read.pixels.size(); ++i)
    ASSERT_FLOAT_EQ(read.pixels[i], original.pixels[i]) << i;
  const ImageInfo info = readImageInfo(path);
  EXPECT_EQ(info.width, 13);
  EXPECT_EQ(info.channels, c.channels);
}

INSTANTIATE_TEST_SUITE_P(
    Formats, ImageRoundTrip,
    testing::Values(
        FormatCase{".png", 1, PixelType::UInt8}, FormatCase{".png", 2, PixelType::UInt8},
        FormatCase{".png", 3, PixelType::UInt8}, FormatCase{".png", 4, PixelType::UInt8},
        FormatCase{".png", 1, PixelType::UInt16}, FormatCase{".png", 3, PixelType::UInt16},
        FormatCase{".png", 4, PixelType::UInt16}, FormatCase{".tif", 1, PixelType::UInt8},
        FormatCase{".tif", 3, PixelType::UInt16}, FormatCase{".tif", 4, PixelType::Float},
        FormatCase{".exr", 1, PixelType::Float}, FormatCase{".exr", 2, PixelType::Float},
        FormatCase{".exr", 3, PixelType::Half}, FormatCase{".exr", 4, PixelType::Float}),
    caseName);

// 8-bit files are read as bytes and given their float values from a table: the values are OIIO's
// own conversion's, to the bit, for every level and channel.
TEST(ImageIO, EightBitFilesReadAsOiiosOwnConversion) {
  test::TempDir dir;
  for (const int channels : {1, 3, 4}) {
    const auto path = dir / ("levels" + std::to_string(channels) + ".png");
    {
      const std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path.string());
      ASSERT_TRUE(out);
      const OIIO::ImageSpec spec(256, 3, channels, OIIO::TypeDesc::UINT8);
      std::vector<uint8_t> codes(size_t(256) * 3 * channels);
      for (size_t i = 0; i < codes.size(); ++i) codes[i] = uint8_t((i * 37 + i / 256) % 256);
      ASSERT_TRUE(out->open(path.string(), spec));
      ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, codes.data()));
      ASSERT_TRUE(out->close());
    }
    OIIO::ImageSpec config;  // alpha as the file stores it, as readImage reads it
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path.string(), &config);
    ASSERT_TRUE(in);
    std::vector<float> oiio(size_t(256) * 3 * channels);
    ASSERT_TRUE(in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, oiio.data()));
    const Image read = readImage(path);
    EXPECT_EQ(read.storedType, PixelType::UInt8);
    ASSERT_EQ(read.pixels.size(), oiio.size());
    for (size_t i = 0; i < oiio.size(); ++i)
      ASSERT_EQ(read.pixels[i], oiio[i]) << channels << " " << i;
  }
}

// A map that is zero outside a part of it is stored as the box around that part; it reads back
// whole, and an OpenEXR file whose pixels lie partly outside its picture (another tool's) reads
// as the picture, the pixels outside it dropped.
TEST(ImageIO, ACroppedExrReadsBackWholeAndAForeignDataWindowIsPlaced) {
  test::TempDir dir;
  const Image map = garmentBox();
  writeImageCropped(dir / "cropped.exr", map, PixelType::Float);
  writeImage(dir / "whole.exr", map, PixelType::Float);
  EXPECT_EQ(readImage(dir / "cropped.exr").pixels, map.pixels);
  EXPECT_EQ(readImageInfo(dir / "cropped.exr").width, 64);
  {
    auto input = OIIO::ImageInput::open((dir / "cropped.exr").string());
    ASSERT_TRUE(input);
    const OIIO::ImageSpec& spec = input->spec();
    EXPECT_EQ(std::vector<int>({spec.x, spec.y, spec.width, spec.height}),
              std::vector<int>({20, 10, 21, 20}));
  }
  Image zeros = Image::make(16, 8, 2);
  writeImageCropped(dir / "zeros.exr", zeros, PixelType::Float);
  EXPECT_EQ(readImage(dir / "zeros.exr").pixels, zeros.pixels);
  // 8x6 pixels at (-2, 3) of a 6x6 picture whose origin is (1, 1).
  OIIO::ImageSpec spec(8, 6, 1, OIIO::TypeDesc::FLOAT);
  spec.x = -2, spec.y = 3, spec.full_x = 1, spec.full_y = 1, spec.full_width = 6,
  spec.full_height = 6;
  std::vector<float> stored(48);
  for (int i = 0; i < 48; ++i) stored[i] = float(i + 1);
  auto out = OIIO::ImageOutput::create((dir / "foreign.exr").string());
  ASSERT_TRUE(out->open((dir / "foreign.exr").string(), spec));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, stored.data()));
  ASSERT_TRUE(out->close());
  const Image read = readImage(dir / "foreign.exr");
  ASSERT_EQ(read.width, 6);
  ASSERT_EQ(read.height, 6);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 6; ++x) {
      // Picture pixel (x, y) is file pixel (x + 1, y + 1), stored pixel (x + 3, y - 2).
      const int sx = x + 3, sy = y - 2;
      const float expected = sx >= 0 && sx < 8 && sy >= 0 && sy < 6 ? stored[sy * 8 + sx] : 0.0f;
      EXPECT_EQ(read.at(x, y), expected) << x << "," << y;
    }
}

// A frame read into the memory of another (readImage's storage, as the render reads frame after
// frame) is the same as one read fresh, in that memory: the pixels around a data window are
// cleared, not left as they were. (ExrFilesOfEveryCompressionReadBackExactly reads every EXR
// decoder's files so too.)
TEST(ImageIO, AnImageReadIntoAnothersMemoryIsTheSameAsOneReadFresh) {
  test::TempDir dir;
  const Image map = garmentBox();
  writeImageCropped(dir / "cropped.exr", map, PixelType::Float);
  Image colour = Image::make(64, 48, 3);
  for (size_t i = 0; i < colour.pixels.size(); ++i) colour.pixels[i] = float(i % 256) / 255.0f;
  writeImage(dir / "frame.png", colour, PixelType::UInt8);
  for (const char* name : {"cropped.exr", "frame.png"}) {
    const Image fresh = readImage(dir / name);
    Image storage = Image::make(80, 60, 4, 7.0f);  // another frame's values, and more of them
    const float* memory = storage.pixels.data();
    const Image reused = readImage(dir / name, std::move(storage));
    EXPECT_EQ(reused.pixels.data(), memory) << name;
    EXPECT_EQ(reused.width, fresh.width) << name;
    EXPECT_EQ(reused.channels, fresh.channels) << name;
    EXPECT_EQ(reused.storedType, fresh.storedType) << name;
    EXPECT_EQ(reused.pixels, fresh.pixels) << name;
  }
}

// Plain scanline EXRs are decoded by Weft through OpenEXR's core library (OpenExrPixels.h), the
// rest by OIIO: both must give back exactly the pixels written, placed by the data window,
// whatever the compression. ZIPS holds a line per chunk, ZIP 16: 29 lines make 29 and 2.
TEST(ImageIO, ExrFilesOfEveryCompressionReadBackExactly) {
  test::TempDir dir;
  for (const char* compression : {"none", "rle", "zips", "zip", "piz", "pxr24"})
    for (const OIIO::TypeDesc type : {OIIO::TypeDesc::HALF, OIIO::TypeDesc::FLOAT})
      for (int channels : {1, 3, 4}) {
        // 37x29 pixels at (5, 7) of a 50x40 picture; half-exact values (k / 64), negative too.
        OIIO::ImageSpec spec(37, 29, channels, type);
        spec.x = 5, spec.y = 7, spec.full_width = 50, spec.full_height = 40;
        spec.attribute("compression", compression);
        std::vector<float> stored(size_t(37) * 29 * channels);
        for (size_t i = 0; i < stored.size(); ++i)
          stored[i] = float(int(i * 7919 % 4001) - 2000) / 64;
        const auto path =
            dir / (std::string(compression) + type.c_str() + std::to_string(channels) + ".exr");
        auto out = OIIO::ImageOutput::create(path.string());
        ASSERT_TRUE(out->open(path.string(), spec));
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, stored.data()));
        out->close();
        // pxr24 rounds floats to 24 bits: its values are what the classic reader gives.
        if (std::string(compression) == "pxr24" && type == OIIO::TypeDesc::FLOAT) {
          auto in = OIIO::ImageInput::open(path.string());
          ASSERT_TRUE(in &&
                      in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, stored.data()));
        }
        const Image image = readImage(path);
        // Read into another image's memory, as the render reads frame after frame: the same.
        EXPECT_EQ(readImage(path, Image::make(60, 50, 4, 7.0f)).pixels, image.pixels) << path;
        ASSERT_EQ(image.width, 50);
        ASSERT_EQ(image.channels, channels);
        size_t wrong = 0;
        for (int y = 0; y < 40; ++y)
          for (int x = 0; x < 50; ++x)
            for (int c = 0; c < channels; ++c) {
              const bool inside = x >= 5 && x < 42 && y >= 7 && y < 36;
              const float expected =
                  inside ? stored[(size_t(y - 7) * 37 + (x - 5)) * channels + c] : 0.0f;
              wrong += image.at(x, y, c) != expected;
            }
        EXPECT_EQ(wrong, 0u) << path;
      }
}

// The channels of a plain EXR come in the order OIIO gives them (R, G, B, A as present, whatever
// order the file lists them in), for every set of them Weft's decoder takes.
TEST(ImageIO, PlainExrChannelsComeInOiiosOrder) {
  test::TempDir dir;
  const std::vector<std::vector<std::string>> sets = {
      {"R"}, {"A"}, {"G", "R"}, {"R", "A"}, {"B", "G", "R"}, {"R", "G", "B", "A"}, {"A", "B", "G"}};
  for (const char* compression : {"none", "zip"})
    for (const OIIO::TypeDesc type : {OIIO::TypeDesc::HALF, OIIO::TypeDesc::FLOAT})
      for (const auto& names : sets) {
        const int channels = int(names.size());
        OIIO::ImageSpec spec(19, 40, channels, type);
        spec.channelnames = names;
        spec.alpha_channel = -1;
        spec.attribute("compression", compression);
        std::vector<float> stored(size_t(19) * 40 * channels);
        for (size_t i = 0; i < stored.size(); ++i) stored[i] = float(int(i * 31 % 257) - 128) / 32;
        std::string file = std::string(compression) + type.c_str();
        for (const auto& name : names) file += name;
        const auto path = dir / (file + ".exr");
        auto out = OIIO::ImageOutput::create(path.string());
        ASSERT_TRUE(out->open(path.string(), spec));
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, stored.data()));
        out->close();
        auto in = OIIO::ImageInput::open(path.string());
        ASSERT_TRUE(in);
        std::vector<float> expected(stored.size());
        ASSERT_TRUE(in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, expected.data()));
        const Image image = readImage(path);
        ASSERT_EQ(image.channels, channels);
        EXPECT_EQ(image.pixels, expected) << path;
      }
}

// Damaged ZIP data in a plain EXR are an error naming the file, not a crash or wrong pixels.
TEST(ImageIO, DamagedZipDataInAnExrAreAnErrorNamingTheFile) {
  test::TempDir dir;
  Image image = Image::make(64, 48, 4);
  for (size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = float(i % 97) / 7;
  writeImage(dir / "uv.exr", image, PixelType::Float);
  std::string bytes = readTextFile(dir / "uv.exr");
  // The last quarter of the file is compressed pixels: scrambled, then cut short.
  for (size_t i = bytes.size() * 3 / 4; i < bytes.size(); i += 7) bytes[i] = char(bytes[i] ^ 0x5a);
  writeTextAtomically(dir / "uv.exr", bytes);
  test::expectError([&] { readImage(dir / "uv.exr"); }, "uv.exr: the image is damaged");
  writeTextAtomically(dir / "cut.exr", bytes.substr(0, bytes.size() - 100));
  test::expectError([&] { readImage(dir / "cut.exr"); }, "cut.exr");
}

// An uncompressed EXR whose first block of scanlines says it holds fewer bytes than its lines
// need is an error naming the file, not pixels made of whatever memory held before.
TEST(ImageIO, AnUncompressedExrBlockCutShortIsAnErrorNamingTheFile) {
  test::TempDir dir;
  OIIO::ImageSpec spec(16, 8, 4, OIIO::TypeDesc::FLOAT);
  spec.attribute("compression", "none");
  const std::vector<float> values(size_t(16) * 8 * 4, 0.25f);
  const auto path = dir / "passes.exr";
  auto out = OIIO::ImageOutput::create(path.string());
  ASSERT_TRUE(out->open(path.string(), spec));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, values.data()));
  out->close();
  EXPECT_EQ(readImage(path).pixels, values);
  std::string bytes = readTextFile(path);
  // The table of the blocks' offsets follows the header; each block starts with its line and
  // the size of its data.
  uint64_t first = 0;
  std::memcpy(&first, &bytes[test::exrHeaderEnd(bytes) + 1], 8);
  ASSERT_LT(first + 8, bytes.size());
  int32_t size = 0;
  std::memcpy(&size, &bytes[first + 4], 4);
  ASSERT_EQ(size, 16 * 4 * 4);  // one line of four float channels
  size -= 8;
  std::memcpy(&bytes[first + 4], &size, 4);
  writeTextAtomically(path, bytes);
  test::expectError([&] { readImage(path); }, "passes.exr");
}

TEST(ImageIO, JpegIsCloseAndEightBit) {
  test::TempDir dir;
  Image image = Image::make(32, 32, 3, 0.5f);
  image.storedType = PixelType::Float;  // JPEG can only hold 8 bits: the writer narrows it
  writeImage(dir / "a.jpg", image);
  const Image read = readImage(dir / "a.jpg");
  EXPECT_EQ(read.storedType, PixelType::UInt8);
  for (float v : read.pixels) EXPECT_NEAR(v, 0.5f, 2.0f / 255.0f);
}

TEST(ImageIO, PngOfFloatImageBecomesSixteenBit) {
  test::TempDir dir;
  Image image = Image::make(4, 4, 3, 0.25f);
  writeImage(dir / "a.png", image);
  EXPECT_EQ(readImage(dir / "a.png").storedType, PixelType::UInt16);
}

TEST(ImageIO, MissingFileIsNamed) {
  test::expectError([] { readImage("/nonexistent/frame.png"); },
                    "/nonexistent/frame.png: file not found");
}

TEST(ImageIO, UnreadableFileIsNamed) {
  test::TempDir dir;
  writeTextAtomically(dir / "junk.png", "this is not a png");
  try {
    readImage(dir / "junk.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("junk.png: cannot read the image"), std::string::npos)
        << e.what();
  }
}

TEST(ImageIO, TruncatedFilesAreRejected) {
  test::TempDir dir;
  Image image = Image::make(64, 64, 3);
  for (size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = ((i * 37) % 256) / 255.0f;
  image.storedType = PixelType::UInt8;
  for (const char* name : {"t.png", "t.jpg", "t.exr", "t.tif"}) {
    const auto path = dir / name;
    writeImage(path, image);
    const auto size = std::filesystem::file_size(path);
    std::filesystem::resize_file(path, size / 2);
    try {
      readImage(path);
      ADD_FAILURE() << name << " read although truncated";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
}

TEST(ImageIO, WritingAnUnknownFormatIsAnError) {
  test::TempDir dir;
  EXPECT_THROW(writeImage(dir / "a.nosuchformat", Image::make(2, 2, 3)), Error);
  EXPECT_THROW(writeImage(dir / "a.png", Image{}), Error);
}

TEST(ImageIO, KnowsImageExtensions) {
  EXPECT_TRUE(isImageFile("a.png"));
  EXPECT_TRUE(isImageFile("a.EXR"));
  EXPECT_TRUE(isImageFile("a.jpeg"));
  EXPECT_TRUE(isImageFile("a.tif"));
  EXPECT_FALSE(isImageFile("a.flo"));
  EXPECT_FALSE(isImageFile("clip.json"));
}
