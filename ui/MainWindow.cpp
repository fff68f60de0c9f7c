#include "MainWindow.h"

#include <QAction>
#include <QCloseEvent>
#include <QComboBox>
#include <QCoreApplication>
#include <QDir>
#include <QDockWidget>
#include <QFileInfo>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QScrollArea>
#include <QScrollBar>
#include <QStatusBar>
#include <QVBoxLayout>

#include "ClipJobs.h"
#include "ClipPanel.h"
#include "ClipViewer.h"
#include "FitController.h"
#include "FitPanel.h"
#include "FramePresenter.h"
#include "ImportDialog.h"
#include "MainMenus.h"
#include "MaskEditor.h"
#include "MaskTools.h"
#include "ProjectDocument.h"
#include "TexturePanel.h"
#include "Timeline.h"
#include "clip/ClipReport.h"
#include "color/ColorConfig.h"
#include "common/Error.h"
#include "io/ImageIO.h"

namespace weft::ui {

namespace {
// The config the preferences name; a preferred config that no longer loads gives way to the
// default.
std::shared_ptr<const ColorConfig> loadColors(const Preferences& p, QString& problem) {
  try {
    return ColorConfig::load(p.ocioConfig.toStdString());
  } catch (const Error& e) {
    problem = QString::fromStdString(e.what());
    return ColorConfig::load();
  }
}
}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent), preferences_(Preferences::load()) {
  QString colorProblem;
  colors_ = loadColors(preferences_, colorProblem);
  setWindowTitle(tr("Weft"));
  resize(1280, 800);
  document_ = new ProjectDocument(this);
  viewer_ = new ClipViewer(this);
  timeline_ = new Timeline(this);
  auto* central = new QWidget(this);
  auto* layout = new QVBoxLayout(central);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->setSpacing(0);
  layout->addWidget(viewer_, 1);
  layout->addWidget(timeline_);
  setCentralWidget(central);

  session_ = new ProjectSession(*this);
  jobs_ = new ClipJobs(*this);
  presenter_ = new FramePresenter(*this);
  maskEditor_ = new MaskEditor(this);
  maskTools_ = new MaskTools(*this, maskEditor_);
  connect(maskEditor_, &MaskEditor::maskChanged, this, [this](int frame) {
    // A frame that had no file of the painted layer has one now: the clip must list it.
    if (clip() && !clip()->has(maskEditor_->layer(), frame)) {
      document_->reopenClip();
      maskEditor_->rebind(document_->clip());
    }
    presenter_->resetShading();
    presenter_->discardProxy();
    if (frame == timeline_->frame()) presenter_->show(frame);
  });
  buildDocks();
  addMainMenus(*this);
  session_->setAutosaveInterval(preferences_.autosaveMinutes);
  connect(timeline_, &Timeline::frameChanged, presenter_, &FramePresenter::show);
  connect(timeline_, &Timeline::frameChanged, maskEditor_, &MaskEditor::setFrame);
  connect(viewer_, &ClipViewer::pathDropped, this, &MainWindow::openDropped);
  backendLabel_ = new QLabel(this);
  statusBar()->addPermanentWidget(backendLabel_);
  connect(presenter_, &FramePresenter::backendChanged, this, [this](const QString& backend) {
    backendLabel_->setText(backend.startsWith("GPU") ? tr("Preview: GPU") : tr("Preview: CPU"));
    backendLabel_->setToolTip(tr("What draws the re-textured layer: %1").arg(backend));
  });
  presenter_->updateGpuDisplay();
  statusMessage(
      colorProblem.isEmpty()
          ? tr("Colour: OCIO config %1").arg(QString::fromStdString(colors_->source()))
          : tr("The preferred OCIO config cannot be used (%1); using %2 (Edit ▸ Preferences)")
                .arg(colorProblem, QString::fromStdString(colors_->source())));
}

MainWindow::~MainWindow() = default;

void MainWindow::closeEvent(QCloseEvent* event) {
  if (!session_->mayLeave(tr("close Weft"))) {
    event->ignore();
    return;
  }
  event->accept();
}

