#include "color/ColorConfig.h"

#include <OpenColorIO/OpenColorIO.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <opencv2/core.hpp>
#include <tuple>

#include "common/Error.h"
#include "common/Parallel.h"
#include "io/ImageIO.h"

namespace OCIO = OCIO_NAMESPACE;

namespace weft {

struct ColorConfig::Impl {
  OCIO::ConstConfigRcPtr config;

  // The colour space `name` stands for, or "" when it stands for none. Where a config lacks one
  // of the roles Weft's defaults name, the names such configs commonly use stand in for it.
  std::string resolve(const std::string& name) const {
    if (const auto space = config->getColorSpace(name.c_str())) return space->getName();
    std::vector<const char*> standIns;
    if (name == color_role::kImages)
      standIns = {"sRGB - Texture", "sRGB", "srgb_texture", "srgb_tx", OCIO::ROLE_DEFAULT};
    else if (name == color_role::kData)
      standIns = {"Raw", "raw", "Utility - Raw"};
    for (const char* standIn : standIns)
      if (const auto space = config->getColorSpace(standIn)) return space->getName();
    return "";
  }
};

namespace {

// The role OCIO 2.1 configs (the ACES ones among them) give their CIE XYZ D65 space.
constexpr const char* kXyzRole = "cie_xyz_d65_interchange";

OCIO::ConstConfigRcPtr makeBuiltInConfig() {
  auto config = OCIO::Config::Create();
  config->setMajorVersion(2);
  config->setMinorVersion(1);

  auto linear = OCIO::ColorSpace::Create();
  linear->setName("Linear Rec.709");
  linear->setFamily("Linear");
  linear->setEncoding("scene-linear");
  linear->setDescription("Scene-linear light with Rec.709 / sRGB primaries (the reference space)");
  linear->addAlias("lin_rec709");
  linear->addAlias("linear");
  config->addColorSpace(linear);

  // The sRGB piecewise curve is exactly an exponent of 2.4 with a 0.055 offset and linear toe.
  auto curve = OCIO::ExponentWithLinearTransform::Create();
  const double gamma[4] = {2.4, 2.4, 2.4, 1.0};
  const double offset[4] = {0.055, 0.055, 0.055, 0.0};
  curve->setGamma(gamma);
  curve->setOffset(offset);
  auto srgb = OCIO::ColorSpace::Create();
  srgb->setName("sRGB");
  srgb->setFamily("Display-encoded");
  srgb->setEncoding("sdr-video");
  srgb->setDescription("sRGB-encoded Rec.709 primaries, as 8-bit images and video are stored");
  srgb->addAlias("srgb_texture");
  srgb->setTransform(curve, OCIO::COLORSPACE_DIR_TO_REFERENCE);
  config->addColorSpace(srgb);

  auto raw = OCIO::ColorSpace::Create();
  raw->setName("Raw");
  raw->setFamily("Data");
  raw->setIsData(true);
  raw->setDescription("Data that is never colour-converted (masks, normals, UV)");
  raw->addAlias("raw");
  config->addColorSpace(raw);

  // Only there to say where a space's primaries lie (ColorConfig::label), as in the ACES configs.
  auto xyz = OCIO::ColorSpace::Create();
  xyz->setName("CIE-XYZ-D65");
  xyz->setFamily("Linear");
  xyz->setDescription("CIE 1931 XYZ, D65 white");
  xyz->addAlias("cie_xyz_d65");
  const double rec709ToXyz[16] = {0.4123908, 0.3575843, 0.1804808, 0,         0.2126390, 0.7151687,
                                  0.0721923, 0,         0.0193308, 0.1191948, 0.9505322, 0,
                                  0,         0,         0,         1};
  auto matrix = OCIO::MatrixTransform::Create();
  matrix->setMatrix(rec709ToXyz);
  xyz->setTransform(matrix, OCIO::COLORSPACE_DIR_FROM_REFERENCE);
  config->addColorSpace(xyz);

  config->setRole(OCIO::ROLE_SCENE_LINEAR, "Linear Rec.709");
  config->setRole(OCIO::ROLE_REFERENCE, "Linear Rec.709");
  config->setRole(OCIO::ROLE_DEFAULT, "sRGB");
  config->setRole(OCIO::ROLE_DATA, "Raw");
  config->setRole(OCIO::ROLE_COLOR_PICKING, "sRGB");
  config->setRole(OCIO::ROLE_TEXTURE_PAINT, "sRGB");
  config->setRole(kXyzRole, "CIE-XYZ-D65");
  config->addDisplayView("sRGB", "Standard", "sRGB", "");
  config->addDisplayView("sRGB", "Raw", "Raw", "");
  config->validate();
  return config;
}

// `processor` on the rows [firstRow, lastRow) of `image`.
void apply(const OCIO::ConstProcessorRcPtr& processor, Image& image, const std::string& what,
           int firstRow, int lastRow) {
  if (image.channels != 3 && image.channels != 4)
    throw Error(what + ": colour conversion needs an RGB or RGBA image, not " +
                std::to_string(image.channels) + " channels");
  const OCIO::ConstCPUProcessorRcPtr cpu = processor->getDefaultCPUProcessor();
  // Each pixel on its own, so bands of rows convert on every core, to the same values.
  const size_t rowSamples = size_t(image.width) * image.channels;
  parallelRows(lastRow - firstRow, [&](int first, int last) {
    OCIO::PackedImageDesc band(image.pixels.data() + (firstRow + first) * rowSamples, image.width,
                               last - first, image.channels);
    cpu->apply(band);
  });
}

void apply(const OCIO::ConstProcessorRcPtr& processor, Image& image, const std::string& what) {
  apply(processor, image, what, 0, image.height);
}

}  // namespace

ColorConfig::ColorConfig(std::unique_ptr<Impl> impl, std::string source)
    : impl_(std::move(impl)), source_(std::move(source)) {}

ColorConfig::~ColorConfig() = default;

std::shared_ptr<const ColorConfig> ColorConfig::builtIn() {
  static const std::shared_ptr<const ColorConfig> config(
      new ColorConfig(std::make_unique<Impl>(Impl{makeBuiltInConfig()}), "built-in"));
  return config;
}

std::shared_ptr<const ColorConfig> ColorConfig::load(const std::string& configPath) {
  std::string path = configPath;
  if (path.empty()) {
    const char* env = std::getenv("OCIO");
    if (env && *env) path = env;
  }
  if (path.empty()) return builtIn();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(path + ": OCIO config file not found");
  try {
    auto config = OCIO::Config::CreateFromFile(path.c_str());
    config->validate();
    return std::shared_ptr<const ColorConfig>(
        new ColorConfig(std::make_unique<Impl>(Impl{config}), path));
  } catch (const OCIO::Exception& e) {
    throw Error(path + ": not a usable OCIO config (" + e.what() + ")");
  }
}

std::vector<std::string> ColorConfig::colorSpaces() const {
  std::vector<std::string> names;
  const auto& config = impl_->config;
  for (int i = 0; i < config->getNumColorSpaces(); ++i)
    names.emplace_back(config->getColorSpaceNameByIndex(i));
  return names;
}

std::vector<std::string> ColorConfig::displays() const {
  std::vector<std::string> names;
  for (int i = 0; i < impl_->config->getNumDisplays(); ++i)
    names.emplace_back(impl_->config->getDisplay(i));
  return names;
}

std::vector<std::string> ColorConfig::views(const std::string& display) const {
  std::vector<std::string> names;
  for (int i = 0; i < impl_->config->getNumViews(display.c_str()); ++i)
    names.emplace_back(impl_->config->getView(display.c_str(), i));
  return names;
}

std::string ColorConfig::linearSpace() const {
  const auto space = impl_->config->getColorSpace(OCIO::ROLE_SCENE_LINEAR);
  return space ? space->getName() : std::string(OCIO::ROLE_SCENE_LINEAR);
}

bool ColorConfig::hasColorSpace(const std::string& name) const {
  return !impl_->resolve(name).empty();
}

std::vector<ColorName> ColorConfig::names() const {
  const auto& config = impl_->config;
  std::vector<ColorName> names;
  for (const std::string& space : colorSpaces())
    names.push_back({ColorName::Kind::Space, space, space});
  for (int i = 0; i < config->getNumRoles(); ++i) {
    const auto space = config->getColorSpace(config->getRoleName(i));
    if (space) names.push_back({ColorName::Kind::Role, config->getRoleName(i), space->getName()});
  }
  for (const std::string& spaceName : colorSpaces()) {
    const auto space = config->getColorSpace(spaceName.c_str());
    for (size_t a = 0; a < space->getNumAliases(); ++a)
      names.push_back({ColorName::Kind::Alias, space->getAlias(a), spaceName});
  }
  return names;
}

namespace {
std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// Edit distance, ignoring case: "srgb" is one step from "sRGB", many from "sRGB - Texture".
size_t editDistance(const std::string& a, const std::string& b) {
  const std::string x = lower(a), y = lower(b);
  std::vector<size_t> row(y.size() + 1);
  for (size_t j = 0; j <= y.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= x.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= y.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (x[i - 1] != y[j - 1])});
      diagonal = above;
    }
  }
  return row[y.size()];
}
}  // namespace

