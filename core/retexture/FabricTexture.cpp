#include "retexture/FabricTexture.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "color/ColorConfig.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "common/JsonFields.h"
#include "io/ImageIO.h"
#include "retexture/MipFilter.h"

namespace fs = std::filesystem;

namespace weft {

namespace {
struct Fields {
  template <typename S, typename F>
  void operator()(S& s, F&& f) const {
    f("file", s.file);
    f("color_space", s.colorSpace);
    f("cm_per_repeat", s.cmPerRepeat);
    f("rotation_degrees", s.rotationDegrees);
    f("offset_u", s.offsetU);
    f("offset_v", s.offsetV);
    f("wrap", s.wrap);
  }
};
}  // namespace

bool TexturePlacement::operator==(const TexturePlacement& o) const {
  return nlohmann::json(*this) == nlohmann::json(o);
}

void to_json(nlohmann::json& j, const TexturePlacement& p) {
  fieldsToJson(j, p, Fields{});
}

void from_json(const nlohmann::json& j, TexturePlacement& p) {
  fieldsFromJson(j, p, Fields{});
}

// Sampling through a rotation by +a turns the pattern by -a, which in the UV plane (u right, v
// down, as on screen) is counter-clockwise by a.
std::array<double, 6> textureCoordinateMap(const TexturePlacement& p) {
  const double k = 1.0 / p.cmPerRepeat, a = p.rotationDegrees * M_PI / 180, c = std::cos(a),
               s = std::sin(a);
  return {k * c, -k * s, p.offsetU, k * s, k * c, p.offsetV};
}

TexturePlacement keepingPointFixed(const TexturePlacement& before, TexturePlacement changed,
                                   double u, double v) {
  const auto a = textureCoordinateMap(before), b = textureCoordinateMap(changed);
  changed.offsetU += (a[0] * u + a[1] * v + a[2]) - (b[0] * u + b[1] * v + b[2]);
  changed.offsetV += (a[3] * u + a[4] * v + a[5]) - (b[3] * u + b[4] * v + b[5]);
  return changed;
}

TexturePlacement draggedBy(TexturePlacement p, double du, double dv) {
  // The pattern's point at g goes to g + d: s(g + d) after = s(g) before.
  const auto m = textureCoordinateMap(p);
  p.offsetU -= m[0] * du + m[1] * dv;
  p.offsetV -= m[3] * du + m[4] * dv;
  return p;
}

struct FabricTexture::Impl {
  TexturePlacement placement;
  // The MIP-mapped copy's name holds its image's date, size and conversion, so no cache ever
  // mixes two versions of an image.
  OIIO::ustring name;
  OIIO::TextureOpt options;
  std::unique_ptr<MipFilter> inMemory;  // the levels, where they fit in memory
  TextureWrap wrap = TextureWrap::Periodic;
  std::array<double, 6> map{};  // textureCoordinateMap(placement)
  int width = 0, height = 0;
};

namespace {
// A texture system of one thread at a time. OIIO's shared system does not scale: two threads
// looking up the same texture took longer than one (0.27 s against 0.18 s for 880k lookups on
// this 2-core machine), its tiles' reference counts and cache locks bouncing between the cores;
// private systems took 0.09 s. Its per-thread state is ours and passed with every call, so the
// system keeps none in thread-local storage (a system torn down before a thread that used it
// exited crashed at that exit), and the pool keeps each for the process's life, for reuse.
struct PrivateSystem {
  OIIO::TextureSystem* system = nullptr;
  OIIO::TextureSystem::Perthread* thread = nullptr;
  std::map<OIIO::ustring, OIIO::TextureSystem::TextureHandle*> handles;
  std::thread::id lastThread;