void MainWindow::buildDocks() {
  clipPanel_ = new ClipPanel(this);
  auto dock = [this](const QString& title, const char* name, QWidget* widget) {
    auto* d = new QDockWidget(title, this);
    d->setObjectName(name);
    // Each panel scrolls within its dock: stacked at their full heights the panels took the
    // window to 1292 px, past a laptop's screen and the viewer's bottom off it.
    auto* scroll = new QScrollArea(d);
    scroll->setWidget(widget);
    scroll->setWidgetResizable(true);
    scroll->setFrameShape(QFrame::NoFrame);
    // Up and down only: the dock keeps the panel's width (and room for the scroll bar).
    scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    scroll->setMinimumWidth(widget->minimumSizeHint().width() +
                            scroll->verticalScrollBar()->sizeHint().width());
    d->setWidget(scroll);
    addDockWidget(Qt::RightDockWidgetArea, d);
  };
  dock(tr("Clip"), "clipDock", clipPanel_);
  connect(clipPanel_, &ClipPanel::actionRequested, this, [this](const QString& action) {
    if (action == "box") setMaskTool("box");
    if (action == "estimate") openEstimateDialog();
    if (action == "flat-normals") jobs_->writeFlatNormals();
    if (action == "fit") fitPanel_->startButton()->click();
    if (action.startsWith("import-"))
      if (ImportDialog* d = openImportDialog())
        d->layer()->setCurrentIndex(d->layer()->findData(action.mid(7)));
  });

  fitPanel_ = new FitPanel(this);
  fitPanel_->setMinimumWidth(340);
  dock(tr("Fit"), "fitDock", fitPanel_);
  FitController* fit = fitPanel_->controller();
  connect(fitPanel_, &FitPanel::statusMessage, this, &MainWindow::statusMessage);
  connect(fitPanel_, &FitPanel::fitStarted, this, [this, fit] {
    presenter_->setLiveMap(nullptr, -1);
    fit->setLiveMapFrame(timeline_->frame());
    setLayer("uv-grid");  // the live grid of the map as it trains
  });
  connect(fit, &FitController::liveMapReady, this,
          [this, fit](int frame, std::shared_ptr<const UvMap> map) {
            if (!fit->running()) return;  // arrived after the end: the result is on disk
            presenter_->setLiveMap(map, frame);
            if (frame == timeline_->frame() && layer() == "uv-grid") presenter_->show(frame);
          });
  connect(timeline_, &Timeline::frameChanged, fit, &FitController::setLiveMapFrame);
  connect(fitPanel_, &FitPanel::resultReady, this, [this] {
    presenter_->setLiveMap(nullptr, -1);
    updateClipState(false);
    autosave();  // after each finished job
    presenter_->resetShading();
    setLayer("uv-grid");
    showCurrentFrame();
  });

  texturePanel_ = new TexturePanel(this);
  // The installed shelf (PREFIX/share/weft/textures beside PREFIX/bin), else the source tree's.
  const QString installedShelf = QCoreApplication::applicationDirPath() + "/../share/weft/textures";
  texturePanel_->setShelf(QDir(installedShelf).exists() ? installedShelf
                                                        : QString(WEFT_TEXTURE_SHELF));
  dock(tr("Texture"), "textureDock", texturePanel_);
  connect(texturePanel_, &TexturePanel::clipScaleChanged, jobs_, &ClipJobs::setClipScale);
  texturePanel_->setColorConversion([this](const QColor& c) {
    Image pixel = Image::make(1, 1, 3);
    pixel.pixels = {float(c.redF()), float(c.greenF()), float(c.blueF())};
    colors_->convert(pixel, color_role::kImages, colors_->linearSpace());
    return std::array<double, 3>{pixel.pixels[0], pixel.pixels[1], pixel.pixels[2]};
  });
  connect(texturePanel_, &TexturePanel::plateMatchChanged, this, [this] {
    if (layer() == "retextured") showCurrentFrame();  // the shading follows (sameShading)
  });
  connect(texturePanel_, &TexturePanel::placementChanged, this, [this] {
    updateClipState(false);
    presenter_->placeTexture();  // the same image placed anew is only moved
    // One redraw: choosing the layer draws it (at its own opacity, full for the result).
    if (layer() == "retextured")
      showCurrentFrame();
    else
      setLayer("retextured");
  });
}