void ColorConfig::requireColorSpace(const std::string& name, const std::string& origin) const {
  if (hasColorSpace(name)) return;
  // Spaces whose name contains the asked one come first (a studio's "sRGB - Texture" for
  // "sRGB"), then any name by spelling, a space before an alias or role as close.
  std::vector<std::tuple<int, size_t, int, std::string>> ranked;
  for (const ColorName& candidate : names()) {
    const bool space = candidate.kind == ColorName::Kind::Space;
    const bool contains = lower(candidate.name).find(lower(name)) != std::string::npos;
    const std::string shown =
        space ? "'" + candidate.name + "'" : "'" + candidate.name + "' (" + candidate.space + ")";
    ranked.emplace_back(contains && space ? 0 : 1, editDistance(name, candidate.name),
                        space ? 0 : 1, shown);
  }
  std::sort(ranked.begin(), ranked.end());
  std::string nearest;
  for (size_t i = 0; i < std::min<size_t>(4, ranked.size()); ++i)
    nearest += (i ? ", " : "") + std::get<3>(ranked[i]);
  throw Error("colour space '" + name + "'" + (origin.empty() ? "" : " (from " + origin + ")") +
              " is not in the OCIO config (" + source_ + ")" +
              (nearest.empty() ? "" : "; nearest names: " + nearest) +
              "; `weft-cli colorspaces` lists them all");
}

