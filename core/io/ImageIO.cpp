#include "io/ImageIO.h"

#include <OpenImageIO/Imath.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/typedesc.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>

#include "common/AtomicFile.h"
#include "common/Error.h"
#include "common/Parallel.h"
#include "io/OpenExrPixels.h"

namespace fs = std::filesystem;
using namespace OIIO;

namespace weft {

namespace {

constexpr const char* kColorSpaceAttribute = "colorSpace";

PixelType fromOiio(TypeDesc type) {
  switch (type.basetype) {
    case TypeDesc::UINT8:
    case TypeDesc::INT8:
      return PixelType::UInt8;
    case TypeDesc::UINT16:
    case TypeDesc::INT16:
      return PixelType::UInt16;
    case TypeDesc::HALF:
      return PixelType::Half;
    default:
      return PixelType::Float;
  }
}

TypeDesc toOiio(PixelType type) {
  switch (type) {
    case PixelType::UInt8:
      return TypeDesc::UINT8;
    case PixelType::UInt16:
      return TypeDesc::UINT16;
    case PixelType::Half:
      return TypeDesc::HALF;
    case PixelType::Float:
      return TypeDesc::FLOAT;
  }
  return TypeDesc::FLOAT;
}

std::string lowerExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// Formats without float samples get the deepest integer type they hold.
PixelType supportedType(const fs::path& path, PixelType wanted) {
  const std::string ext = lowerExtension(path);
  if (ext == ".jpg" || ext == ".jpeg") return PixelType::UInt8;
  if (ext == ".png" && (wanted == PixelType::Half || wanted == PixelType::Float))
    return PixelType::UInt16;
  return wanted;
}

// An OpenEXR channel list of `size` bytes at `in`: whether its closing null lies inside that
// size, and whether it names only R, G, B and A, each half or float and sampled at every pixel.
struct ChannelList {
  bool ends = false, plain = false;
};
ChannelList readChannelList(std::ifstream& in, uint64_t size) {
  std::string list(size, '\0');
  if (!in.read(list.data(), std::streamsize(size))) return {};
  bool plain = true;
  size_t at = 0, channels = 0;
  while (at < list.size() && list[at] != 0) {
    const size_t end = list.find('\0', at);
    if (end == std::string::npos || end + 17 > list.size()) return {};  // a channel cut short
    const std::string name = list.substr(at, end - at);
    int32_t type = 0, xSampling = 0, ySampling = 0;
    std::memcpy(&type, &list[end + 1], 4);  // OpenEXR is little-endian, as this machine
    std::memcpy(&xSampling, &list[end + 9], 4);
    std::memcpy(&ySampling, &list[end + 13], 4);
    if (name.size() != 1 || std::string("RGBA").find(name[0]) == std::string::npos ||
        (type != 1 && type != 2) || xSampling != 1 || ySampling != 1)
      plain = false;
    at = end + 17, ++channels;
  }
  const bool ends = at < list.size();
  return {ends, ends && plain && channels >= 1 && channels <= 4};
}

// OpenEXR gives each header attribute the memory its size field declares before it reads the
// value, so a damaged size took gigabytes and seconds on the way to "unexpected end of file".
// Each declared size is checked against the bytes the file holds first. Returns whether the file
// is one that Weft decodes itself (readPlainOpenExrPixels takes its pixels).
bool checkOpenExrHeaders(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char start[8];
  if (!in.read(reinterpret_cast<char*>(start), 8)) return false;
  if (start[0] != 0x76 || start[1] != 0x2f || start[2] != 0x31 || start[3] != 0x01) return false;
  const bool multipart = start[5] & 0x10;  // bit 12 of the version field
  // Bits 9 (tiles), 10 (long names), 11 (deep) and 12 (parts) of the version field.
  bool plain = (start[5] & 0x1e) == 0, rgba = false, knownCompression = false;
  const auto fail = [&](const std::string& why) {
    throw Error(path.string() + ": not a readable OpenEXR file (its header " + why + ")");
  };
  std::error_code ec;
  const uint64_t fileSize = fs::file_size(path, ec);
  const auto readName = [&](std::string& name) {
    name.clear();
    for (char c; in.get(c);) {
      if (c == 0) return;
      if (name.size() == 255) fail("holds a name longer than 255 characters");
      name += c;
    }
    fail("ends early");
  };
  // A file holds one header, or with the multipart flag a list of them ended by an empty one.
  for (bool more = true; more;) {
    int attributes = 0;
    for (std::string name, type;; ++attributes) {
      readName(name);
      if (name.empty()) break;
      readName(type);
      unsigned char size[4];
      if (!in.read(reinterpret_cast<char*>(size), 4)) fail("ends early");
      const uint64_t declared = uint64_t(size[0]) | uint64_t(size[1]) << 8 |
                                uint64_t(size[2]) << 16 | uint64_t(size[3]) << 24;
      const uint64_t left = fileSize - uint64_t(in.tellg());
      if (declared > left)
        fail("says attribute '" + name + "' holds " + std::to_string(declared) +
             " bytes, more than the " + std::to_string(left) + " left in the file");
      const std::streampos value = in.tellg();
      if (name == "compression" && type == "compression" && declared == 1) {
        char code = 0;
        in.get(code);
        knownCompression = code >= 0 && code <= 3;  // none, RLE, ZIPS, ZIP
      } else if (name == "channels" && type == "chlist") {
        // The list ends with its own null inside the declared size. Without it the classic
        // library reads on for the null and then takes the next bytes as attributes (a fuzzed
        // file made it allocate a 1.2 GB string), where this walk takes them as the header's end.
        const ChannelList channels = readChannelList(in, declared);
        if (!channels.ends) fail("has a channel list without its end");
        rgba = channels.plain;
      } else if (name == "tiles") {
        // The core library sizes a part's chunks by its tile description where one is present
        // but reads it by the version field's scanline flag: a scanline file that also carries
        // one divided by zero in OIIO's reader of it (a fuzzed input). It goes to OIIO's classic
        // reader, which refuses it.
        plain = false;
      }
      in.seekg(value + std::streamoff(declared));
    }
    more = multipart && attributes > 0;
  }
  return plain && rgba && knownCompression;
}

// libpng, like OpenEXR, takes the memory a chunk's length field declares before it reads the
// chunk: a damaged length took gigabytes on the way to "hit end of file" (a fuzzed input). Each
// chunk's length is checked against the bytes the file holds first.
void checkPngChunks(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  unsigned char start[8];
  // Not a PNG by its first bytes: whichever reader takes it says what it is.
  if (!in.read(reinterpret_cast<char*>(start), 8) || std::memcmp(start, kSignature, 8) != 0) return;
  std::error_code ec;
  const uint64_t fileSize = fs::file_size(path, ec);
  for (unsigned char head[8]; in.read(reinterpret_cast<char*>(head), 8);) {
    const uint64_t length = uint64_t(head[0]) << 24 | uint64_t(head[1]) << 16 |
                            uint64_t(head[2]) << 8 | uint64_t(head[3]);
    const std::string type(reinterpret_cast<const char*>(head + 4), 4);
    const uint64_t left = fileSize - uint64_t(in.tellg());
    if (length + 4 > left)  // the data and its CRC
      throw Error(path.string() + ": not a readable PNG file (its chunk '" + type + "' declares " +
                  std::to_string(length) + " bytes, more than the " + std::to_string(left) +
                  " left in the file: damaged or truncated)");
    if (type == "IEND") return;
    in.seekg(std::streamoff(length + 4), std::ios::cur);
  }
}

// Opens the image for OIIO to read; `plainExr`, where given, says whether it is a plain scanline
// OpenEXR file (checkOpenExrHeaders), whose pixels Weft decodes itself (readPlainOpenExrPixels).
std::unique_ptr<ImageInput> openInput(const fs::path& path, bool* plainExrFile = nullptr) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string() + ": file not found");
  const bool plainExr = checkOpenExrHeaders(path);
  if (plainExrFile) *plainExrFile = plainExr;
  checkPngChunks(path);
  // Alpha stays as the file stores it (PNG: unassociated), so reading and writing round-trip.
  ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto input = ImageInput::open(path.string(), &config);
  if (!input) {
    throw Error(path.string() + ": cannot read the image (" + OIIO::geterror() + ")");
  }
  return input;
}

}  // namespace