void MainWindow::updateClipState(bool inspect) {
  clipPanel_->showClip(clip(), *colors_, fitPanel_->fitted(),
                       !texturePanel_->placement().file.empty(), inspect);
  const FitReadiness ready = clip() ? fitReadiness(*clip()) : FitReadiness{};
  QStringList missing;
  if (ready.masks < ready.frames) missing << tr("the garment mask");
  if (ready.normals < ready.frames) missing << tr("normals");
  fitPanel_->setBlocker(missing.isEmpty() ? QString()
                                          : tr("%1 on every frame (the Clip panel shows how to "
                                               "make them)")
                                                .arg(missing.join(tr(" and "))));
}

const Clip* MainWindow::clip() const {
  return document_->clip();
}

void MainWindow::statusMessage(const QString& message) {
  statusBar()->showMessage(message);
}

void MainWindow::showCurrentFrame() {
  presenter_->show(timeline_->frame());
}

QString MainWindow::openClip(const QString& folder, const QString& assets) {
  try {
    document_->openClip(Clip::open(folder.toStdString(), assets.toStdString()));
    // A new project around the clip: nothing of the one before carries over.
    texturePanel_->setPlacement(TexturePlacement{});
    texturePanel_->setPlateMatch(RenderSettings{});
    presenter_->resetTexture();
    showOpenedClip(folder);
    document_->markClean(currentProject());
    return {};
  } catch (const Error& e) {
    return QString::fromStdString(e.what());
  }
}

QString MainWindow::openProjectClip(const Project& project, const QString& file) {
  try {
    Clip opened = Clip::open(project.clip, project.assets);
    document_->openProject(project, std::move(opened), file);
  } catch (const Error& e) {
    return QString::fromStdString(e.what());
  }
  fitPanel_->setSettings(project.fit);
  texturePanel_->setPlacement(project.render.texture);
  texturePanel_->setPlateMatch(project.render);
  presenter_->resetTexture();
  showOpenedClip(QString::fromStdString(project.clip));
  document_->markClean(currentProject());
  return {};
}

void MainWindow::showOpenedClip(const QString& folder) {
  const Clip& c = *clip();
  timeline_->setClip(c.frameCount(), c.frameNumber(0), c.settings().fps);
  setWindowTitle(tr("Weft — %1").arg(QFileInfo(folder).fileName()));
  session_->rememberRecent(folder);
  fitPanel_->setClip(folder, QString::fromStdString(c.assetFolder().string()), fitResultFolder());
  updateClipState();
  maskEditor_->setClip(&c);
  maskEditor_->setFrame(0);
  texturePanel_->setClipScale(c.settings().cmPerPixel, weft::personHeightPixels(c));
  presenter_->resetShading();
  presenter_->show(0);
  viewer_->fitToWindow();
  statusMessage(tr("Opened %1: %2 frames, %3×%4")
                    .arg(folder)
                    .arg(c.frameCount())
                    .arg(c.width())
                    .arg(c.height()));
}

void MainWindow::openClipOrExplain(const QString& folder, bool asked) {
  if (!asked && !session_->mayLeave(tr("open %1").arg(QFileInfo(folder).fileName()))) return;
  const QString error = openClip(folder);
  if (!error.isEmpty()) {
    QMessageBox::warning(
        this, tr("Cannot open the clip"),
        tr("%1\n\nA clip is a folder with frames/ (or a video named in clip.json), "
           "masks/ and normals/; see docs/clip-format.md.")
            .arg(error));
  }
}

void MainWindow::reopenClip() {
  const int frame = timeline_->frame();
  document_->reopenClip();
  maskEditor_->rebind(clip());
  maskEditor_->setFrame(frame);
  presenter_->resetShading();
  updateClipState();
  presenter_->show(frame);
}