std::string ColorConfig::spaceOf(const std::string& name, const std::string& origin) const {
  requireColorSpace(name, origin);
  return impl_->resolve(name);
}

std::string ColorConfig::conversionId(const std::string& from, const std::string& to) const {
  try {
    return impl_->config->getProcessor(spaceOf(from).c_str(), spaceOf(to).c_str())->getCacheID();
  } catch (const OCIO::Exception& e) {
    throw Error("cannot convert '" + from + "' to '" + to + "' with the OCIO config (" + source_ +
                "): " + e.what());
  }
}

namespace {
using Chromaticities = std::array<float, 8>;
constexpr double kD65[2] = {0.3127, 0.3290};

// The primaries studio files use, by their published values: a measured label that matches one
// (up to the white's adaptation to D65) is written with these exact numbers.
const Chromaticities kKnownGamuts[] = {
    {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f},          // Rec.709
    {0.7347f, 0.2653f, 0.0f, 1.0f, 0.0001f, -0.077f, 0.32168f, 0.33767f},  // ACES AP0
    {0.713f, 0.293f, 0.165f, 0.830f, 0.128f, 0.044f, 0.32168f, 0.33767f},  // ACES AP1
    {0.708f, 0.292f, 0.170f, 0.797f, 0.131f, 0.046f, 0.3127f, 0.3290f},    // Rec.2020
    {0.680f, 0.320f, 0.265f, 0.690f, 0.150f, 0.060f, 0.3127f, 0.3290f},    // P3-D65
    {0.680f, 0.320f, 0.265f, 0.690f, 0.150f, 0.060f, 0.32168f, 0.33767f},  // P3-D60
    {0.680f, 0.320f, 0.265f, 0.690f, 0.150f, 0.060f, 0.314f, 0.351f},      // P3-DCI
};

cv::Vec3d xyzOf(double x, double y) {
  return {x / y, 1.0, (1 - x - y) / y};
}

// The gamut's primaries as a config that adapts its white to D65 with Bradford's transform (as
// the ACES configs' CIE-XYZ-D65 does) shows them.
Chromaticities adaptedToD65(const Chromaticities& g) {
  const cv::Matx33d bradford(0.8951, 0.2664, -0.1614, -0.7502, 1.7135, 0.0367, 0.0389, -0.0685,
                             1.0296);
  const cv::Vec3d from = bradford * xyzOf(g[6], g[7]), to = bradford * xyzOf(kD65[0], kD65[1]);
  const cv::Matx33d scale(to[0] / from[0], 0, 0, 0, to[1] / from[1], 0, 0, 0, to[2] / from[2]);
  const cv::Matx33d adapt = bradford.inv() * scale * bradford;
  Chromaticities out;
  for (int i = 0; i < 4; ++i) {
    const cv::Vec3d v = adapt * xyzOf(g[2 * i], g[2 * i + 1]);
    const double sum = v[0] + v[1] + v[2];
    out[2 * i] = float(v[0] / sum), out[2 * i + 1] = float(v[1] / sum);
  }
  return out;
}

Chromaticities canonical(const Chromaticities& measured) {
  for (const Chromaticities& gamut : kKnownGamuts) {
    const Chromaticities expected = adaptedToD65(gamut);
    bool same = true;
    for (int i = 0; i < 8; ++i) same = same && std::abs(expected[i] - measured[i]) < 2e-3f;
    if (same) return gamut;
  }
  return measured;
}
}  // namespace