size_t maxImagePixels() {
  if (const char* env = std::getenv("WEFT_MAX_IMAGE_PIXELS"); env && *env) {
    char* end = nullptr;
    const unsigned long long value = std::strtoull(env, &end, 10);
    if (end && *end == 0 && value > 0) return size_t(value);
  }
  return size_t(16384) * 16384;
}

namespace {
// A header's size is checked before anything is allocated for it: a damaged or hostile file must
// not take the machine's memory (or abort the program) on the way to an error.
void checkDeclaredSize(const fs::path& path, const ImageSpec& spec) {
  // An OpenEXR file's pixels (its data window) may be a part of its picture (its display
  // window), or more: both are allocated.
  for (const auto& [w, h] :
       {std::pair{spec.full_width, spec.full_height}, std::pair{spec.width, spec.height}}) {
    if (w <= 0 || h <= 0)
      throw Error(path.string() + ": the image declares no pixels (" + std::to_string(w) + "x" +
                  std::to_string(h) + ")");
    if (uint64_t(w) * uint64_t(h) > maxImagePixels())
      throw Error(path.string() + ": the image declares " + std::to_string(w) + "x" +
                  std::to_string(h) + " pixels, more than Weft reads (" +
                  std::to_string(maxImagePixels()) + "; set WEFT_MAX_IMAGE_PIXELS for more)");
  }
}
}  // namespace

