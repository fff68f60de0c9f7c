#include "io/OpenExrPixels.h"

#include <Imath/half.h>
#include <OpenEXR/openexr.h>
#include <libdeflate.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <vector>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "common/Error.h"
#include "common/Parallel.h"

namespace fs = std::filesystem;

namespace weft {

namespace {

// ZIP's predictor stored each byte but the first as its difference from the byte before, plus
// 128 (mod 256): the bytes are the running sum of those differences.
void undoPredictor(uint8_t* bytes, size_t n) {
  if (n == 0) return;
  size_t i = 1;
  uint8_t previous = bytes[0];
#ifdef __SSE2__
  // Sixteen bytes at a time: their prefix sum in four shifted adds, plus the last sum before them.
  if (n >= 17) {
    const __m128i bias = _mm_set1_epi8(-128);
    __m128i carry = _mm_set1_epi8(char(previous));
    for (; i + 16 <= n; i += 16) {
      __m128i d = _mm_add_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(bytes + i)), bias);
      d = _mm_add_epi8(d, _mm_slli_si128(d, 1));
      d = _mm_add_epi8(d, _mm_slli_si128(d, 2));
      d = _mm_add_epi8(d, _mm_slli_si128(d, 4));
      d = _mm_add_epi8(d, _mm_slli_si128(d, 8));
      d = _mm_add_epi8(d, carry);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(bytes + i), d);
      // The last byte in every lane, for the next sixteen.
      __m128i last = _mm_unpackhi_epi8(d, d);
      last = _mm_unpackhi_epi16(last, last);
      carry = _mm_shuffle_epi32(last, 0xff);
    }
    previous = bytes[i - 1];
  }
#endif
  for (; i < n; ++i) previous = bytes[i] = uint8_t(previous + bytes[i] - 128);
}

// ZIP stored the first bytes of every pair, then the second bytes: n bytes back into pairs.
void interleave(const uint8_t* split, uint8_t* out, size_t n) {
  const uint8_t *first = split, *second = split + (n + 1) / 2;
  const size_t pairs = n / 2;
  for (size_t k = 0; k < pairs; ++k) {
    out[2 * k] = first[k];
    out[2 * k + 1] = second[k];
  }
  if (n % 2) out[n - 1] = first[pairs];
}

// Where the decoded pixels go in the image.
struct Layout {
  uint8_t* origin;  // the data window's first pixel in the image
  size_t rowBytes, pixelBytes;
  int firstY;                  // the data window's first line
  std::array<int, 4> place{};  // each stored channel's place among the image's
  bool half, uncompressed;
};

// One band of chunks: the layout, and its inflater with the buffer ZIP's bytes are inflated into
// before they are put back in order.
struct Band {
  const Layout& layout;
  libdeflate_decompressor* decompressor = libdeflate_alloc_decompressor();
  std::vector<uint8_t> inflated;
  explicit Band(const Layout& layout) : layout(layout) {}
  Band(const Band&) = delete;
  Band& operator=(const Band&) = delete;
  ~Band() { libdeflate_free_decompressor(decompressor); }
};

// The decode pipeline's step for ZIP and ZIPS chunks, in place of the core library's zlib one.
exr_result_t inflateZipChunk(exr_decode_pipeline_t* decode) {
  const uint64_t packed = decode->chunk.packed_size, unpacked = decode->chunk.unpacked_size;
  if (packed == unpacked) return EXR_ERR_SUCCESS;  // stored as it was: compressing did not pay
  Band& band = *static_cast<Band*>(decode->decoding_user_data);
  if (!band.decompressor) return EXR_ERR_OUT_OF_MEMORY;
  band.inflated.resize(unpacked);
  // Without an "actual size" to report, libdeflate fails unless the data fill `unpacked` exactly.
  if (libdeflate_zlib_decompress(band.decompressor, decode->packed_buffer, packed,
                                 band.inflated.data(), unpacked, nullptr) != LIBDEFLATE_SUCCESS)
    return EXR_ERR_CORRUPT_CHUNK;
  undoPredictor(band.inflated.data(), unpacked);
  interleave(band.inflated.data(), static_cast<uint8_t*>(decode->unpacked_buffer), unpacked);
  return EXR_ERR_SUCCESS;
}

