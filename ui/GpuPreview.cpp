#include "GpuPreview.h"

#include <QFile>
#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QOpenGLExtraFunctions>
#include <QOpenGLFramebufferObject>
#include <QOpenGLShaderProgram>
#include <QOpenGLVertexArrayObject>
#include <algorithm>
#include <vector>

#include "color/ColorConfig.h"
#include "common/Error.h"
#include "retexture/FabricTexture.h"
#include "retexture/RenderJob.h"

namespace weft::ui {

namespace {
constexpr int kMaxLevels = 24;  // shaders/retexture.frag's levels[]
enum Unit { kFrame, kShading, kUv, kFootprints, kInside, kEdge, kMotion, kAtlas, kFirstLut };
constexpr int kFrameLayers = kAtlas - kFrame;

QString resourceText(const QString& name) {
  QFile file(name);
  if (!file.open(QIODevice::ReadOnly))
    throw Error("the preview's shader " + name.toStdString() + " is missing from the program");
  return QString::fromUtf8(file.readAll());
}

using TexImage1D = void(QOPENGLF_APIENTRYP)(GLenum, GLint, GLint, GLsizei, GLint, GLenum, GLenum,
                                            const void*);
}  // namespace

struct GpuPreview::Impl {
  QOpenGLContext context;
  QOffscreenSurface surface;
  QOpenGLExtraFunctions* gl = nullptr;
  TexImage1D texImage1D = nullptr;
  std::unique_ptr<QOpenGLShaderProgram> program;
  std::unique_ptr<QOpenGLFramebufferObject> target;
  QOpenGLVertexArrayObject vertexArray;
  GLuint frameTextures[kFrameLayers] = {};
  GLuint atlas = 0;
  std::vector<GLuint> luts;
  std::vector<GLenum> lutTargets;
  int width = 0, height = 0;
  std::string atlasKey;
  std::vector<std::array<int, 4>> levels;
  std::array<double, 6> coordinateMap{};
  int wrapMode = 0;
  double cmPerPixel = 1;
  double shutter = 0;
  std::array<double, 3> grain{};
  int frame = 0;