ImageInfo readImageInfo(const fs::path& path) {
  auto input = openInput(path);
  const ImageSpec& spec = input->spec();
  checkDeclaredSize(path, spec);
  return {spec.full_width, spec.full_height, spec.nchannels, fromOiio(spec.format)};
}

float eightBitLevel(int k) {
  const uint8_t code = uint8_t(std::clamp(k, 0, 255));
  float value = 0;
  OIIO::convert_pixel_values(OIIO::TypeDesc::UINT8, &code, OIIO::TypeDesc::FLOAT, &value, 1);
  return value;
}

Image readImage(const fs::path& path, Image storage) {
  bool plainExr = false;
  auto input = openInput(path, &plainExr);
  const ImageSpec& spec = input->spec();
  checkDeclaredSize(path, spec);
  if (spec.nchannels < 1 || spec.nchannels > 4) {
    throw Error(path.string() + ": has " + std::to_string(spec.nchannels) +
                " channels; Weft reads images of 1 to 4 channels");
  }
  // The picture is the display window; the stored pixels (the data window) go where they lie
  // in it, zero elsewhere (an OpenEXR file written with a box around its content, as Nuke and
  // writeImageCropped write them).
  Image image =
      Image::reusing(std::move(storage), spec.full_width, spec.full_height, spec.nchannels);
  image.storedType = fromOiio(spec.format);
  const int n = spec.nchannels;
  const int64_t dx = int64_t(spec.x) - spec.full_x, dy = int64_t(spec.y) - spec.full_y;
  const bool inside =
      dx >= 0 && dy >= 0 && dx + spec.width <= image.width && dy + spec.height <= image.height;
  // 0 around the stored pixels, which the reads below write.
  if (inside)
    clearOutside(image, int(dx), int(dy), spec.width, spec.height);
  else
    clearOutside(image, 0, 0, 0, 0);
  bool ok = true;
  // The file's own values, read as stored and turned into floats by `toFloat` on every core.
  const auto readStored = [&](auto stored, TypeDesc type, auto toFloat) {
    std::vector<decltype(stored)> values(size_t(spec.width) * spec.height * n);
    ok = input->read_image(0, 0, 0, n, type, values.data());
    const size_t rowValues = size_t(spec.width) * n;
    parallelRows(spec.height, [&](int first, int last) {
      for (int y = first; y < last; ++y) {
        const auto* from = &values[size_t(y) * rowValues];
        float* to = &image.pixels[image.index(int(dx), int(dy) + y)];
        for (size_t i = 0; i < rowValues; ++i) to[i] = toFloat(from[i]);
      }
    });
  };
  if (inside && plainExr && readPlainOpenExrPixels(path, image, int(dx), int(dy))) {
    // Weft's own UV maps, normals and passes: decoded by OpenEXR's core library, ZIP data
    // inflated by libdeflate (OpenExrPixels.h).
  } else if (inside && spec.format == TypeDesc::UINT8) {
    // 8-bit files (most frames and masks) take their float values from a table of OIIO's own
    // 256: the same values as its conversion, at a fraction of its time.
    float level[256];
    for (int k = 0; k < 256; ++k) level[k] = eightBitLevel(k);
    readStored(uint8_t(0), TypeDesc::UINT8, [&](uint8_t code) { return level[code]; });
  } else if (inside && spec.format == TypeDesc::HALF) {
    // Half floats (normal maps) convert exactly; through OIIO's own conversion a 1080p normal
    // map's read took 42 ms on one core instead of 36.
    readStored(half(0), TypeDesc::HALF, [](half value) { return float(value); });
  } else if (inside) {
    ok =
        input->read_image(0, 0, 0, n, TypeDesc::FLOAT, &image.pixels[image.index(int(dx), int(dy))],
                          n * sizeof(float), image.width * n * sizeof(float));
  } else {
    std::vector<float> stored(size_t(spec.width) * spec.height * n);
    ok = input->read_image(0, 0, 0, n, TypeDesc::FLOAT, stored.data());
    for (int64_t y = std::max<int64_t>(0, dy);
         ok && y < std::min<int64_t>(image.height, dy + spec.height); ++y)
      for (int64_t x = std::max<int64_t>(0, dx);
           x < std::min<int64_t>(image.width, dx + spec.width); ++x)
        std::copy_n(&stored[(size_t(y - dy) * spec.width + size_t(x - dx)) * n], n,
                    &image.pixels[image.index(int(x), int(y))]);
  }
  // Decoders report damaged data (a truncated PNG or JPEG) as errors or warnings in geterror().
  const std::string message = input->geterror();
  if (!ok || !message.empty()) {
    throw Error(path.string() + ": the image is damaged or truncated (" +
                (message.empty() ? std::string("read failed") : message) + ")");
  }
  return image;
}

