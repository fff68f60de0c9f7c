#include "color/ColorConfig.h"

#include <OpenColorIO/OpenColorIO.h>

#include <cstdlib>
#include <filesystem>

#include "common/Error.h"

namespace OCIO = OCIO_NAMESPACE;

namespace weft {

struct ColorConfig::Impl {
  OCIO::ConstConfigRcPtr config;
};

namespace {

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

  config->setRole(OCIO::ROLE_SCENE_LINEAR, "Linear Rec.709");
  config->setRole(OCIO::ROLE_REFERENCE, "Linear Rec.709");
  config->setRole(OCIO::ROLE_DEFAULT, "sRGB");
  config->setRole(OCIO::ROLE_DATA, "Raw");
  config->setRole(OCIO::ROLE_COLOR_PICKING, "sRGB");
  config->setRole(OCIO::ROLE_TEXTURE_PAINT, "sRGB");
  config->addDisplayView("sRGB", "Standard", "sRGB", "");
  config->addDisplayView("sRGB", "Raw", "Raw", "");
  config->validate();
  return config;
}

void apply(const OCIO::ConstProcessorRcPtr& processor, Image& image, const std::string& what) {
  if (image.channels != 3 && image.channels != 4)
    throw Error(what + ": colour conversion needs an RGB or RGBA image, not " +
                std::to_string(image.channels) + " channels");
  OCIO::PackedImageDesc desc(image.pixels.data(), image.width, image.height, image.channels);
  processor->getDefaultCPUProcessor()->apply(desc);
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
  return impl_->config->getColorSpace(name.c_str()) != nullptr;
}

void ColorConfig::convert(Image& image, const std::string& from, const std::string& to) const {
  for (const std::string& name : {from, to}) {
    if (!hasColorSpace(name))
      throw Error("colour space '" + name + "' is not in the OCIO config (" + source_ + ")");
  }
  if (from == to) return;
  try {
    apply(impl_->config->getProcessor(from.c_str(), to.c_str()), image, from + " -> " + to);
  } catch (const OCIO::Exception& e) {
    throw Error("cannot convert '" + from + "' to '" + to + "' with the OCIO config (" + source_ +
                "): " + e.what());
  }
}

namespace {
// The processor of a display/view transform (empty names: the config's defaults).
OCIO::ConstProcessorRcPtr displayProcessor(const OCIO::ConstConfigRcPtr& config,
                                           const std::string& source, const std::string& from,
                                           const std::string& display, const std::string& view) {
  if (!config->getColorSpace(from.c_str()))
    throw Error("colour space '" + from + "' is not in the OCIO config (" + source + ")");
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
  apply(displayProcessor(impl_->config, source_, from, display, view), image, from + " -> display");
}

DisplayShader ColorConfig::displayShader(const std::string& from, const std::string& display,
                                         const std::string& view,
                                         const std::string& functionName) const {
  const auto processor = displayProcessor(impl_->config, source_, from, display, view);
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

}  // namespace weft