// The pipeline's last step, in place of the core library's: a chunk's lines hold each channel's
// values in turn; they go to the image as floats, channels side by side. (OpenEXR 3.1's own
// routine for four half channels into floats puts them in reverse order.)
exr_result_t placeChunk(exr_decode_pipeline_t* decode) {
  const Layout& layout = static_cast<const Band*>(decode->decoding_user_data)->layout;
  // Data stored as they are must be all there: no decompressing step filled the rest.
  if (layout.uncompressed && decode->chunk.packed_size != decode->chunk.unpacked_size)
    return EXR_ERR_CORRUPT_CHUNK;
  const int width = decode->chunk.width, lines = decode->chunk.height;
  const size_t valueBytes = layout.half ? 2 : 4, step = layout.pixelBytes / sizeof(float);
  const uint8_t* from = static_cast<const uint8_t*>(decode->unpacked_buffer);
  for (int line = 0; line < lines; ++line) {
    uint8_t* row =
        layout.origin + size_t(decode->chunk.start_y + line - layout.firstY) * layout.rowBytes;
    for (int c = 0; c < decode->channel_count; ++c, from += valueBytes * width) {
      float* to = reinterpret_cast<float*>(row) + layout.place[c];
      if (layout.half) {
        for (int x = 0; x < width; ++x) {
          uint16_t bits;
          std::memcpy(&bits, from + 2 * x, 2);
          to[x * step] = imath_half_to_float(bits);
        }
      } else {
        for (int x = 0; x < width; ++x) std::memcpy(&to[x * step], from + 4 * x, 4);
      }
    }
  }
  return EXR_ERR_SUCCESS;
}

// The first error the core library reports for a file, for the message Weft gives.
struct Report {
  std::mutex lock;
  std::string message;
};

void keepFirstError(exr_const_context_t context, exr_result_t code, const char* message) {
  void* data = nullptr;
  if (exr_get_user_data(context, &data) != EXR_ERR_SUCCESS || !data) return;
  auto& report = *static_cast<Report*>(data);
  const std::lock_guard<std::mutex> lock(report.lock);
  if (report.message.empty())
    report.message = message ? message : exr_get_default_error_message(code);
}

struct Closer {
  void operator()(exr_context_t context) const { exr_finish(&context); }
};
using Context = std::unique_ptr<std::remove_pointer_t<exr_context_t>, Closer>;

}  // namespace