namespace {
// writeImage of the box (x, y, w, h) of `image` alone, as the data window of a picture the
// image's size (formats without one store the whole image).
void writeWindow(const fs::path& path, const Image& image, std::optional<PixelType> type,
                 const ColorLabel& label, int x, int y, int w, int h) {
  auto output = ImageOutput::create(path.string());
  if (!output) {
    throw Error(path.string() + ": no image writer for this file type (" + OIIO::geterror() + ")");
  }
  const PixelType stored = supportedType(path, type.value_or(image.storedType));
  ImageSpec spec(w, h, image.channels, toOiio(stored));
  spec.x = x, spec.y = y;
  spec.full_width = image.width, spec.full_height = image.height;
  if (image.channels == 1) spec.channelnames = {"Y"};
  if (image.channels == 4 || image.channels == 2) {
    spec.alpha_channel = image.channels - 1;
    spec.attribute("oiio:UnassociatedAlpha", 1);
  }
  if (stored == PixelType::Half || stored == PixelType::Float) spec.attribute("compression", "zip");
  // OIIO 2.4 keeps its own "oiio:ColorSpace" out of EXR headers (and reads every EXR back as
  // "Linear"), so the name goes into a plain string attribute beside the chromaticities.
  if (lowerExtension(path) == ".exr") {
    if (!label.colorSpace.empty()) spec.attribute(kColorSpaceAttribute, label.colorSpace);
    if (label.chromaticities)
      spec.attribute("chromaticities", TypeDesc(TypeDesc::FLOAT, 8), label.chromaticities->data());
  }
  writeAtomically(path, [&](const fs::path& temporary) {
    if (!output->open(temporary.string(), spec) ||
        !output->write_image(TypeDesc::FLOAT, &image.pixels[image.index(x, y)],
                             image.channels * sizeof(float),
                             image.width * image.channels * sizeof(float)) ||
        !output->close()) {
      throw Error(path.string() + ": cannot write the image (" + output->geterror() + ")");
    }
    // OIIO's PNG writer reports success when the disk fills under it, leaving a truncated file:
    // on a disk that is now full or nearly, the file must read back whole.
    if (!diskProblem(temporary).empty()) {
      try {
        readImage(temporary);
      } catch (const Error&) {
        throw Error(path.string() + ": cannot write the image (it came out incomplete)");
      }
    }
  });
}
}  // namespace