ColorLabel ColorConfig::label(const std::string& name) const {
  const auto& config = impl_->config;
  const auto space = config->getColorSpace(spaceOf(name).c_str());  // never null: resolved
  ColorLabel label{space->getName(), std::nullopt};
  const auto xyz = config->getColorSpace(kXyzRole);
  if (space->isData() || !xyz) return label;
  try {
    const auto cpu =
        config->getProcessor(space->getName(), xyz->getName())->getDefaultCPUProcessor();
    // The xy of each primary from a small step of that channel about mid-grey: with the same
    // curve on every channel, a step's direction is the primary's, whatever the encoding.
    const float grey = 0.5f, step = 0.02f;
    auto toXyz = [&](float r, float g, float b) {
      float rgb[3] = {r, g, b};
      cpu->applyRGB(rgb);
      return cv::Vec3d(rgb[0], rgb[1], rgb[2]);
    };
    Chromaticities xy;
    for (int c = 0; c < 4; ++c) {
      cv::Vec3d v;
      if (c == 3) {
        v = toXyz(grey, grey, grey);
      } else {
        float up[3] = {grey, grey, grey}, down[3] = {grey, grey, grey};
        up[c] += step, down[c] -= step;
        v = toXyz(up[0], up[1], up[2]) - toXyz(down[0], down[1], down[2]);
      }
      const double sum = v[0] + v[1] + v[2];
      if (!(std::abs(sum) > 1e-9)) return label;
      xy[2 * c] = float(v[0] / sum), xy[2 * c + 1] = float(v[1] / sum);
    }
    label.chromaticities = canonical(xy);
  } catch (const OCIO::Exception&) {
    // A config that cannot reach its XYZ space from this one: the file names its space only.
  }
  return label;
}

void ColorConfig::convert(Image& image, const std::string& from, const std::string& to) const {
  convert(image, from, to, 0, image.height);
}

namespace {
// What a failed conversion from `from` to `to` under the config read from `configSource` says.
Error conversionError(const std::string& from, const std::string& to,
                      const std::string& configSource, const OCIO::Exception& e) {
  return Error("cannot convert '" + from + "' to '" + to + "' with the OCIO config (" +
               configSource + "): " + e.what());
}
}  // namespace