bool readPlainOpenExrPixels(const fs::path& path, Image& image, int x, int y) {
  Report report;
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.error_handler_fn = keepFirstError;
  init.user_data = &report;
  exr_context_t opened = nullptr;
  const auto damaged = [&](const std::string& why) {
    return Error(path.string() + ": the image is damaged or truncated (" +
                 (report.message.empty() ? why : report.message) + ")");
  };
  if (exr_start_read(&opened, path.string().c_str(), &init) != EXR_ERR_SUCCESS) {
    exr_finish(&opened);
    return false;  // OIIO, which opened it, says what is wrong
  }
  const Context context(opened);
  int parts = 0;
  exr_storage_t storage{};
  exr_compression_t compression{};
  const exr_attr_chlist_t* channels = nullptr;
  exr_attr_box2i_t window{};
  int32_t linesPerChunk = 0, chunks = 0;
  if (exr_get_count(opened, &parts) != EXR_ERR_SUCCESS || parts != 1 ||
      exr_get_storage(opened, 0, &storage) != EXR_ERR_SUCCESS || storage != EXR_STORAGE_SCANLINE ||
      exr_get_compression(opened, 0, &compression) != EXR_ERR_SUCCESS ||
      compression > EXR_COMPRESSION_ZIP ||
      exr_get_channels(opened, 0, &channels) != EXR_ERR_SUCCESS ||
      exr_get_data_window(opened, 0, &window) != EXR_ERR_SUCCESS ||
      exr_get_scanlines_per_chunk(opened, 0, &linesPerChunk) != EXR_ERR_SUCCESS ||
      exr_get_chunk_count(opened, 0, &chunks) != EXR_ERR_SUCCESS || linesPerChunk < 1)
    return false;
  // Each channel's place among the image's: R, G, B, A as present (OIIO's order for them).
  const int n = channels->num_channels;
  if (n != image.channels) return false;
  const exr_pixel_type_t type = channels->entries[0].pixel_type;
  std::array<size_t, 4> order{};  // each channel's letter's place in "RGBA"
  for (int c = 0; c < n; ++c) {
    const exr_attr_chlist_entry_t& entry = channels->entries[c];
    if (!entry.name.str || entry.name.length != 1 || entry.pixel_type != type ||
        entry.x_sampling != 1 || entry.y_sampling != 1)
      return false;
    order[c] = std::string("RGBA").find(entry.name.str[0]);
    if (order[c] == std::string::npos) return false;
  }
  std::array<int, 4> place{};
  for (int c = 0; c < n; ++c)
    for (int other = 0; other < n; ++other) place[c] += order[other] < order[c];
  if (type != EXR_PIXEL_HALF && type != EXR_PIXEL_FLOAT) return false;
  // One float channel without compression the core library reads straight into place, without
  // the placing step below: OIIO reads those.
  if (compression == EXR_COMPRESSION_NONE && type == EXR_PIXEL_FLOAT && n == 1) return false;
  const int64_t width = int64_t(window.max.x) - window.min.x + 1,
                height = int64_t(window.max.y) - window.min.y + 1;
  if (width < 1 || height < 1 || x < 0 || y < 0 || x + width > image.width ||
      y + height > image.height)
    return false;

  // The chunks on every core, a decode pipeline (and its buffers) per band of them.
  const size_t pixelBytes = size_t(n) * sizeof(float), rowBytes = pixelBytes * image.width;
  uint8_t* const origin = reinterpret_cast<uint8_t*>(&image.pixels[image.index(x, y)]);
  const Layout layout{origin,
                      rowBytes,
                      pixelBytes,
                      window.min.y,
                      place,
                      type == EXR_PIXEL_HALF,
                      compression == EXR_COMPRESSION_NONE};
  parallelRows(chunks, [&](int first, int last) {
    Band band(layout);
    exr_decode_pipeline_t decode = EXR_DECODE_PIPELINE_INITIALIZER;
    bool started = false;
    const auto fail = [&](const char* why) {
      if (started) exr_decoding_destroy(opened, &decode);
      return damaged(why);
    };
    for (int chunk = first; chunk < last; ++chunk) {
      exr_chunk_info_t info{};
      if (exr_read_scanline_chunk_info(opened, 0, window.min.y + chunk * linesPerChunk, &info) !=
          EXR_ERR_SUCCESS)
        throw fail("a block of scanlines cannot be found");
      if (started) {
        if (exr_decoding_update(opened, 0, &info, &decode) != EXR_ERR_SUCCESS)
          throw fail("a block of scanlines cannot be decoded");
      } else {
        if (exr_decoding_initialize(opened, 0, &info, &decode) != EXR_ERR_SUCCESS)
          throw fail("a block of scanlines cannot be decoded");
        started = true;
        // The core library picks its reading and decompressing steps by the channels' output,
        // which it needs described; its placing step and (for ZIP) its inflating are Weft's.
        for (int c = 0; c < decode.channel_count; ++c) {
          exr_coding_channel_info_t& channel = decode.channels[c];
          channel.decode_to_ptr = origin + size_t(place[c]) * sizeof(float);
          channel.user_pixel_stride = int32_t(pixelBytes);
          channel.user_line_stride = int32_t(rowBytes);
          channel.user_data_type = EXR_PIXEL_FLOAT;
          channel.user_bytes_per_element = sizeof(float);
        }
        if (exr_decoding_choose_default_routines(opened, 0, &decode) != EXR_ERR_SUCCESS)
          throw fail("a block of scanlines cannot be decoded");
        decode.decoding_user_data = &band;
        decode.unpack_and_convert_fn = placeChunk;
        if (compression == EXR_COMPRESSION_ZIP || compression == EXR_COMPRESSION_ZIPS)
          decode.decompress_fn = inflateZipChunk;
      }
      if (exr_decoding_run(opened, 0, &decode) != EXR_ERR_SUCCESS)
        throw fail("a block of scanlines cannot be decoded");
    }
    if (started) exr_decoding_destroy(opened, &decode);
  });
  return true;
}

}  // namespace weft
