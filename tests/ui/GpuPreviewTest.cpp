// The GPU preview against the CPU render (run under Xvfb with Mesa's OpenGL: ctest ui.gpu_preview).
// On the bundled clip with its true UV maps (folds, so footprints of every shape), the shelf's
// textures at several placements and two display transforms, the GPU frame may differ from the
// CPU's over the garment (2 px at the matte edge left out) by at most 1/255 on average and 3/255 at
// the 99.5th percentile.
#include <QTest>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "GpuPreview.h"
#include "ImageConversion.h"
#include "TempDir.h"
#include "clip/Clip.h"
#include "color/ColorConfig.h"
#include "common/AtomicFile.h"
#include "prepare/Shading.h"
#include "retexture/FabricTexture.h"
#include "retexture/RenderJob.h"

using namespace weft;
namespace fs = std::filesystem;

namespace {
struct Difference {
  double mean = 0, p995 = 0;
  size_t pixels = 0;
};

// Over the garment at least 3 px inside its matte.
Difference compare(const QImage& a, const QImage& b, const Image& inside) {
  std::vector<int> d;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      if (inside.at(x, y, 0) <= 2.0f) continue;
      const QRgb p = a.pixel(x, y), q = b.pixel(x, y);
      d.push_back(std::abs(qRed(p) - qRed(q)));
      d.push_back(std::abs(qGreen(p) - qGreen(q)));
      d.push_back(std::abs(qBlue(p) - qBlue(q)));
    }
  Difference r;
  if (d.empty()) return r;
  double sum = 0;
  for (int v : d) sum += v;
  r.mean = sum / d.size();
  std::sort(d.begin(), d.end());
  r.p995 = d[std::min(d.size() - 1, size_t(0.995 * d.size()))];
  r.pixels = d.size() / 3;
  return r;
}
// An OCIO config with linear, sRGB and one view whose colour space is `viewTransform` from the
// scene reference.
std::string configWithView(const std::string& viewTransform) {
  return R"(ocio_profile_version: 2
search_path: "."
roles:
  default: sRGB
  scene_linear: linear
displays:
  monitor:
    - !<View> {name: Test, colorspace: view}
colorspaces:
  - !<ColorSpace>
    name: linear
  - !<ColorSpace>
    name: sRGB
    from_scene_reference: !<ExponentWithLinearTransform> {gamma: 2.4, offset: 0.055, direction: inverse}
  - !<ColorSpace>
    name: view
    from_scene_reference: )" +
         viewTransform + "\n";
}
}  // namespace

