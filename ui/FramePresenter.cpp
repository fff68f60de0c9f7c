#include "FramePresenter.h"

#include <QAction>
#include <QComboBox>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QMessageBox>
#include <QSlider>
#include <QSpinBox>
#include <QTimer>
#include <QToolBar>

#include "ClipViewer.h"
#include "FitController.h"
#include "FitPanel.h"
#include "GpuPreview.h"
#include "ImageConversion.h"
#include "JobRunner.h"
#include "MainWindow.h"
#include "PlacementTool.h"
#include "ProjectDocument.h"
#include "TextureLoader.h"
#include "TexturePanel.h"
#include "Timeline.h"
#include "clip/LayerOverlay.h"
#include "color/ColorConfig.h"
#include "common/Error.h"
#include "common/Parallel.h"
#include "io/ImageIO.h"
#include "prepare/DensePoseProxy.h"
#include "prepare/Grain.h"
#include "prepare/Shading.h"
#include "retexture/FabricTexture.h"
#include "retexture/RenderJob.h"

namespace fs = std::filesystem;

namespace weft::ui {

FramePresenter::FramePresenter(MainWindow& window) : QObject(&window), window_(window) {
  QToolBar* bar = window.addToolBar(tr("View"));
  bar->setObjectName("viewToolBar");
  bar->addWidget(new QLabel(tr(" Layer: "), &window));
  layer_ = new QComboBox(&window);
  layer_->addItem(tr("Frame only"), "none");
  layer_->addItem(tr("Garment mask"), "mask");
  layer_->addItem(tr("Holdout (in front of the garment)"), "holdout");
  layer_->addItem(tr("Normals"), "normals");
  layer_->addItem(tr("Facing away (cloth showing its back: not fitted)"), "facing-away");
  layer_->addItem(tr("Proxy UV grid (DensePose)"), "proxy-grid");
  layer_->addItem(tr("UV grid (fitted map)"), "uv-grid");
  layer_->addItem(tr("UV as colours (fitted map)"), "uv-colours");
  layer_->addItem(tr("Fit quality (distortion: green none, red large)"), "fit-quality");
  layer_->addItem(tr("Fold lines (where a fold may hide cloth)"), "fold-lines");
  layer_->addItem(tr("Re-textured"), "retextured");
  layer_->addItem(tr("Before / after split"), "split");
  layer_->setToolTip(tr("What to blend over the frame"));
  bar->addWidget(layer_);
  shownLayer_ = layer();
  bar->addWidget(new QLabel(tr("  Opacity: "), &window));
  opacity_ = new QSlider(Qt::Horizontal, &window);
  opacity_->setRange(0, 100);
  opacity_->setValue(50);
  opacity_->setMaximumWidth(140);
  opacity_->setToolTip(tr("Opacity of the layer over the frame"));
  bar->addWidget(opacity_);
  placement_ = new PlacementTool(window, bar);
  gridSpacing_ = new QSpinBox(&window);
  gridSpacing_->setRange(3, 200);
  gridSpacing_->setValue(10);
  gridSpacing_->setPrefix(tr("  Grid every "));
  gridSpacing_->setSuffix(tr(" px"));
  gridSpacing_->setToolTip(tr("Spacing of the UV grid's lines, in pixels of the cloth"));
  gridAction_ = bar->addWidget(gridSpacing_);
  auto* splitBox = new QWidget(&window);
  auto* splitRow = new QHBoxLayout(splitBox);
  splitRow->setContentsMargins(6, 0, 0, 0);
  splitRow->addWidget(new QLabel(tr("Split:"), splitBox));
  split_ = new QSlider(Qt::Horizontal, splitBox);
  splitRow->addWidget(split_);
  split_->setRange(0, 100);
  split_->setValue(50);
  split_->setMaximumWidth(140);
  split_->setToolTip(
      tr("Where the split falls: the frame as it is on the left, re-textured on the right"));
  splitAction_ = bar->addWidget(splitBox);
  auto redraw = [this] { show(window_.timeline()->frame()); };
  connect(gridSpacing_, &QSpinBox::valueChanged, this, redraw);
  connect(split_, &QSlider::valueChanged, this, redraw);
  connect(window.viewer(), &ClipViewer::dividerDragged, split_,
          [this](double share) { split_->setValue(int(std::lround(share * 100))); });
  connect(layer_, &QComboBox::currentIndexChanged, this, [this, redraw] {
    layerOpacity_[shownLayer_] = opacity_->value();
    shownLayer_ = layer();
    const bool picture = shownLayer_ == "retextured" || shownLayer_ == "split";
    const QSignalBlocker quiet(opacity_);
    opacity_->setValue(layerOpacity_.value(shownLayer_, picture ? 100 : 50));
    redraw();
  });
  connect(opacity_, &QSlider::valueChanged, this, redraw);
  textureLoader_ = new TextureLoader(this);
  connect(textureLoader_, &TextureLoader::progressed, &window, &MainWindow::statusMessage);
  connect(textureLoader_, &TextureLoader::loaded, this, &FramePresenter::textureLoaded);
  connect(textureLoader_, &TextureLoader::failed, this, [this](const QString& message) {
    window_.statusMessage(tr("Cannot use the texture: %1").arg(message));
  });
  proxyRunner_ = new JobRunner(this);
  proxyRunner_->setDisposable(true);
  connect(proxyRunner_, &JobRunner::finished, this, [this, redraw] {
    window_.statusMessage(tr("Built the DensePose proxy"));
    redraw();
  });
  connect(proxyRunner_, &JobRunner::failed, this, [this](const QString& m) {
    QMessageBox::warning(&window_, tr("Cannot build the proxy"), m);
  });
  QString whyNot;
  gpu_ = GpuPreview::create(whyNot);
  backend_ = tr("CPU (%1)").arg(whyNot);
}

FramePresenter::~FramePresenter() = default;

void FramePresenter::setLayer(const QString& layer) {
  const int index = layer_->findData(layer);
  if (index >= 0) layer_->setCurrentIndex(index);
}

QString FramePresenter::layer() const {
  return layer_->currentData().toString();
}

void FramePresenter::setOpacity(int percent) {
  opacity_->setValue(percent);
}

int FramePresenter::opacity() const {
  return opacity_->value();
}

void FramePresenter::setLiveMap(std::shared_ptr<const UvMap> map, int frame) {
  liveMap_ = std::move(map);
  liveFrame_ = frame;
}

void FramePresenter::resetShading() {
  shading_.reset();
  plateGrain_.reset();
  ++shadingGeneration_;  // a shading estimate under way is of what was
  gpuFrame_ = -1;
  placement_->forget();  // the handles' anchor follows the same masks and fit
}

void FramePresenter::resetTexture() {
  texture_.reset();
  gpuTextureStale_ = true;
  textureLoader_->forget();
}

bool FramePresenter::textureLoading() const {
  return textureLoader_->loading();
}

bool FramePresenter::textureReady() {
  const TexturePlacement p = window_.texturePanel()->placement();
  if (texture_ && sameImage(texture_->placement(), p)) return true;
  texture_.reset();
  if (textureLoader_->loading() && sameImage(textureLoader_->placement(), p))
    return false;  // under way
  const fs::path result = window_.document()->resultFolder().toStdString();
  // The first frame is drawn on the worker too, with its own shading estimate: the window takes
  // both (unless the masks or fit changed meanwhile) instead of making them on the event loop.
  const Clip& clip = *window_.clip();
  warmStart_ = std::make_shared<WarmStart>();
  warmStart_->generation = shadingGeneration_;
  warmStart_->frame = window_.timeline()->frame();
  warmStart_->settings = window_.currentProject().render;
  // For the GPU preview, the frame's layers and the texture's packed levels instead.
  const int atlasSide = gpu_ ? gpu_->atlasSide() : 0;
  auto warmUp = [folder = clip.folder(), assets = clip.assetFolder(), colors = window_.colors(),
                 result, atlasSide, start = warmStart_](const FabricTexture& texture) {
    const Clip c = Clip::open(folder, assets);
    auto shading = clipShading(c, *colors, result / "uv", start->settings, nullptr);
    start->plateGrain = clipGrain(c);
    const auto grain = start->settings.grain ? start->plateGrain : std::array<double, 3>{};
    const ClipFrame in(c, *colors, result / "uv", start->frame, true, shading->needsNormals(),
                       start->settings.shutterAngle > 0);
    if (atlasSide > 0) {
      start->atlas = std::make_shared<TextureAtlas>(GpuPreview::packAtlas(texture, atlasSide));
      start->layers = std::make_shared<RetextureLayers>(
          retextureLayers(c, in, *shading, start->settings, grain));
    } else {
      start->rendered = renderFrame(c, *colors, in, *shading, texture, start->settings, grain);
      start->stored = in.stored;
    }
    start->shading = std::move(shading);
  };
  textureLoader_->request(p, window_.colors(), result / "cache", warmUp);
  if (!textureLoader_->failure().isEmpty())
    window_.statusMessage(tr("Cannot use the texture: %1").arg(textureLoader_->failure()));
  return false;
}

void FramePresenter::textureLoaded(std::shared_ptr<FabricTexture> texture) {
  const TexturePlacement p = window_.texturePanel()->placement();
  if (!sameImage(texture->placement(), p))
    return;  // another image was chosen meanwhile: its own load follows
  try {
    texture->place(p);  // the placement may have moved while the image loaded
  } catch (const Error& e) {
    window_.statusMessage(QString::fromStdString(e.what()));
    return;
  }
  texture_ = std::move(texture);
  gpuTextureStale_ = true;
  if (!warmStart_ || !warmStart_->shading || warmStart_->generation != shadingGeneration_)
    warmStart_.reset();
  else if (!shading_) {
    shading_ = std::move(warmStart_->shading);
    shadingSettings_ = warmStart_->settings;
    plateGrain_ = warmStart_->plateGrain;
  }
  window_.statusMessage(tr("Texture %1: %2×%3")
                            .arg(QFileInfo(QString::fromStdString(p.file)).fileName())
                            .arg(texture_->width())
                            .arg(texture_->height()));
  if (!gpu_) {
    window_.showCurrentFrame();
    return;
  }
  // The upload and the first draw in turns of their own: together they held a 12000 px
  // texture's window 130 ms on llvmpipe.
  try {
    uploadTexture();
  } catch (const Error&) {
    // The redraw meets it again and falls back to the CPU, saying why.
  }
  QTimer::singleShot(0, this, [this] { window_.showCurrentFrame(); });
}

bool FramePresenter::warmStartFits(int index, const RenderSettings& settings) const {
  return warmStart_ && warmStart_->frame == index && warmStart_->settings == settings &&
         warmStart_->generation == shadingGeneration_;
}

void FramePresenter::uploadTexture() {
  if (!gpuTextureStale_) return;
  const int shown = gpu_->setTexture(*texture_, warmStart_ ? warmStart_->atlas : nullptr);
  gpuTextureStale_ = false;
  if (shown < std::max(texture_->width(), texture_->height()))
    window_.statusMessage(
        tr("The texture is %1×%2: the preview shows it at %3 px (the export uses the whole image)")
            .arg(texture_->width())
            .arg(texture_->height())
            .arg(shown));
}

void FramePresenter::placeTexture() {
  const TexturePlacement p = window_.texturePanel()->placement();
  if (texture_ && sameImage(texture_->placement(), p)) {
    try {
      texture_->place(p);
      gpuTextureStale_ = true;  // its uniforms only: GpuPreview keeps the uploaded levels
    } catch (const Error& e) {
      window_.statusMessage(QString::fromStdString(e.what()));
    }
  } else {
    resetTexture();
  }
}

void FramePresenter::discardProxy() {
  std::error_code ignored;  // the proxy follows the masks and DensePose: built when next shown
  fs::remove_all(window_.document()->proxyFolder().toStdString(), ignored);
}

void FramePresenter::updateGpuDisplay() {
  if (gpu_) {
    try {
      const ColorConfig& colors = *window_.colors();
      const Preferences& p = window_.preferences();
      gpu_->setDisplay(colors.displayShader(colors.linearSpace(), p.display.toStdString(),
                                            p.view.toStdString(), "OCIODisplay"));
      backend_ = tr("GPU: %1").arg(gpu_->renderer());
    } catch (const Error& e) {
      gpu_.reset();
      backend_ =
          tr("CPU (the GPU preview cannot be used: %1)").arg(QString::fromStdString(e.what()));
    }
  }
  emit backendChanged(backend_);
}

void FramePresenter::buildProxy() {
  if (proxyRunner_->running()) return;
  const Clip& c = *window_.clip();
  const std::string clip = c.folder().string(), assets = c.assetFolder().string();
  const std::string out = window_.document()->proxyFolder().toStdString();
  window_.statusMessage(tr("Building the DensePose proxy of the clip…"));
  proxyRunner_->start([clip, assets, out](const ProgressSink& progress) {
    const Clip opened = Clip::open(clip, assets);
    reportProgress(progress, 0.0, "building the DensePose proxy");
    writeUvMaps(fs::path(out) / "uv", opened, densePoseProxy(opened));
  });
}

void FramePresenter::show(int index) {
  const Clip* clip = window_.clip();
  if (!clip || index < 0 || index >= clip->frameCount()) return;
  std::string layer = layer_->currentData().toString().toStdString();
  gridAction_->setVisible(layer == "uv-grid" || layer == "proxy-grid");
  splitAction_->setVisible(layer == "split");
  window_.viewer()->setDividerDrag(layer == "split");
  // A layer this frame lacks falls back to the bare frame, and the status bar says so.
  if ((layer == "mask" && !clip->has(ClipLayer::Mask, index)) ||
      (layer == "holdout" && !clip->has(ClipLayer::Holdout, index)) ||
      ((layer == "normals" || layer == "facing-away") && !clip->has(ClipLayer::Normals, index))) {
    window_.statusMessage(tr("Frame %1 has no %2").arg(index).arg(layer_->currentText()));
    layer = "none";
  }
  const fs::path result = window_.document()->resultFolder().toStdString(),
                 uvFolder = result / "uv";
  const std::string frameFile = frameFileName(clip->frameNumber(index), ".exr");
  // While a fit runs, the current map of this frame (drawn every few seconds).
  const bool live = layer == "uv-grid" && liveMap_ && liveFrame_ == index &&
                    window_.fitPanel()->controller()->running();
  const bool fitted = live || fs::exists(uvFolder / frameFile);
  if ((layer == "uv-grid" || layer == "uv-colours" || layer == "fit-quality" ||
       layer == "fold-lines" || layer == "retextured" || layer == "split") &&
      !fitted) {
    window_.statusMessage(tr("No fitted UV map yet: run a fit in the Fit panel"));
    layer = "none";
  }
  if ((layer == "retextured" || layer == "split") &&
      window_.texturePanel()->placement().file.empty()) {
    window_.statusMessage(
        tr("No texture yet: pick one on the shelf or drop an image on the viewer"));
    layer = "none";
  }
  // A texture still being read shows the bare frame; the status bar follows its progress.
  if ((layer == "retextured" || layer == "split") && !textureReady()) layer = "none";
  const fs::path proxyUv = fs::path(window_.document()->proxyFolder().toStdString()) / "uv";
  if (layer == "proxy-grid" && !fs::exists(proxyUv / frameFile)) {
    if (clip->layerCount(ClipLayer::DensePose) < clip->frameCount())
      window_.statusMessage(
          tr("The proxy needs DensePose for every frame: import it with File ▸ Import"));
    else
      buildProxy();
    layer = "none";
  }
  const ColorConfig& colors = *window_.colors();
  const Preferences& prefs = window_.preferences();
  try {
    if (layer == "retextured") {
      window_.viewer()->setImage(retexturedImage(index, opacity_->value() / 100.0f));
      placement_->update(index, layer);
      return;
    }
    const UvMap map = live ? *liveMap_
                      : layer == "uv-grid" || layer == "uv-colours"
                          ? readUvMap(uvFolder, *clip, index)
                      : layer == "proxy-grid" ? readUvMap(proxyUv, *clip, index)
                                              : UvMap();
    const Image quality = layer == "fit-quality" || layer == "fold-lines"
                              ? readImage(result / "quality" / frameFile)
                              : Image();
    const OverlayMaps maps{map.pixels.empty() ? nullptr : &map,
                           quality.pixels.empty() ? nullptr : &quality,
                           float(gridSpacing_->value())};
    const std::string drawn = layer == "proxy-grid" ? "uv-grid" : layer == "split" ? "none" : layer;
    Image frame = overlayFrame(*clip, colors, index, parseEnum<OverlayLayer>(drawn),
                               opacity_->value() / 100.0f, maps);
    colors.toDisplay(frame, clip->settings().colorSpace, prefs.display.toStdString(),
                     prefs.view.toStdString());
    QImage shown = toQImage(frame);
    if (layer == "split") {
      // Before on the left of the line, after on its right.
      const QImage after = retexturedImage(index, 1.0f);
      const int at = shown.width() * split_->value() / 100;
      for (int y = 0; y < shown.height(); ++y)
        for (int x = at; x < shown.width(); ++x) shown.setPixel(x, y, after.pixel(x, y));
      for (int y = 0; y < shown.height(); ++y)
        shown.setPixel(std::min(at, shown.width() - 1), y, qRgb(255, 255, 255));
    }
    window_.viewer()->setImage(shown);
    placement_->update(index, layer);
    if (live)
      window_.statusMessage(tr("Live UV grid of the fit as it trains (frame %1)").arg(index));
  } catch (const Error& e) {
    window_.timeline()->stop();
    window_.statusMessage(QString::fromStdString(e.what()));
  }
}

QImage FramePresenter::retexturedImage(int index, float opacity) {
  const Clip& clip = *window_.clip();
  const ColorConfig& colors = *window_.colors();
  const fs::path result = window_.document()->resultFolder().toStdString();
  // The project's render settings (shading, feather) with the Texture panel's placement.
  const RenderSettings settings = window_.currentProject().render;
  if (shading_ && !sameShading(shadingSettings_, settings)) shading_.reset();
  if (!shading_) {
    shading_ = clipShading(clip, colors, result / "uv", settings, nullptr);
    shadingSettings_ = settings;
    gpuFrame_ = -1;
  }
  if (!plateGrain_) plateGrain_ = clipGrain(clip);
  const auto grain = settings.grain ? *plateGrain_ : std::array<double, 3>{};
  const bool motion = settings.shutterAngle > 0;
  if (gpu_) {
    try {
      uploadTexture();
      if (gpuFrame_ != index || !sameLayers(gpuSettings_, settings)) {
        if (warmStartFits(index, settings) && warmStart_->layers) {
          gpu_->setFrame(*warmStart_->layers);
        } else {
          const ClipFrame in(clip, colors, result / "uv", index, true, shading_->needsNormals(),
                             motion);
          gpu_->setFrame(retextureLayers(clip, in, *shading_, settings, grain));
        }
        gpuFrame_ = index;
        gpuSettings_ = settings;
      }
      warmStart_.reset();  // its shading was taken; the GPU draws the frame itself
      return gpu_->render(settings.featherPixels, opacity);
    } catch (const Error& e) {
      gpu_.reset();
      backend_ = tr("CPU (the GPU preview failed: %1)").arg(QString::fromStdString(e.what()));
      updateGpuDisplay();
      window_.statusMessage(backend_);
    }
  }
  Image out, stored;
  if (warmStartFits(index, settings)) {
    out = std::move(warmStart_->rendered);  // drawn by the texture's loader, once
    stored = std::move(warmStart_->stored);
  } else {
    previewFrame_ = ClipFrame(clip, colors, result / "uv", index, true, shading_->needsNormals(),
                              motion, std::move(previewFrame_));
    const ClipFrame& in = previewFrame_;
    out = renderFrame(clip, colors, in, *shading_, *texture_, settings, grain, renderBuffers_);
    if (opacity < 1) stored = in.stored;  // only the blend below reads it
  }
  warmStart_.reset();
  // The opacity blends the result over the frame (in the clip's encoding, as the viewer shows it);
  // at full opacity, the re-texture's default, the result is shown as it is.
  if (opacity < 1)
    parallelRows(out.height, [&](int first, int last) {
      for (size_t p = size_t(first) * out.width * out.channels;
           p < size_t(last) * out.width * out.channels; ++p)
        out.pixels[p] = opacity * out.pixels[p] + (1 - opacity) * stored.pixels[p];
    });
  const Preferences& prefs = window_.preferences();
  colors.toDisplay(out, clip.settings().colorSpace, prefs.display.toStdString(),
                   prefs.view.toStdString());
  QImage shown = toQImage(out);
  renderBuffers_.output = std::move(out);
  return shown;
}

}  // namespace weft::ui