  OIIO::TextureSystem::TextureHandle* handle(OIIO::ustring name) {
    auto found = handles.find(name);
    if (found != handles.end()) return found->second;
    return handles[name] = system->get_texture_handle(name, thread);
  }
};

class SystemPool {
 public:
  PrivateSystem* acquire() {
    std::lock_guard lock(mutex_);
    if (free_.empty()) {
      auto* made = new PrivateSystem;
      made->system = OIIO::TextureSystem::create(false);
      // One cache per system: each holds what its lookups touch, not the whole texture.
      made->system->attribute("max_memory_MB", 256.0f);
      made->thread = made->system->create_thread_info();
      made->lastThread = std::this_thread::get_id();
      return made;
    }
    // The one this thread used last, whose tiles are in this core's cache, when it is free.
    auto taken = std::find_if(free_.begin(), free_.end(), [](const PrivateSystem* s) {
      return s->lastThread == std::this_thread::get_id();
    });
    if (taken == free_.end()) taken = free_.end() - 1;
    PrivateSystem* system = *taken;
    free_.erase(taken);
    system->lastThread = std::this_thread::get_id();
    return system;
  }
  void release(PrivateSystem* system) {
    std::lock_guard lock(mutex_);
    free_.push_back(system);
  }

 private:
  std::mutex mutex_;
  std::vector<PrivateSystem*> free_;
};

SystemPool& systemPool() {
  static auto* pool = new SystemPool;  // never torn down, as the systems in it
  return *pool;
}
}  // namespace

bool sameImage(const TexturePlacement& a, const TexturePlacement& b) {
  return a.file == b.file && a.colorSpace == b.colorSpace;
}

namespace {
// The image as the lookups read it: always RGBA in the working space, alpha premultiplied
// (filtering then weighs colour by coverage, and a decal's edge blends over the cloth correctly).
// Grey images repeat their channel; no alpha means opaque.
Image linearRgba(const TexturePlacement& placement, const ColorConfig& colors,
                 const ProgressSink& progress) {
  const Image image = readImage(placement.file);
  reportProgress(progress, 0.3, "converting the texture into the working colour space");
  Image rgba = Image::make(image.width, image.height, 4, 1.0f);
  for (size_t p = 0; p < static_cast<size_t>(image.width) * image.height; ++p) {
    const float* in = &image.pixels[p * image.channels];
    for (int c = 0; c < 3; ++c) rgba.pixels[4 * p + c] = in[image.channels >= 3 ? c : 0];
    if (image.channels == 2 || image.channels >= 4)
      rgba.pixels[4 * p + 3] = in[image.channels == 2 ? 1 : 3];
  }
  colors.convert(rgba, placement.colorSpace, colors.linearSpace());
  for (size_t p = 0; p < static_cast<size_t>(image.width) * image.height; ++p)
    for (int c = 0; c < 3; ++c) rgba.pixels[4 * p + c] *= rgba.pixels[4 * p + 3];
  return rgba;
}

// The MIP-mapped copy the lookups read: a tiled OpenEXR file, each level a Lanczos-3 halving of
// the one before. Written level by level, in bands, so that the work reports its progress and
// stops when asked: OIIO's make_texture makes the same file in one call that can do neither, and
// took minutes on a 12000 px image.
void writeMipmapped(const Image& image, const fs::path& file, const std::string& source,
                    const ProgressSink& progress) {
  auto fail = [&](const std::string& why) {
    throw Error("texture " + source + ": could not make its MIP-mapped copy (" + why + ")");
  };
  auto out = OIIO::ImageOutput::create(file.string());
  if (!out || !out->supports("mipmap")) fail("no MIP-mapped writer for " + file.string());
  // Each level's share of the work is its share of the pixels (reading the level, writing it).
  double total = 0;
  for (int w = image.width, h = image.height;; w = std::max(1, w / 2), h = std::max(1, h / 2)) {
    total += double(w) * h;
    if (w == 1 && h == 1) break;
  }
  OIIO::ImageSpec spec(image.width, image.height, 4, OIIO::TypeDesc::FLOAT);
  spec.tile_width = spec.tile_height = 64;
  spec.attribute("textureformat", "Plain Texture");
  OIIO::ImageBuf level(spec, const_cast<float*>(image.pixels.data()));
  double done = 0;
  for (int index = 0;; ++index) {
    const double share = double(spec.width) * spec.height / total;
    const std::string message = "making the texture's MIP level " + std::to_string(index) + " (" +
                                std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                                ")";
    if (!out->open(file.string(), spec,
                   index == 0 ? OIIO::ImageOutput::Create : OIIO::ImageOutput::AppendMIPLevel))
      fail(out->geterror());
    // The writer's callback may not throw through OIIO: it asks the writer to stop instead.
    struct Writing {
      const ProgressSink* sink;
      const std::string* message;
      double from, width;
      bool stopped = false;
    } writing{&progress, &message, done, share / 2};
    auto callback = [](void* data, float fraction) {
      auto& w = *static_cast<Writing*>(data);
      w.stopped = *w.sink && !(*w.sink)(w.from + w.width * fraction, *w.message);
      return w.stopped;
    };
    const bool written =
        level.localpixels() &&
        out->write_image(OIIO::TypeDesc::FLOAT, level.localpixels(), OIIO::AutoStride,
                         OIIO::AutoStride, OIIO::AutoStride, callback, &writing);
    if (writing.stopped) throw Cancelled{};
    if (!written) fail(out->geterror());
    done += share / 2;
    if (spec.width == 1 && spec.height == 1) break;
    OIIO::ImageSpec next = spec;
    next.width = next.full_width = std::max(1, spec.width / 2);
    next.height = next.full_height = std::max(1, spec.height / 2);
    OIIO::ImageBuf smaller(next);
    constexpr int band = 256;  // rows of the smaller level per call
    for (int y = 0; y < next.height; y += band) {
      reportProgress(progress, done + share / 2 * y / next.height, message);
      const OIIO::ROI rows(0, next.width, y, std::min(next.height, y + band), 0, 1, 0, 4);
      if (!OIIO::ImageBufAlgo::resize(smaller, level, "lanczos3", 0, rows))
        fail(smaller.geterror());
    }
    done += share / 2;
    level = std::move(smaller);
    spec = next;
  }
  if (!out->close()) fail(out->geterror());
}
}  // namespace

FabricTexture::FabricTexture(const TexturePlacement& placement, const ColorConfig& colors,
                             const fs::path& cacheFolder, const ProgressSink& progress,
                             size_t inMemoryBytes)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.placement = placement;
  place(placement);  // checks the placement before the image is read
  const ImageInfo info = readImageInfo(placement.file);  // names the file and refuses a huge one
  m.width = info.width;
  m.height = info.height;
  colors.requireColorSpace(placement.colorSpace, "the colour space of texture " + placement.file);