void writeImage(const fs::path& path, const Image& image, std::optional<PixelType> type,
                const ColorLabel& label) {
  if (image.empty() || image.channels < 1 || image.channels > 4)
    throw Error(path.string() + ": nothing to write (empty image or unsupported channel count)");
  writeWindow(path, image, type, label, 0, 0, image.width, image.height);
}

void writeImageCropped(const fs::path& path, const Image& image, std::optional<PixelType> type,
                       const ColorLabel& label) {
  if (image.empty() || image.channels < 1 || image.channels > 4)
    throw Error(path.string() + ": nothing to write (empty image or unsupported channel count)");
  if (lowerExtension(path) != ".exr") return writeImage(path, image, type, label);
  int x0 = image.width, y0 = image.height, x1 = 0, y1 = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const float* p = &image.pixels[image.index(x, y)];
      if (std::all_of(p, p + image.channels, [](float v) { return v == 0.0f; })) continue;
      x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x + 1),
      y1 = std::max(y1, y + 1);
    }
  if (x1 <= x0) x0 = y0 = 0, x1 = y1 = 1;  // nothing but zeros: one pixel of them
  writeWindow(path, image, type, label, x0, y0, x1 - x0, y1 - y0);
}

ColorLabel readColorLabel(const fs::path& path) {
  auto input = openInput(path);
  const ImageSpec& spec = input->spec();
  ColorLabel label;
  label.colorSpace = spec.get_string_attribute(kColorSpaceAttribute);
  std::array<float, 8> xy;
  if (spec.getattribute("chromaticities", TypeDesc(TypeDesc::FLOAT, 8), xy.data()))
    label.chromaticities = xy;
  return label;
}

bool isImageFile(const fs::path& path) {
  static const std::set<std::string> extensions = [] {
    std::set<std::string> result;
    std::string list;
    OIIO::getattribute("extension_list", list);
    // Format: "tiff:tif,tiff;png:png;..."
    size_t start = 0;
    while (start < list.size()) {
      size_t end = list.find(';', start);
      if (end == std::string::npos) end = list.size();
      const std::string entry = list.substr(start, end - start);
      const size_t colon = entry.find(':');
      start = end + 1;
      // OIIO's FFmpeg reader opens movies too; those are videos to Weft (VideoReader), not images.
      if (colon != std::string::npos && entry.substr(0, colon) == "ffmpeg") continue;
      std::string exts = colon == std::string::npos ? entry : entry.substr(colon + 1);
      size_t s = 0;
      while (s <= exts.size()) {
        size_t e = exts.find(',', s);
        if (e == std::string::npos) e = exts.size();
        if (e > s) result.insert("." + exts.substr(s, e - s));
        s = e + 1;
      }
    }
    return result;
  }();
  return extensions.count(lowerExtension(path)) > 0;
}

}  // namespace weft