  void makeCurrent() {
    if (!context.makeCurrent(&surface)) throw Error("the GPU preview lost its OpenGL context");
  }
  GLuint texture2D(GLuint existing, GLenum internal, int w, int h, GLenum format,
                   const float* data) {
    GLuint id = existing;
    if (!id) gl->glGenTextures(1, &id);
    gl->glBindTexture(GL_TEXTURE_2D, id);
    gl->glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl->glTexImage2D(GL_TEXTURE_2D, 0, internal, w, h, 0, format, GL_FLOAT, data);
    gl->glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl->glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl->glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
    return id;
  }
};

std::unique_ptr<GpuPreview> GpuPreview::create(QString& whyNot) {
  auto impl = std::make_unique<Impl>();
  QSurfaceFormat format;
  format.setVersion(4, 0);
  format.setProfile(QSurfaceFormat::CoreProfile);
  impl->context.setFormat(format);
  if (!impl->context.create()) {
    whyNot = QObject::tr("no OpenGL context can be made here");
    return nullptr;
  }
  const QSurfaceFormat got = impl->context.format();
  if (got.majorVersion() < 4) {
    whyNot = QObject::tr("OpenGL %1.%2 is too old (the preview needs 4.0)")
                 .arg(got.majorVersion())
                 .arg(got.minorVersion());
    return nullptr;
  }
  impl->surface.setFormat(got);
  impl->surface.create();
  if (!impl->surface.isValid() || !impl->context.makeCurrent(&impl->surface)) {
    whyNot = QObject::tr("the OpenGL context cannot draw offscreen");
    return nullptr;
  }
  impl->gl = impl->context.extraFunctions();
  impl->texImage1D = reinterpret_cast<TexImage1D>(impl->context.getProcAddress("glTexImage1D"));
  impl->vertexArray.create();
  return std::unique_ptr<GpuPreview>(new GpuPreview(std::move(impl)));
}

GpuPreview::GpuPreview(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

GpuPreview::~GpuPreview() {
  Impl& m = *impl_;
  if (!m.context.makeCurrent(&m.surface)) return;
  m.gl->glDeleteTextures(kFrameLayers, m.frameTextures);
  if (m.atlas) m.gl->glDeleteTextures(1, &m.atlas);
  if (!m.luts.empty()) m.gl->glDeleteTextures(GLsizei(m.luts.size()), m.luts.data());
  m.target.reset();
  m.program.reset();
  m.vertexArray.destroy();
  m.context.doneCurrent();
}

QString GpuPreview::renderer() const {
  Impl& m = *impl_;
  m.makeCurrent();
  const QSurfaceFormat f = m.context.format();
  return QObject::tr("OpenGL %1.%2 on %3")
      .arg(f.majorVersion())
      .arg(f.minorVersion())
      .arg(reinterpret_cast<const char*>(m.gl->glGetString(GL_RENDERER)));
}

void GpuPreview::setDisplay(const DisplayShader& display) {
  Impl& m = *impl_;
  m.makeCurrent();
  QString fragment = resourceText(":/shaders/retexture.frag");
  // OCIO's function replaces the marker line; it declares its own LUT samplers and uniforms.
  const QString marker = "// OCIO_DISPLAY_SHADER";
  const int at = fragment.indexOf(marker);
  const int end = fragment.indexOf('\n', at);
  fragment.replace(at, end - at, QString::fromStdString(display.glsl));
  auto program = std::make_unique<QOpenGLShaderProgram>();
  if (!program->addShaderFromSourceCode(QOpenGLShader::Vertex,
                                        resourceText(":/shaders/fullscreen.vert")) ||
      !program->addShaderFromSourceCode(QOpenGLShader::Fragment, fragment) || !program->link())
    throw Error("the GPU preview's shaders do not compile here: " + program->log().toStdString());
  if (!m.luts.empty()) m.gl->glDeleteTextures(GLsizei(m.luts.size()), m.luts.data());
  m.luts.assign(display.luts.size(), 0);
  m.lutTargets.clear();
  if (!m.luts.empty()) m.gl->glGenTextures(GLsizei(m.luts.size()), m.luts.data());
  program->bind();
  for (size_t i = 0; i < display.luts.size(); ++i) {
    const DisplayShader::Lut& lut = display.luts[i];
    const GLenum target = lut.depth > 1        ? GL_TEXTURE_3D
                          : lut.oneDimensional ? GL_TEXTURE_1D
                                               : GL_TEXTURE_2D;
    const GLenum format = lut.channels == 1 ? GL_RED : GL_RGB,
                 internal = lut.channels == 1 ? GL_R32F : GL_RGB32F;
    m.gl->glActiveTexture(GL_TEXTURE0 + kFirstLut + GLenum(i));
    m.gl->glBindTexture(target, m.luts[i]);
    m.gl->glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (target == GL_TEXTURE_3D)
      m.gl->glTexImage3D(target, 0, internal, lut.width, lut.height, lut.depth, 0, format, GL_FLOAT,
                         lut.values.data());
    else if (target == GL_TEXTURE_1D) {
      if (!m.texImage1D)
        throw Error("the OpenGL driver has no 1D textures, which the display transform needs");
      m.texImage1D(target, 0, internal, lut.width, 0, format, GL_FLOAT, lut.values.data());
    } else
      m.gl->glTexImage2D(target, 0, internal, lut.width, lut.height, 0, format, GL_FLOAT,
                         lut.values.data());
    const GLint filter = lut.linear ? GL_LINEAR : GL_NEAREST;
    m.gl->glTexParameteri(target, GL_TEXTURE_MIN_FILTER, filter);
    m.gl->glTexParameteri(target, GL_TEXTURE_MAG_FILTER, filter);
    for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
      m.gl->glTexParameteri(target, wrap, GL_CLAMP_TO_EDGE);
    program->setUniformValue(lut.sampler.c_str(), GLint(kFirstLut + i));
    m.lutTargets.push_back(target);
  }
  for (const DisplayShader::Uniform& u : display.uniforms) {
    if (u.values.size() == 3)
      program->setUniformValue(u.name.c_str(), u.values[0], u.values[1], u.values[2]);
    else
      program->setUniformValue(u.name.c_str(), u.values.at(0));
  }
  const char* samplers[] = {"frameLinear", "shadingMap", "uvMap",     "footprints",
                            "inside",      "edgeMap",    "motionMap", "fabricAtlas"};
  for (int unit = 0; unit <= kAtlas; ++unit) program->setUniformValue(samplers[unit], unit);
  program->setUniformValue("maxAnisotropy", FabricTexture::kMaxAnisotropy);
  m.program = std::move(program);
}

TextureAtlas GpuPreview::packAtlas(const FabricTexture& texture, int maxSide) {
  TextureAtlas atlas;
  atlas.texelsId = texture.texelsId();
  const std::vector<Image> levels = texture.mipLevels(maxSide);
  if (levels.empty() || int(levels.size()) > kMaxLevels)
    throw Error("texture " + texture.placement().file + ": unexpected MIP levels");
  // The levels side by side: the finest on the left, the others stacked to its right, so the
  // atlas is 1.5 times as wide as the finest level it holds.
  int y = 0;
  atlas.width = levels[0].width;
  atlas.height = levels[0].height;
  atlas.levels.push_back({0, 0, levels[0].width, levels[0].height});
  for (size_t i = 1; i < levels.size(); ++i) {
    atlas.levels.push_back({levels[0].width, y, levels[i].width, levels[i].height});
    atlas.width = std::max(atlas.width, levels[0].width + levels[i].width);
    y += levels[i].height;
    atlas.height = std::max(atlas.height, y);
  }
  atlas.pixels.assign(size_t(atlas.width) * atlas.height * 4, 0.0f);
  for (size_t i = 0; i < levels.size(); ++i) {
    const auto& [x0, y0, w, h] = atlas.levels[i];
    for (int row = 0; row < h; ++row)
      std::copy_n(&levels[i].pixels[size_t(row) * w * 4], size_t(w) * 4,
                  &atlas.pixels[(size_t(y0 + row) * atlas.width + x0) * 4]);
  }
  return atlas;
}

int GpuPreview::atlasSide() const {
  GLint largest = 0;
  impl_->makeCurrent();
  impl_->gl->glGetIntegerv(GL_MAX_TEXTURE_SIZE, &largest);
  // The atlas is 1.5 times its finest level; a preview needs no more than kPreviewSide.
  return std::min(kPreviewSide, int(largest) * 2 / 3);
}

int GpuPreview::setTexture(const FabricTexture& texture,
                           std::shared_ptr<const TextureAtlas> packed) {
  Impl& m = *impl_;
  m.makeCurrent();
  const TexturePlacement& p = texture.placement();
  m.coordinateMap = texture.coordinateMap();
  m.wrapMode = p.wrap == "periodic" ? 0 : p.wrap == "clamp" ? 1 : 2;
  // Not the names: the same file and colour space under another OCIO config are other texels.
  const std::string key = texture.texelsId();
  if (key == m.atlasKey) return m.levels.empty() ? 0 : std::max(m.levels[0][2], m.levels[0][3]);
  if (!packed || packed->texelsId != key)
    packed = std::make_shared<TextureAtlas>(packAtlas(texture, atlasSide()));
  m.gl->glActiveTexture(GL_TEXTURE0 + kAtlas);
  m.atlas = m.texture2D(m.atlas, GL_RGBA32F, packed->width, packed->height, GL_RGBA,
                        packed->pixels.data());
  m.levels = packed->levels;
  m.atlasKey = key;
  return std::max(m.levels[0][2], m.levels[0][3]);
}

void GpuPreview::setFrame(const RetextureLayers& layers) {
  Impl& m = *impl_;
  m.makeCurrent();
  m.width = layers.linear.width;
  m.height = layers.linear.height;
  m.cmPerPixel = layers.cmPerPixel;
  m.shutter = layers.motion.empty() ? 0.0 : layers.shutter;
  m.grain = layers.grain;
  m.frame = layers.frame;
  const Image still = Image::make(1, 1, 2);  // no motion: the shader does not read it
  struct Upload {
    const Image* image;
    GLenum internal, format;
  } uploads[] = {{&layers.linear, GL_RGB32F, GL_RGB},
                 {&layers.shading, GL_RGB32F, GL_RGB},
                 {&layers.uv, GL_RGBA32F, GL_RGBA},
                 {&layers.footprints, GL_RGBA32F, GL_RGBA},
                 {&layers.inside, GL_RG32F, GL_RG},
                 {&layers.edge, GL_RGBA32F, GL_RGBA},
                 {layers.motion.empty() ? &still : &layers.motion, GL_RG32F, GL_RG}};
  for (int i = 0; i < kFrameLayers; ++i) {
    const Image& image = *uploads[i].image;
    if (&image != &still && (image.width != m.width || image.height != m.height))
      throw Error("the preview's layers of a frame differ in size");
    m.gl->glActiveTexture(GL_TEXTURE0 + kFrame + i);
    m.frameTextures[i] = m.texture2D(m.frameTextures[i], uploads[i].internal, image.width,
                                     image.height, uploads[i].format, image.pixels.data());
  }
  if (!m.target || m.target->width() != m.width || m.target->height() != m.height)
    m.target = std::make_unique<QOpenGLFramebufferObject>(
        m.width, m.height, QOpenGLFramebufferObject::NoAttachment, GL_TEXTURE_2D, GL_RGBA8);
}

QImage GpuPreview::render(double featherPixels, float opacity) {
  Impl& m = *impl_;
  if (!m.program || !m.target || !m.atlas)
    throw Error("the GPU preview has no display, frame or texture yet");
  m.makeCurrent();
  m.target->bind();
  m.gl->glViewport(0, 0, m.width, m.height);
  m.program->bind();
  for (int i = 0; i < kFrameLayers; ++i) {
    m.gl->glActiveTexture(GL_TEXTURE0 + kFrame + i);
    m.gl->glBindTexture(GL_TEXTURE_2D, m.frameTextures[i]);
  }
  m.gl->glActiveTexture(GL_TEXTURE0 + kAtlas);
  m.gl->glBindTexture(GL_TEXTURE_2D, m.atlas);
  for (size_t i = 0; i < m.luts.size(); ++i) {
    m.gl->glActiveTexture(GL_TEXTURE0 + kFirstLut + GLenum(i));
    m.gl->glBindTexture(m.lutTargets[i], m.luts[i]);
  }
  QOpenGLShaderProgram& p = *m.program;
  p.setUniformValue("levelCount", int(m.levels.size()));
  for (size_t i = 0; i < m.levels.size(); ++i) {
    const auto& [x, y, w, h] = m.levels[i];
    m.gl->glUniform4i(p.uniformLocation(("levels[" + std::to_string(i) + "]").c_str()), x, y, w, h);
  }
  GLfloat map[6];
  for (int i = 0; i < 6; ++i) map[i] = GLfloat(m.coordinateMap[i]);
  m.gl->glUniform1fv(p.uniformLocation("coordinateMap"), 6, map);
  p.setUniformValue("wrapMode", m.wrapMode);
  p.setUniformValue("cmPerPixel", GLfloat(m.cmPerPixel));
  p.setUniformValue("featherPixels", GLfloat(featherPixels));
  p.setUniformValue("opacity", opacity);
  p.setUniformValue("imageHeight", m.height);
  p.setUniformValue("imageWidth", m.width);
  p.setUniformValue("shutter", GLfloat(m.shutter));
  p.setUniformValue("grainSigma", GLfloat(m.grain[0]), GLfloat(m.grain[1]), GLfloat(m.grain[2]));
  p.setUniformValue("frameIndex", m.frame);
  m.vertexArray.bind();
  m.gl->glDrawArrays(GL_TRIANGLES, 0, 3);
  m.vertexArray.release();
  QImage image = m.target->toImage(true).convertToFormat(QImage::Format_RGB888);
  m.target->release();
  return image;
}

}  // namespace weft::ui