  // The cache key: the file, its date and size, and what the conversion into the working space
  // does (not the names: "sRGB" or a role means another thing under another config). A cached
  // copy is used as it is: the image is not read again.
  std::error_code ec;
  const auto stamp = fs::last_write_time(placement.file, ec).time_since_epoch().count();
  const auto bytes = fs::file_size(placement.file, ec);
  const size_t key =
      std::hash<std::string>{}(fs::absolute(placement.file).string() + "|" + std::to_string(stamp) +
                               "|" + std::to_string(bytes) + "|" +
                               colors.conversionId(placement.colorSpace, colors.linearSpace()));
  fs::create_directories(cacheFolder);
  const fs::path tx = cacheFolder / ("texture-" + std::to_string(key) + ".exr");
  if (!fs::exists(tx)) {
    reportProgress(progress, 0.0,
                   "reading the " + std::to_string(info.width) + "x" + std::to_string(info.height) +
                       " texture");
    Image image = linearRgba(placement, colors, progress);
    const ProgressSink levels = progressPart(progress, 0.4, 1.0);
    writeAtomically(tx, [&](const fs::path& temporary) {
      writeMipmapped(image, temporary, placement.file, levels);
    });
  }
  m.name = OIIO::ustring(tx.string());
  m.options.fill = 0;
  m.options.interpmode = OIIO::TextureOpt::InterpBilinear;  // what the GPU preview does too
  // RGBA floats, the levels a third more than the image.
  if (double(m.width) * m.height * 16 * 4 / 3 <= double(inMemoryBytes))
    m.inMemory = std::make_unique<MipFilter>(mipLevels());
}