class GpuPreviewTest : public QObject {
  Q_OBJECT
 private slots:
  void matchesTheCpuRenderOverTheGarment() {
    QString whyNot;
    auto gpu = ui::GpuPreview::create(whyNot);
    QVERIFY2(gpu, qPrintable("no GPU preview under Xvfb: " + whyNot));
    qInfo("%s", qPrintable(gpu->renderer()));
    const Clip clip = Clip::open(WEFT_DEFAULT_CLIP);
    const fs::path uv = fs::path(WEFT_DEFAULT_CLIP) / "gt/uv";
    test::TempDir cache;
    // Beside the built-in sRGB curve: a config whose view is a matrix, and one whose view goes
    // through a 1D LUT file (a gamma of 1/2.2 in 65 steps), so OCIO's GPU form brings a LUT
    // texture for the preview to upload.
    writeTextAtomically(
        cache / "dim.ocio",
        configWithView(
            R"(!<GroupTransform> {children: [!<MatrixTransform> {matrix: [0.6, 0, 0, 0, 0, 0.6, 0, 0, 0, 0, 0.6, 0, 0, 0, 0, 1]}, !<ExponentWithLinearTransform> {gamma: 2.4, offset: 0.055, direction: inverse}]})"));
    std::string lut = "Version 1\nFrom 0.0 1.0\nLength 65\nComponents 1\n{\n";
    for (int i = 0; i < 65; ++i) lut += std::to_string(std::pow(i / 64.0, 1 / 2.2)) + "\n";
    writeTextAtomically(cache / "curve.spi1d", lut + "}\n");
    writeTextAtomically(
        cache / "lut.ocio",
        configWithView("!<FileTransform> {src: curve.spi1d, interpolation: linear}"));
    const std::shared_ptr<const ColorConfig> configs[] = {
        ColorConfig::builtIn(), ColorConfig::load((cache / "dim.ocio").string()),
        ColorConfig::load((cache / "lut.ocio").string())};
    struct Case {
      const char* texture;
      double cmPerRepeat, rotation, offset;
      const char* wrap;
    } cases[] = {{"checks.png", 12, 0, 0, "periodic"},
                 {"checks.png", 5, 30, 0.3, "periodic"},
                 {"stripes.png", 20, 75, 0.1, "clamp"},
                 {"stripes.png", 40, -20, 0.2, "decal"}};
    for (const auto& colors : configs) {
      const DisplayShader display =
          colors->displayShader(colors->linearSpace(), "", "", "OCIODisplay");
      if (colors->source().find("lut.ocio") != std::string::npos)
        QVERIFY2(!display.luts.empty(), "the LUT view has no LUT");
      gpu->setDisplay(display);
      const auto shading = clipShading(clip, *colors, uv, RenderSettings{}, nullptr);
      for (int t : {0, 5}) {
        const ClipFrame in(clip, *colors, uv, t, true, shading->needsNormals());
        const RetextureLayers layers = retextureLayers(clip, in, *shading, RenderSettings{}, {});
        gpu->setFrame(layers);
        // The CPU render as the viewer shows it.
        auto onCpu = [&](const FabricTexture& texture, const RenderSettings& settings) {
          Image cpu = renderFrame(clip, *colors, in, *shading, texture, settings, {});
          colors->toDisplay(cpu, clip.settings().colorSpace);
          return ui::toQImage(cpu);
        };
        for (const Case& c : cases) {
          RenderSettings settings;
          settings.texture.file = std::string(WEFT_TEXTURE_SHELF) + "/" + c.texture;
          settings.texture.cmPerRepeat = c.cmPerRepeat;
          settings.texture.rotationDegrees = c.rotation;
          settings.texture.offsetU = c.offset;
          settings.texture.wrap = c.wrap;
          const FabricTexture texture(settings.texture, *colors, cache.path());
          gpu->setTexture(texture);
          const QImage onGpu = gpu->render(settings.featherPixels, 1.0f),
                       cpu = onCpu(texture, settings);
          const Difference d = compare(onGpu, cpu, layers.inside);
          if (qEnvironmentVariableIsSet("WEFT_GPU_TEST_IMAGES"))  // to look at
            onGpu.save(QString("%1/gpu-%2-%3-%4.png")
                           .arg(qgetenv("WEFT_GPU_TEST_IMAGES"))
                           .arg(t)
                           .arg(c.texture)
                           .arg(c.wrap));
          const QString what = QString(
                                   "%1, frame %2, %3 at %4 cm, %5 deg, %6: mean %7/255, 99.5th "
                                   "percentile %8/255 over %9 px")
                                   .arg(QString::fromStdString(colors->source()))
                                   .arg(t)
                                   .arg(c.texture)
                                   .arg(c.cmPerRepeat)
                                   .arg(c.rotation)
                                   .arg(c.wrap)
                                   .arg(d.mean, 0, 'f', 3)
                                   .arg(d.p995)
                                   .arg(d.pixels);
          qInfo("%s", qPrintable(what));
          QVERIFY2(d.pixels > 5000, qPrintable(what));
          QVERIFY2(d.mean <= 1.0 && d.p995 <= 3.0, qPrintable(what));
          // Outside the garment both are the frame itself.
          QCOMPARE(onGpu.pixel(0, 0), cpu.pixel(0, 0));
        }
        // The comparison can fail: another placement is far from this one.
        RenderSettings other;
        other.texture.file = std::string(WEFT_TEXTURE_SHELF) + "/checks.png";
        other.texture.cmPerRepeat = 12;
        other.texture.rotationDegrees = 10;
        gpu->setTexture(FabricTexture(other.texture, *colors, cache.path()));
        other.texture.rotationDegrees = 0;
        const Difference wrong = compare(
            gpu->render(other.featherPixels, 1.0f),
            onCpu(FabricTexture(other.texture, *colors, cache.path()), other), layers.inside);
        QVERIFY2(wrong.p995 > 20, qPrintable(QString::number(wrong.p995)));
      }
    }
  }