void ColorConfig::convert(Image& image, const std::string& from, const std::string& to,
                          int firstRow, int lastRow) const {
  const std::string source = spaceOf(from), target = spaceOf(to);
  if (source == target) return;
  firstRow = std::clamp(firstRow, 0, image.height),
  lastRow = std::clamp(lastRow, firstRow, image.height);
  try {
    apply(impl_->config->getProcessor(source.c_str(), target.c_str()), image, from + " -> " + to,
          firstRow, lastRow);
  } catch (const OCIO::Exception& e) {
    throw conversionError(from, to, source_, e);
  }
}

Image ColorConfig::convertedEightBit(const Image& image, const std::string& from,
                                     const std::string& to, Image storage) const {
  const std::string source = spaceOf(from), target = spaceOf(to);
  if (source == target) {
    storage = image;  // into storage's memory
    return storage;
  }
  OCIO::ConstProcessorRcPtr processor;
  try {
    processor = impl_->config->getProcessor(source.c_str(), target.c_str());
  } catch (const OCIO::Exception& e) {
    throw conversionError(from, to, source_, e);
  }
  const auto perPixel = [&] {
    Image out = image;
    convert(out, from, to);
    return out;
  };
  if (processor->hasChannelCrosstalk() || (image.channels != 3 && image.channels != 4))
    return perPixel();
  // The 256 levels as an image of grey pixels, converted as the frame's pixels would be.
  Image table = Image::make(256, 1, 3);
  float level[256];
  for (int k = 0; k < 256; ++k) {
    level[k] = eightBitLevel(k);
    for (int c = 0; c < 3; ++c) table.at(k, 0, c) = level[k];
  }
  try {
    apply(processor, table, from + " -> " + to);
  } catch (const OCIO::Exception& e) {
    throw conversionError(from, to, source_, e);
  }
  const int n = image.channels;
  Image out = Image::reusing(std::move(storage), image.width, image.height, n);
  out.storedType = image.storedType;
  std::atomic<bool> levels{true};
  parallelRows(image.height, [&](int first, int last) {
    for (size_t p = size_t(first) * image.width; p < size_t(last) * image.width; ++p) {
      for (int c = 0; c < 3; ++c) {
        const float v = image.pixels[p * n + c], x = v * 255.0f;
        // Rounded to the nearest level (any rounding does: v must be that level's value).
        const int k = x >= 0.0f && x < 255.5f ? int(x + 0.5f) : -1;
        if (k < 0 || level[k] != v) {
          levels = false;
          return;
        }
        out.pixels[p * n + c] = table.at(k, 0, c);
      }
      if (n == 4) out.pixels[p * n + 3] = image.pixels[p * n + 3];
    }
  });
  if (!levels) return perPixel();
  return out;
}

namespace {
// The processor of a display/view transform (empty names: the config's defaults).
OCIO::ConstProcessorRcPtr displayProcessor(const OCIO::ConstConfigRcPtr& config,
                                           const std::string& source, const std::string& from,
                                           const std::string& display, const std::string& view) {
  const std::string d = display.empty() ? config->getDefaultDisplay() : display;
  const std::string v = view.empty() ? config->getDefaultView(d.c_str()) : view;
  try {
    auto transform = OCIO::DisplayViewTransform::Create();
    transform->setSrc(from.c_str());
    transform->setDisplay(d.c_str());
    transform->setView(v.c_str());
    return config->getProcessor(transform);
  } catch (const OCIO::Exception& e) {
    throw Error("cannot show '" + from + "' on display '" + d + "', view '" + v +
                "' with the OCIO config (" + source + "): " + e.what());
  }
}
}  // namespace

void ColorConfig::toDisplay(Image& image, const std::string& from, const std::string& display,
                            const std::string& view) const {
  apply(displayProcessor(impl_->config, source_, spaceOf(from), display, view), image,
        from + " -> display");
}