void FabricTexture::place(const TexturePlacement& placement) {
  Impl& m = *impl_;
  if (!sameImage(placement, m.placement))
    throw Error("texture " + m.placement.file + ": another image (" + placement.file +
                ") needs its own FabricTexture");
  if (!(placement.cmPerRepeat >= 1e-3 && placement.cmPerRepeat <= 1e6))
    throw Error("texture " + placement.file + ": cm per repeat must be 0.001-1000000, not " +
                std::to_string(placement.cmPerRepeat));
  for (const auto& [name, value] :
       {std::pair{"rotation", placement.rotationDegrees}, std::pair{"offset u", placement.offsetU},
        std::pair{"offset v", placement.offsetV}})
    if (!(std::abs(value) <= 1e6))
      throw Error("texture " + placement.file + ": its " + name + " must be a finite number (at " +
                  "most 1000000 in size), not " + std::to_string(value));
  if (placement.wrap != "periodic" && placement.wrap != "clamp" && placement.wrap != "decal")
    throw Error("texture wrap '" + placement.wrap + "' is unknown (use periodic, clamp or decal)");
  m.placement = placement;
  m.options.swrap = m.options.twrap = placement.wrap == "periodic" ? OIIO::TextureOpt::WrapPeriodic
                                      : placement.wrap == "clamp"  ? OIIO::TextureOpt::WrapClamp
                                                                   : OIIO::TextureOpt::WrapBlack;
  m.wrap = placement.wrap == "periodic" ? TextureWrap::Periodic
           : placement.wrap == "clamp"  ? TextureWrap::Clamp
                                        : TextureWrap::Black;
  m.map = textureCoordinateMap(placement);
}

FabricTexture::~FabricTexture() = default;

const TexturePlacement& FabricTexture::placement() const {
  return impl_->placement;
}

void FabricTexture::textureCoordinates(double u, double v, double& s, double& t) const {
  const auto& m = impl_->map;
  s = m[0] * u + m[1] * v + m[2];
  t = m[3] * u + m[4] * v + m[5];
}

std::array<double, 6> FabricTexture::coordinateMap() const {
  return textureCoordinateMap(impl_->placement);
}

std::string FabricTexture::texelsId() const {
  return impl_->name.string();  // the cached MIP file, named by the cache key
}

int FabricTexture::width() const {
  return impl_->width;
}

int FabricTexture::height() const {
  return impl_->height;
}

std::vector<Image> FabricTexture::mipLevels(int maxSide) const {
  auto input = OIIO::ImageInput::open(impl_->name.string());
  if (!input)
    throw Error("texture " + impl_->placement.file + ": cannot read its MIP-mapped copy (" +
                OIIO::geterror() + ")");
  std::vector<Image> levels;
  for (int level = 0; input->seek_subimage(0, level); ++level) {
    const OIIO::ImageSpec& spec = input->spec();
    if (maxSide > 0 && std::max(spec.width, spec.height) > maxSide) continue;
    Image image = Image::make(spec.width, spec.height, 4);
    if (!input->read_image(0, level, 0, 4, OIIO::TypeDesc::FLOAT, image.pixels.data()))
      throw Error("texture " + impl_->placement.file + ": cannot read MIP level " +
                  std::to_string(level) + " (" + input->geterror() + ")");
    levels.push_back(std::move(image));
  }
  return levels;
}