  // The motion blur and the grain are the render's too: the same taps along the cloth's motion,
  // the same grain field (added in display values, which for the sRGB clip on the sRGB display
  // are its own), within the same tolerance; and far from the frame without them.
  void motionBlurAndGrainAreTheRenders() {
    QString whyNot;
    auto gpu = ui::GpuPreview::create(whyNot);
    QVERIFY2(gpu, qPrintable("no GPU preview under Xvfb: " + whyNot));
    const auto colors = ColorConfig::builtIn();
    const Clip clip = Clip::open(WEFT_DEFAULT_CLIP);
    const fs::path uv = fs::path(WEFT_DEFAULT_CLIP) / "gt/uv";
    test::TempDir cache;
    RenderSettings settings;
    settings.texture.file = std::string(WEFT_TEXTURE_SHELF) + "/checks.png";
    settings.texture.cmPerRepeat = 12;
    settings.shutterAngle = 360;
    const std::array<double, 3> grain{0.03, 0.02, 0.01};
    const FabricTexture texture(settings.texture, *colors, cache.path());
    gpu->setDisplay(colors->displayShader(colors->linearSpace(), "", "", "OCIODisplay"));
    gpu->setTexture(texture);
    const auto shading = clipShading(clip, *colors, uv, settings, nullptr);
    const ClipFrame in(clip, *colors, uv, 3, true, shading->needsNormals(), true);
    const RetextureLayers layers = retextureLayers(clip, in, *shading, settings, grain);
    gpu->setFrame(layers);
    auto onCpu = [&](const RenderSettings& s, const std::array<double, 3>& g) {
      Image cpu = renderFrame(clip, *colors, in, *shading, texture, s, g);
      colors->toDisplay(cpu, clip.settings().colorSpace);
      return ui::toQImage(cpu);
    };
    const QImage onGpu = gpu->render(settings.featherPixels, 1.0f);
    const Difference d = compare(onGpu, onCpu(settings, grain), layers.inside);
    const QString what = QString("blurred and grainy: mean %1/255, 99.5th percentile %2/255")
                             .arg(d.mean, 0, 'f', 3)
                             .arg(d.p995);
    qInfo("%s", qPrintable(what));
    QVERIFY2(d.pixels > 5000 && d.mean <= 1.0 && d.p995 <= 3.0, qPrintable(what));
    RenderSettings still = settings;
    still.shutterAngle = 0;
    const Difference sharp = compare(onGpu, onCpu(still, {}), layers.inside);
    QVERIFY2(sharp.mean > 4 * d.mean + 1, qPrintable(QString::number(sharp.mean)));
    const Difference clean = compare(onGpu, onCpu(settings, {}), layers.inside);
    QVERIFY2(clean.mean > 2 * d.mean + 1, qPrintable(QString::number(clean.mean)));
  }

  // A texture larger than the preview's side is drawn from its finest level that fits, packed
  // where the caller chose (the texture loader's worker), and is still the texture the CPU
  // draws, only softer.
  void aLargeTextureIsShownFromACoarserLevel() {
    QString whyNot;
    auto gpu = ui::GpuPreview::create(whyNot);
    QVERIFY2(gpu, qPrintable("no GPU preview under Xvfb: " + whyNot));
    QVERIFY(gpu->atlasSide() > 0 && gpu->atlasSide() <= ui::GpuPreview::kPreviewSide);
    const auto colors = ColorConfig::builtIn();
    const Clip clip = Clip::open(WEFT_DEFAULT_CLIP);
    const fs::path uv = fs::path(WEFT_DEFAULT_CLIP) / "gt/uv";
    test::TempDir cache;
    RenderSettings settings;
    settings.texture.file = std::string(WEFT_TEXTURE_SHELF) + "/checks.png";
    settings.texture.cmPerRepeat = 400;  // magnified: the CPU reads the finest level
    const FabricTexture texture(settings.texture, *colors, cache.path());
    const int full = std::max(texture.width(), texture.height());
    const auto packed =
        std::make_shared<ui::TextureAtlas>(ui::GpuPreview::packAtlas(texture, full / 2));
    QCOMPARE(packed->texelsId, texture.texelsId());
    QCOMPARE(std::max(packed->levels[0][2], packed->levels[0][3]), full / 2);
    QCOMPARE(packed->levels.size(), texture.mipLevels(0).size() - 1);
    gpu->setDisplay(colors->displayShader(colors->linearSpace(), "", "", "OCIODisplay"));
    QCOMPARE(gpu->setTexture(texture, packed), full / 2);
    const auto shading = clipShading(clip, *colors, uv, settings, nullptr);
    const ClipFrame in(clip, *colors, uv, 0, true, shading->needsNormals());
    const RetextureLayers layers = retextureLayers(clip, in, *shading, settings, {});
    gpu->setFrame(layers);
    Image cpu = renderFrame(clip, *colors, in, *shading, texture, settings, {});
    colors->toDisplay(cpu, clip.settings().colorSpace);
    const Difference d =
        compare(gpu->render(settings.featherPixels, 1.0f), ui::toQImage(cpu), layers.inside);
    // Softer at the checks' edges (1.5/255 on average when measured), so it is the coarser
    // level that is drawn, and near the CPU's everywhere else.
    qInfo("coarser level: mean %.2f/255, 99.5th percentile %.1f/255", d.mean, d.p995);
    QVERIFY2(d.mean >= 0.3 && d.mean <= 3.0, qPrintable(QString::number(d.mean)));
  }
};

QTEST_MAIN(GpuPreviewTest)
#include "GpuPreviewTest.moc"