void MainWindow::clipFoldersMoved() {
  const int frame = timeline_->frame();
  maskEditor_->rebind(clip());
  maskEditor_->setFrame(frame);
  fitPanel_->setClip(QString::fromStdString(clip()->folder().string()),
                     QString::fromStdString(clip()->assetFolder().string()), fitResultFolder());
  presenter_->resetShading();
  presenter_->resetTexture();
}

Project MainWindow::currentProject() const {
  Project p = document_->project();
  if (!clip()) return p;
  p.fit = fitPanel_->settings();
  p.render.texture = texturePanel_->placement();
  texturePanel_->plateMatchInto(p.render);
  return p;
}

QString MainWindow::projectPath() const {
  return document_->file();
}

ImportDialog* MainWindow::openImportDialog() {
  return jobs_->openImportDialog();
}

ExportDialog* MainWindow::openExportDialog() {
  return jobs_->openExportDialog();
}

JobRunner* MainWindow::propagateMasks(bool confirmed) {
  return jobs_->propagateMasks(confirmed);
}

EstimateDialog* MainWindow::openEstimateDialog() {
  return jobs_->openEstimateDialog();
}

void MainWindow::setMaskTool(const QString& tool) {
  maskTools_->setTool(tool);
}

void MainWindow::setLayer(const QString& layer) {
  presenter_->setLayer(layer);
}

QString MainWindow::layer() const {
  return presenter_->layer();
}

QString MainWindow::previewBackend() const {
  return presenter_->backend();
}

QString MainWindow::fitResultFolder() const {
  return document_->resultFolder();
}

QString MainWindow::proxyFolder() const {
  return document_->proxyFolder();
}

QString MainWindow::applyPreferences(const Preferences& preferences) {
  std::shared_ptr<const ColorConfig> colors;
  try {
    colors = ColorConfig::load(preferences.ocioConfig.toStdString());
  } catch (const Error& e) {
    return QString::fromStdString(e.what());
  }
  preferences_ = preferences;
  preferences_.save();
  colors_ = colors;
  presenter_->updateGpuDisplay();
  session_->setAutosaveInterval(preferences_.autosaveMinutes);
  presenter_->resetShading();
  presenter_->resetTexture();
  showCurrentFrame();
  statusMessage(tr("Colour: OCIO config %1, display %2, view %3")
                    .arg(QString::fromStdString(colors_->source()),
                         preferences_.display.isEmpty() ? tr("default") : preferences_.display,
                         preferences_.view.isEmpty() ? tr("default") : preferences_.view));
  return {};
}

void MainWindow::openDropped(const QString& path) {
  QFileInfo info(path);
  const QString next = tr("open %1").arg(info.fileName());
  if (info.suffix() == "weft") {  // a project, double-clicked (weft %f) or dropped
    if (!session_->mayLeave(next)) return;
    const QString error = openProject(info.absoluteFilePath());
    if (!error.isEmpty()) QMessageBox::warning(this, tr("Cannot open the project"), error);
    return;
  }
  // An image from outside a clip's frames/ is a texture for the open clip.
  if (clip() && info.isFile() && info.dir().dirName() != "frames" &&
      isImageFile(path.toStdString())) {
    texturePanel_->applyTexture(info.absoluteFilePath());
    statusMessage(tr("Texture: %1").arg(info.fileName()));
    return;
  }
  // A file dropped from inside a clip (clip.json, a frame) opens the clip it belongs to.
  QString folder = info.isDir() ? info.absoluteFilePath() : info.absolutePath();
  if (!info.isDir() && info.dir().dirName() == "frames") folder = QFileInfo(folder).absolutePath();
  const bool inClip =
      QFileInfo::exists(folder + "/clip.json") || QFileInfo::exists(folder + "/frames");
  if (!inClip && (info.isFile() || info.isDir())) {
    if (!session_->mayLeave(next)) return;
    jobs_->openFootage(info.absoluteFilePath());
    return;
  }
  openClipOrExplain(folder);
}

}  // namespace weft::ui