namespace {
// Widens the narrow side of the footprint J = [[sx, sy], [tx, ty]] (columns: d(s,t)/dx, d(s,t)/dy)
// so that its singular values differ by at most `limit`, keeping its axes: J = R(a) diag(s1, s2)
// R(b).
void limitAnisotropy(double& sx, double& tx, double& sy, double& ty, double limit) {
  const double e = (sx + ty) / 2, f = (sx - ty) / 2, g = (tx + sy) / 2, h = (tx - sy) / 2;
  {
    // Nearly every footprint is far within the limit, which the squares show without hypot's
    // cost; the exact test below decides the rest.
    const double q = std::sqrt(e * e + h * h), r = std::sqrt(f * f + g * g);
    if (std::abs(q - r) * limit >= (q + r) * (1 + 1e-9)) return;
  }
  const double q = std::hypot(e, h), r = std::hypot(f, g);
  const double s1 = q + r, s2 = std::abs(q - r);
  if (s1 <= 0 || s2 * limit >= s1) return;
  const double a1 = std::atan2(g, f), a2 = std::atan2(h, e);
  const double a = (a2 + a1) / 2, b = (a2 - a1) / 2;
  const double narrow = q >= r ? s1 / limit : -s1 / limit;  // keeps the footprint's handedness
  const double m00 = std::cos(a) * s1, m01 = -std::sin(a) * narrow, m10 = std::sin(a) * s1,
               m11 = std::cos(a) * narrow;
  sx = m00 * std::cos(b) + m01 * std::sin(b);
  sy = -m00 * std::sin(b) + m01 * std::cos(b);
  tx = m10 * std::cos(b) + m11 * std::sin(b);
  ty = -m10 * std::sin(b) + m11 * std::cos(b);
}
}  // namespace

struct FabricTexture::Sampler::State {
  const FabricTexture::Impl& texture;
  PrivateSystem* system;  // null where the levels are in memory
  OIIO::TextureSystem::TextureHandle* handle;
};

FabricTexture::Sampler::Sampler(const FabricTexture& texture) {
  if (texture.impl_->inMemory) {
    state_.reset(new State{*texture.impl_, nullptr, nullptr});
    return;
  }
  PrivateSystem* system = systemPool().acquire();
  state_.reset(new State{*texture.impl_, system, system->handle(texture.impl_->name)});
}

FabricTexture::Sampler::~Sampler() {
  if (state_->system) systemPool().release(state_->system);
}

void FabricTexture::Sampler::lookup(float u, float v, float dudx, float dvdx, float dudy,
                                    float dvdy, float rgba[4]) const {
  const Impl& m = state_->texture;
  const auto& map = m.map;
  const auto at = [&](double a, double b, double& s, double& t) {
    s = map[0] * a + map[1] * b + map[2];
    t = map[3] * a + map[4] * b + map[5];
  };
  double s, t, sx, tx, sy, ty;
  at(u, v, s, t);
  // The footprint: the same map less its offset (the map of 0, 0).
  at(dudx, dvdx, sx, tx);
  at(dudy, dvdy, sy, ty);
  sx -= map[2], tx -= map[5], sy -= map[2], ty -= map[5];
  limitAnisotropy(sx, tx, sy, ty, kMaxAnisotropy);
  if (m.inMemory) {
    m.inMemory->lookup(m.wrap, float(s), float(t), float(sx), float(tx), float(sy), float(ty),
                       rgba);
    return;
  }
  OIIO::TextureOpt options = m.options;
  float result[4] = {0, 0, 0, 1};
  OIIO::TextureSystem& system = *state_->system->system;
  if (!system.texture(state_->handle, state_->system->thread, options, float(s), float(t),
                      float(sx), float(tx), float(sy), float(ty), 4, result))
    throw Error("texture " + m.placement.file + ": lookup failed (" + system.geterror() + ")");
  for (int c = 0; c < 4; ++c) rgba[c] = result[c];
}

void FabricTexture::lookup(float u, float v, float dudx, float dvdx, float dudy, float dvdy,
                           float rgba[4]) const {
  Sampler(*this).lookup(u, v, dudx, dvdx, dudy, dvdy, rgba);
}

}  // namespace weft