DisplayShader ColorConfig::displayShader(const std::string& from, const std::string& display,
                                         const std::string& view,
                                         const std::string& functionName) const {
  const auto processor = displayProcessor(impl_->config, source_, spaceOf(from), display, view);
  DisplayShader shader;
  shader.functionName = functionName;
  try {
    auto desc = OCIO::GpuShaderDesc::CreateShaderDesc();
    desc->setLanguage(OCIO::GPU_LANGUAGE_GLSL_4_0);
    desc->setFunctionName(functionName.c_str());
    desc->setResourcePrefix((functionName + "_").c_str());
    processor->getDefaultGPUProcessor()->extractGpuShaderInfo(desc);
    shader.glsl = desc->getShaderText();
    for (unsigned i = 0; i < desc->getNumTextures(); ++i) {
      const char *texture = nullptr, *sampler = nullptr;
      unsigned width = 0, height = 0;
      OCIO::GpuShaderDesc::TextureType channels;
      OCIO::Interpolation interpolation;
      desc->getTexture(i, texture, sampler, width, height, channels, interpolation);
      const float* values = nullptr;
      desc->getTextureValues(i, values);
      DisplayShader::Lut lut;
      lut.sampler = sampler;
      lut.width = int(width), lut.height = int(height);
      lut.channels = channels == OCIO::GpuShaderDesc::TEXTURE_RED_CHANNEL ? 1 : 3;
      lut.linear = interpolation != OCIO::INTERP_NEAREST;
      lut.oneDimensional = height == 1;  // OCIO declares a sampler1D then
      lut.values.assign(values, values + size_t(width) * height * lut.channels);
      shader.luts.push_back(std::move(lut));
    }
    for (unsigned i = 0; i < desc->getNum3DTextures(); ++i) {
      const char *texture = nullptr, *sampler = nullptr;
      unsigned edge = 0;
      OCIO::Interpolation interpolation;
      desc->get3DTexture(i, texture, sampler, edge, interpolation);
      const float* values = nullptr;
      desc->get3DTextureValues(i, values);
      DisplayShader::Lut lut;
      lut.sampler = sampler;
      lut.width = lut.height = lut.depth = int(edge);
      lut.linear = interpolation != OCIO::INTERP_NEAREST;
      lut.values.assign(values, values + size_t(edge) * edge * edge * 3);
      shader.luts.push_back(std::move(lut));
    }
    for (unsigned i = 0; i < desc->getNumUniforms(); ++i) {
      OCIO::GpuShaderDesc::UniformData data;
      DisplayShader::Uniform uniform;
      uniform.name = desc->getUniform(i, data);
      if (data.m_type == OCIO::UNIFORM_DOUBLE)
        uniform.values = {float(data.m_getDouble())};
      else if (data.m_type == OCIO::UNIFORM_BOOL)
        uniform.values = {data.m_getBool() ? 1.0f : 0.0f};
      else if (data.m_type == OCIO::UNIFORM_FLOAT3) {
        const auto v = data.m_getFloat3();
        uniform.values = {v[0], v[1], v[2]};
      } else {
        throw Error("the display transform needs a uniform of a kind the preview does not set (" +
                    uniform.name + ")");
      }
      shader.uniforms.push_back(std::move(uniform));
    }
  } catch (const OCIO::Exception& e) {
    throw Error("cannot make the GPU form of the display transform of '" + from + "' (" + source_ +
                "): " + e.what());
  }
  return shader;
}

std::string colorNamesText(const ColorConfig& colors) {
  std::string text = "OCIO config: " + colors.source() +
                     "\nscene-linear working space: " + colors.linearSpace() +
                     "\nroles (each usable as a colour-space name):\n";
  const std::vector<ColorName> names = colors.names();
  for (const ColorName& n : names)
    if (n.kind == ColorName::Kind::Role) text += "  " + n.name + " -> " + n.space + "\n";
  text += "colour spaces [aliases]:\n";
  for (const ColorName& space : names) {
    if (space.kind != ColorName::Kind::Space) continue;
    std::string aliases;
    for (const ColorName& n : names)
      if (n.kind == ColorName::Kind::Alias && n.space == space.name)
        aliases += (aliases.empty() ? "" : ", ") + n.name;
    text += "  " + space.name + (aliases.empty() ? "" : " [" + aliases + "]") + "\n";
  }
  return text;
}

}  // namespace weft
