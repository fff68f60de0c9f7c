#include "MainWindow.h"

#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QCoreApplication>
#include <QDir>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QSettings>
#include <QSlider>
#include <QSpinBox>
#include <QStatusBar>
#include <QTimer>
#include <QToolBar>
#include <QUndoStack>
#include <QVBoxLayout>

#include "ClipViewer.h"
#include "ExportDialog.h"
#include "FitController.h"
#include "FitPanel.h"
#include "GpuPreview.h"
#include "ImageConversion.h"
#include "ImportDialog.h"
#include "JobRunner.h"
#include "MaskEditor.h"
#include "TexturePanel.h"
#include "Timeline.h"
#include "clip/ClipReport.h"
#include "clip/PreviewJob.h"
#include "color/ColorConfig.h"
#include "common/Error.h"
#include "eval/UvMap.h"
#include "ingest/Import.h"
#include "ingest/MaskJob.h"
#include "ingest/NormalModel.h"
#include "io/ImageIO.h"
#include "prepare/DensePoseProxy.h"
#include "retexture/FabricTexture.h"
#include "retexture/RenderJob.h"
#include "retexture/Shading.h"

namespace weft::ui {

namespace {
constexpr int kMaxRecent = 8;
const char* kRecentKey = "recentClips";
}  // namespace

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

  viewer_ = new ClipViewer(this);
  timeline_ = new Timeline(this);
  auto* central = new QWidget(this);
  auto* layout = new QVBoxLayout(central);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->setSpacing(0);
  layout->addWidget(viewer_, 1);
  layout->addWidget(timeline_);
  setCentralWidget(central);

  auto* layers = addToolBar(tr("View"));
  layers->setObjectName("viewToolBar");
  layers->addWidget(new QLabel(tr(" Layer: "), this));
  layer_ = new QComboBox(this);
  layer_->addItem(tr("Frame only"), "none");
  layer_->addItem(tr("Garment mask"), "mask");
  layer_->addItem(tr("Normals"), "normals");
  layer_->addItem(tr("Proxy UV grid (DensePose)"), "proxy-grid");
  layer_->addItem(tr("UV grid (fitted map)"), "uv-grid");
  layer_->addItem(tr("UV as colours (fitted map)"), "uv-colours");
  layer_->addItem(tr("Fit quality (distortion: green none, red large)"), "fit-quality");
  layer_->addItem(tr("Re-textured"), "retextured");
  layer_->addItem(tr("Before / after split"), "split");
  layer_->setToolTip(tr("What to blend over the frame"));
  layers->addWidget(layer_);
  layers->addWidget(new QLabel(tr("  Opacity: "), this));
  opacity_ = new QSlider(Qt::Horizontal, this);
  opacity_->setRange(0, 100);
  opacity_->setValue(50);
  opacity_->setMaximumWidth(140);
  opacity_->setToolTip(tr("Opacity of the layer over the frame"));
  layers->addWidget(opacity_);
  place_ = layers->addAction(tr("Place"));
  place_->setCheckable(true);
  place_->setShortcut(Qt::Key_P);
  place_->setToolTip(
      tr("Handles on the garment: drag inside the ring to move the texture, the ring to turn it, "
         "the square to scale it (P)"));
  connect(place_, &QAction::toggled, this, [this](bool on) {
    if (on) {
      setMaskTool("none");
      if (layer() != "retextured" && layer() != "split") setLayer("retextured");
    }
    showFrame(timeline_->frame());
  });
  connect(viewer_, &ClipViewer::placementDragged, this, &MainWindow::dragPlacement);
  gridSpacing_ = new QSpinBox(this);
  gridSpacing_->setRange(3, 200);
  gridSpacing_->setValue(10);
  gridSpacing_->setPrefix(tr("  Grid every "));
  gridSpacing_->setSuffix(tr(" px"));
  gridSpacing_->setToolTip(tr("Spacing of the UV grid's lines, in pixels of the cloth"));
  gridAction_ = layers->addWidget(gridSpacing_);
  auto* splitBox = new QWidget(this);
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
  splitAction_ = layers->addWidget(splitBox);
  connect(gridSpacing_, &QSpinBox::valueChanged, this, [this] { showFrame(timeline_->frame()); });
  connect(split_, &QSlider::valueChanged, this, [this] { showFrame(timeline_->frame()); });
  proxyRunner_ = new JobRunner(this);
  connect(proxyRunner_, &JobRunner::finished, this, [this] {
    statusBar()->showMessage(tr("Built the DensePose proxy"));
    showFrame(timeline_->frame());
  });
  connect(proxyRunner_, &JobRunner::failed, this, [this](const QString& m) {
    QMessageBox::warning(this, tr("Cannot build the proxy"), m);
  });

  maskEditor_ = new MaskEditor(this);
  auto* paint = addToolBar(tr("Mask"));
  paint->setObjectName("maskToolBar");
  paint->addWidget(new QLabel(tr(" Mask: "), this));
  brush_ = paint->addAction(tr("Brush"));
  brush_->setCheckable(true);
  brush_->setShortcut(Qt::Key_B);
  brush_->setToolTip(tr("Paint the garment mask (B)"));
  eraser_ = paint->addAction(tr("Eraser"));
  eraser_->setCheckable(true);
  eraser_->setShortcut(Qt::Key_E);
  eraser_->setToolTip(tr("Erase from the garment mask (E)"));
  box_ = paint->addAction(tr("Box"));
  box_->setCheckable(true);
  box_->setShortcut(Qt::Key_G);
  box_->setToolTip(tr("Drag a box around the garment: GrabCut finds it inside (G)"));
  connect(brush_, &QAction::triggered, this,
          [this](bool on) { setMaskTool(on ? "brush" : "none"); });
  connect(eraser_, &QAction::triggered, this,
          [this](bool on) { setMaskTool(on ? "eraser" : "none"); });
  connect(box_, &QAction::triggered, this, [this](bool on) { setMaskTool(on ? "box" : "none"); });
  QAction* refine = paint->addAction(tr("Refine"));
  refine->setToolTip(tr("GrabCut from the painted mask: rough strokes snap to the garment's edge"));
  connect(refine, &QAction::triggered, this, [this] {
    if (!maskEditor_->refineWithGrabCut())
      statusBar()->showMessage(tr("Paint a rough mask first: Refine snaps it to the edge"));
  });
  QAction* propagate = paint->addAction(tr("Propagate…"));
  propagate->setToolTip(
      tr("Carry the masks you edited to the other frames along the optical flow"));
  connect(propagate, &QAction::triggered, this, [this] { propagateMasks(false); });
  paint->addWidget(new QLabel(tr("  Size: "), this));
  brushSize_ = new QSpinBox(this);
  brushSize_->setRange(1, 500);
  brushSize_->setValue(12);
  brushSize_->setSuffix(tr(" px"));
  brushSize_->setToolTip(tr("Brush size ([ and ] change it)"));
  paint->addWidget(brushSize_);
  hardness_ = new QSpinBox(this);
  hardness_->setRange(0, 100);
  hardness_->setValue(80);
  hardness_->setPrefix(tr(" Hardness "));
  hardness_->setSuffix(tr(" %"));
  hardness_->setToolTip(tr("How much of the brush is solid; the rest fades out"));
  paint->addWidget(hardness_);
  connect(hardness_, &QSpinBox::valueChanged, this,
          [this](int percent) { maskEditor_->setHardness(percent / 100.0); });
  connect(brushSize_, &QSpinBox::valueChanged, this, [this](int px) { maskEditor_->setSize(px); });
  auto* smaller = new QAction(this);
  smaller->setShortcut(Qt::Key_BracketLeft);
  connect(smaller, &QAction::triggered, this,
          [this] { brushSize_->setValue(std::max(1, brushSize_->value() * 4 / 5)); });
  auto* larger = new QAction(this);
  larger->setShortcut(Qt::Key_BracketRight);
  connect(larger, &QAction::triggered, this,
          [this] { brushSize_->setValue(brushSize_->value() * 5 / 4 + 1); });
  addAction(smaller);
  addAction(larger);
  connect(viewer_, &ClipViewer::strokeBegan, maskEditor_, &MaskEditor::beginStroke);
  connect(viewer_, &ClipViewer::strokeMoved, this, [this](QPointF p) {
    maskEditor_->continueStroke(p);
    if (maskEditor_->tool() == MaskEditor::Tool::Box)
      viewer_->setOverlayRect(maskEditor_->box());
    else
      showFrame(timeline_->frame());
  });
  connect(viewer_, &ClipViewer::strokeEnded, this, [this] {
    const bool grabCut = maskEditor_->tool() == MaskEditor::Tool::Box;
    if (grabCut) statusBar()->showMessage(tr("GrabCut is finding the garment in the box…"));
    maskEditor_->endStroke();
    viewer_->setOverlayRect({});
    if (grabCut) statusBar()->showMessage(tr("GrabCut filled the box; Ctrl+Z undoes it"));
  });
  connect(maskEditor_, &MaskEditor::maskChanged, this, [this](int frame) {
    // A frame that had no mask file has one now: the clip must list it.
    if (clip_ && !clip_->has(ClipLayer::Mask, frame)) {
      clip_ = Clip::open(clip_->folder(), clip_->assetFolder());
      maskEditor_->rebind(&*clip_);
    }
    resetPreviewShading();
    discardProxy();
    if (frame == timeline_->frame()) showFrame(frame);
  });

  report_ = new QPlainTextEdit(this);
  report_->setReadOnly(true);
  report_->setPlaceholderText(tr("Open a clip to see what it holds and what is missing."));
  auto* dock = new QDockWidget(tr("Clip"), this);
  dock->setObjectName("clipDock");
  dock->setWidget(report_);
  addDockWidget(Qt::RightDockWidgetArea, dock);

  fitPanel_ = new FitPanel(this);
  fitPanel_->setMinimumWidth(340);
  auto* fitDock = new QDockWidget(tr("Fit"), this);
  fitDock->setObjectName("fitDock");
  fitDock->setWidget(fitPanel_);
  addDockWidget(Qt::RightDockWidgetArea, fitDock);
  connect(fitPanel_, &FitPanel::statusMessage, this,
          [this](const QString& m) { statusBar()->showMessage(m); });
  connect(fitPanel_, &FitPanel::fitStarted, this, [this] {
    liveMap_.reset();
    fitPanel_->controller()->setPreviewFrame(timeline_->frame());
    setLayer("uv-grid");  // the live grid of the network as it trains
  });
  connect(fitPanel_->controller(), &FitController::previewed, this,
          [this](int frame, std::shared_ptr<const UvMap> map) {
            if (!fitPanel_->controller()->running())
              return;  // arrived after the end: the result is on disk
            liveMap_ = map;
            liveFrame_ = frame;
            if (frame == timeline_->frame() && layer() == "uv-grid") showFrame(frame);
          });
  connect(timeline_, &Timeline::frameChanged, fitPanel_->controller(),
          &FitController::setPreviewFrame);
  connect(fitPanel_, &FitPanel::resultReady, this, [this] {
    liveMap_.reset();
    autosave();  // after each finished job
    resetPreviewShading();
    setLayer("uv-grid");
    showFrame(timeline_->frame());
  });

  texturePanel_ = new TexturePanel(this);
  // The installed shelf (PREFIX/share/weft/textures beside PREFIX/bin), else the source tree's.
  const QString installedShelf = QCoreApplication::applicationDirPath() + "/../share/weft/textures";
  texturePanel_->setShelf(QDir(installedShelf).exists() ? installedShelf
                                                        : QString(WEFT_TEXTURE_SHELF));
  auto* textureDock = new QDockWidget(tr("Texture"), this);
  textureDock->setObjectName("textureDock");
  textureDock->setWidget(texturePanel_);
  addDockWidget(Qt::RightDockWidgetArea, textureDock);
  connect(texturePanel_, &TexturePanel::clipScaleChanged, this, [this](std::optional<double> cm) {
    if (!clip_) return;
    try {
      // The file's own settings (in memory an asset folder's normals change the convention).
      ClipSettings settings = clip_->hasSettingsFile()
                                  ? readClipSettings(clip_->folder() / "clip.json")
                                  : ClipSettings{};
      settings.cmPerPixel = cm;
      writeClipSettings(clip_->folder() / "clip.json", settings);
      reopenClip();
      statusBar()->showMessage(cm ? tr("Clip scale: %1 cm per pixel").arg(*cm)
                                  : tr("Clip scale: a 165 cm person fills the frame"));
    } catch (const Error& e) {
      QMessageBox::warning(this, tr("Cannot set the clip's scale"),
                           QString::fromStdString(e.what()));
    }
  });
  connect(texturePanel_, &TexturePanel::placementChanged, this, [this] {
    // The same image placed anew is only moved; another one is read and MIP-mapped.
    const TexturePlacement p = texturePanel_->placement();
    if (previewTexture_ && previewTexture_->placement().file == p.file &&
        previewTexture_->placement().colorSpace == p.colorSpace) {
      try {
        previewTexture_->place(p);
        gpuTextureStale_ =
            true;  // its uniforms only: GpuPreview keeps the uploaded levels of the same image
      } catch (const Error& e) {
        statusBar()->showMessage(QString::fromStdString(e.what()));
      }
    } else {
      resetPreviewTexture();
    }
    if (layer() != "retextured") opacity_->setValue(100);  // show the result itself at first
    setLayer("retextured");
    showFrame(timeline_->frame());
  });

  buildMenus();
  // Autosave at the interval of the preferences (minutes; 0 turns it off).
  autosaveTimer_ = new QTimer(this);
  connect(autosaveTimer_, &QTimer::timeout, this, &MainWindow::autosave);
  if (preferences_.autosaveMinutes > 0)
    autosaveTimer_->start(preferences_.autosaveMinutes * 60 * 1000);
  connect(timeline_, &Timeline::frameChanged, this, &MainWindow::showFrame);
  connect(timeline_, &Timeline::frameChanged, maskEditor_, &MaskEditor::setFrame);
  connect(viewer_, &ClipViewer::pathDropped, this, &MainWindow::openDropped);
  connect(layer_, &QComboBox::currentIndexChanged, this, [this] { showFrame(timeline_->frame()); });
  connect(opacity_, &QSlider::valueChanged, this, [this] { showFrame(timeline_->frame()); });
  backendLabel_ = new QLabel(this);
  statusBar()->addPermanentWidget(backendLabel_);
  QString whyNot;
  gpu_ = GpuPreview::create(whyNot);
  previewBackend_ = tr("CPU (%1)").arg(whyNot);
  updateGpuDisplay();
  statusBar()->showMessage(
      colorProblem.isEmpty()
          ? tr("Colour: OCIO config %1").arg(QString::fromStdString(colors_->source()))
          : tr("The preferred OCIO config cannot be used (%1); using %2 (Edit ▸ Preferences)")
                .arg(colorProblem, QString::fromStdString(colors_->source())));
}

void MainWindow::updateGpuDisplay() {
  if (gpu_) {
    try {
      gpu_->setDisplay(colors_->displayShader(colors_->linearSpace(),
                                              preferences_.display.toStdString(),
                                              preferences_.view.toStdString(), "OCIODisplay"));
      previewBackend_ = tr("GPU: %1").arg(gpu_->renderer());
    } catch (const Error& e) {
      gpu_.reset();
      previewBackend_ =
          tr("CPU (the GPU preview cannot be used: %1)").arg(QString::fromStdString(e.what()));
    }
  }
  backendLabel_->setText(previewBackend_.startsWith("GPU") ? tr("Preview: GPU")
                                                           : tr("Preview: CPU"));
  backendLabel_->setToolTip(tr("What draws the re-textured layer: %1").arg(previewBackend_));
}

void MainWindow::reopenClip() {
  const int frame = timeline_->frame();
  clip_ = Clip::open(clip_->folder(), clip_->assetFolder());
  maskEditor_->rebind(&*clip_);
  maskEditor_->setFrame(frame);
  resetPreviewShading();
  report_->setPlainText(QString::fromStdString(inspectClip(*clip_, *colors_).text()));
  showFrame(frame);
}

void MainWindow::discardProxy() {
  std::error_code
      ignored;  // the proxy follows the masks and DensePose: built again when next shown
  std::filesystem::remove_all(proxyFolder().toStdString(), ignored);
}

void MainWindow::resetPreviewShading() {
  previewShading_.reset();
  gpuFrame_ = -1;
  anchor_.frame = -1;  // the handles' anchor follows the same masks and fit
}

void MainWindow::resetPreviewTexture() {
  previewTexture_.reset();
  gpuTextureStale_ = true;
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
  updateGpuDisplay();
  autosaveTimer_->stop();
  if (preferences_.autosaveMinutes > 0)
    autosaveTimer_->start(preferences_.autosaveMinutes * 60 * 1000);
  resetPreviewShading();
  resetPreviewTexture();
  showFrame(timeline_->frame());
  statusBar()->showMessage(
      tr("Colour: OCIO config %1, display %2, view %3")
          .arg(QString::fromStdString(colors_->source()),
               preferences_.display.isEmpty() ? tr("default") : preferences_.display,
               preferences_.view.isEmpty() ? tr("default") : preferences_.view));
  return {};
}

MainWindow::~MainWindow() = default;

void MainWindow::buildMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QAction* open = file->addAction(tr("&Open Clip…"), this, [this] {
    const QString folder = QFileDialog::getExistingDirectory(this, tr("Open a clip folder"));
    if (!folder.isEmpty()) openClipOrExplain(folder);
  });
  open->setShortcut(QKeySequence::Open);
  file->addAction(tr("Open &Video…"), this,
                  [this] {
                    const QString path = QFileDialog::getOpenFileName(
                        this, tr("Open a video"), QString(),
                        tr("Videos (*.mp4 *.mov *.mkv *.avi *.webm *.m4v *.mxf);;All files (*)"));
                    if (!path.isEmpty()) openDropped(path);
                  })
      ->setToolTip(
          tr("Make a clip of a video (NAME.clip beside it; frames are read from the video)"));
  recentMenu_ = file->addMenu(tr("Open &Recent"));
  updateRecentMenu();
  file->addSeparator();
  QAction* openProjectAction = file->addAction(tr("Open &Project…"), this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, tr("Open a Weft project"), QString(),
                                                      tr("Weft projects (*.weft)"));
    if (path.isEmpty()) return;
    const QString error = openProject(path);
    if (!error.isEmpty()) QMessageBox::warning(this, tr("Cannot open the project"), error);
  });
  openProjectAction->setShortcut(Qt::CTRL | Qt::SHIFT | Qt::Key_O);
  auto saveAs = [this] {
    if (!clip_) return;
    const QString suggested =
        QDir(QString::fromStdString(clip_->folder().parent_path().string()))
            .filePath(QString::fromStdString(clip_->folder().filename().string()) + ".weft");
    const QString path = QFileDialog::getSaveFileName(this, tr("Save the project"), suggested,
                                                      tr("Weft projects (*.weft)"));
    if (path.isEmpty()) return;
    const QString error = saveProject(path);
    if (!error.isEmpty()) QMessageBox::warning(this, tr("Cannot save the project"), error);
  };
  QAction* saveAction = file->addAction(tr("&Save Project"), this, [this, saveAs] {
    if (projectPath_.isEmpty()) return saveAs();
    const QString error = saveProject(projectPath_);
    if (!error.isEmpty()) QMessageBox::warning(this, tr("Cannot save the project"), error);
  });
  saveAction->setShortcut(QKeySequence::Save);
  file->addAction(tr("Save Project &As…"), this, saveAs)->setShortcut(QKeySequence::SaveAs);
  file->addSeparator();
  QAction* importAction = file->addAction(tr("&Import Masks, Normals or DensePose…"), this,
                                          [this] { openImportDialog(); });
  importAction->setShortcut(Qt::CTRL | Qt::Key_I);
  file->addAction(tr("Estimate &Normals with a Model…"), this,
                  [this] {
                    if (!clip_) return;
                    const QString model = QFileDialog::getOpenFileName(
                        this, tr("A TorchScript normal estimator (MODEL.json beside it)"),
                        QString(), tr("TorchScript models (*.pt *.pth)"));
                    if (!model.isEmpty()) estimateNormals(model);
                  })
      ->setToolTip(
          tr("Run your own TorchScript normal-estimation model over the frames (docs/ingest.md)"));
  QAction* exportAction = file->addAction(tr("&Export…"), this, [this] { openExportDialog(); });
  exportAction->setShortcut(Qt::CTRL | Qt::Key_E);
  exportAction->setToolTip(
      tr("Write the re-textured video or sequence, and passes for compositing"));
  QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  QAction* undo = maskEditor_->undoStack()->createUndoAction(this, tr("&Undo"));
  undo->setShortcut(QKeySequence::Undo);
  QAction* redo = maskEditor_->undoStack()->createRedoAction(this, tr("&Redo"));
  redo->setShortcuts({QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), QKeySequence::Redo});
  edit->addAction(undo);
  edit->addAction(redo);
  edit->addSeparator();
  QAction* prefs = edit->addAction(tr("&Preferences…"), this, [this] {
    PreferencesDialog dialog(preferences_, this);
    if (dialog.exec() != QDialog::Accepted) return;
    const QString error = applyPreferences(dialog.preferences());
    if (!error.isEmpty()) QMessageBox::warning(this, tr("Cannot use these preferences"), error);
  });
  prefs->setShortcuts({QKeySequence::Preferences, QKeySequence(Qt::CTRL | Qt::Key_Comma)});
  QMenu* view = menuBar()->addMenu(tr("&View"));
  QAction* fit = view->addAction(tr("&Fit to Window"), viewer_, &ClipViewer::fitToWindow);
  fit->setShortcut(Qt::Key_F);
  QAction* actual = view->addAction(tr("&Actual Pixels"), this, [this] { viewer_->setZoom(1.0); });
  actual->setShortcut(Qt::Key_1);
  QAction* play = view->addAction(tr("&Play / Pause"), timeline_, &Timeline::togglePlay);
  play->setShortcut(Qt::Key_Space);
  QAction* next = view->addAction(tr("&Next Frame"), this,
                                  [this] { timeline_->setFrame(timeline_->frame() + 1); });
  next->setShortcut(Qt::Key_Right);
  QAction* previous = view->addAction(tr("P&revious Frame"), this,
                                      [this] { timeline_->setFrame(timeline_->frame() - 1); });
  previous->setShortcut(Qt::Key_Left);

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  help->addAction(tr("&About Weft"), this, [this] {
    QMessageBox::about(
        this, tr("About Weft"),
        tr("<b>Weft %1</b><p>Geometry-aware garment re-texturing.</p>").arg(WEFT_VERSION));
  });
}

QString MainWindow::openClip(const QString& folder, const QString& assets) {
  try {
    Clip clip = Clip::open(folder.toStdString(), assets.toStdString());
    const ClipReport report = inspectClip(clip, *colors_);
    clip_ = std::move(clip);
    report_->setPlainText(QString::fromStdString(report.text()));
    timeline_->setClip(clip_->frameCount(), clip_->frameNumber(0), clip_->settings().fps);
    setWindowTitle(tr("Weft — %1").arg(QFileInfo(folder).fileName()));
    rememberRecent(folder);
    projectResult_.clear();  // a clip opened alone keeps its fit in CLIP/results/fit
    fitPanel_->setClip(folder, assets, fitResultFolder());
    maskEditor_->setClip(&*clip_);
    maskEditor_->setFrame(0);
    texturePanel_->setClipScale(clip_->settings().cmPerPixel, personHeightPixels(*clip_));
    resetPreviewShading();
    showFrame(0);
    viewer_->fitToWindow();
    statusBar()->showMessage(tr("Opened %1: %2 frames, %3×%4")
                                 .arg(folder)
                                 .arg(clip_->frameCount())
                                 .arg(clip_->width())
                                 .arg(clip_->height()));
    return {};
  } catch (const Error& e) {
    return QString::fromStdString(e.what());
  }
}

void MainWindow::openClipOrExplain(const QString& folder) {
  const QString error = openClip(folder);
  if (!error.isEmpty()) {
    QMessageBox::warning(
        this, tr("Cannot open the clip"),
        tr("%1\n\nA clip is a folder with frames/ (or a video named in clip.json), "
           "masks/ and normals/; see docs/clip-format.md.")
            .arg(error));
  }
}

void MainWindow::setLayer(const QString& layer) {
  const int index = layer_->findData(layer);
  if (index >= 0) layer_->setCurrentIndex(index);
}

QString MainWindow::layer() const {
  return layer_->currentData().toString();
}

Project MainWindow::currentProject() const {
  Project p;
  if (!clip_) return p;
  p.clip = std::filesystem::absolute(clip_->folder()).lexically_normal().string();
  p.assets = clip_->assetFolder().string();
  p.result = projectResult_;
  p.fit = fitPanel_->settings();
  p.render.texture = texturePanel_->placement();
  return p;
}

QString MainWindow::saveProject(const QString& file) {
  if (!clip_) return tr("Open a clip first: a project is a clip and its settings.");
  try {
    const Project saved = saveProjectAs(file.toStdString(), currentProject());
    projectPath_ = file;
    if (saved.assets != clip_->assetFolder().string()) {
      // The project's layers and fit are in its new asset folder now: work on those.
      const int frame = timeline_->frame();
      clip_ = Clip::open(saved.clip, saved.assets);
      maskEditor_->rebind(&*clip_);
      maskEditor_->setFrame(frame);
      fitPanel_->setClip(QString::fromStdString(saved.clip), QString::fromStdString(saved.assets),
                         fitResultFolder());
      resetPreviewShading();
      resetPreviewTexture();
    }
    statusBar()->showMessage(tr("Saved %1 (its masks, normals and fit in %2)")
                                 .arg(file, QString::fromStdString(saved.assets)));
    return {};
  } catch (const Error& e) {
    return QString::fromStdString(e.what());
  }
}

QString MainWindow::openProject(const QString& file, Recovery recovery) {
  try {
    std::vector<std::string> warnings;
    Project p = readProject(file.toStdString(), &warnings);
    // An autosave newer than the project: the work since the last save, left by a crash.
    const QFileInfo saved(file), autosaved(file + ".autosave");
    if (recovery != Recovery::Ignore && autosaved.exists() &&
        autosaved.lastModified() > saved.lastModified()) {
      const bool recover =
          recovery == Recovery::Recover ||
          QMessageBox::question(
              this, tr("Recover unsaved work?"),
              tr("%1 has an autosave newer than its last save (Weft may have stopped "
                 "unexpectedly). Open the autosaved state?")
                  .arg(file)) == QMessageBox::Yes;
      if (recover) {
        p = readProject(autosaved.filePath().toStdString(), &warnings);
        warnings.push_back("recovered from " + autosaved.filePath().toStdString() +
                           "; save to keep it");
      }
    }
    const QString error =
        openClip(QString::fromStdString(p.clip), QString::fromStdString(p.assets));
    if (!error.isEmpty()) return error;
    projectPath_ = file;
    projectResult_ = p.result;
    fitPanel_->setClip(QString::fromStdString(p.clip), QString::fromStdString(p.assets),
                       fitResultFolder());
    fitPanel_->setSettings(p.fit);
    texturePanel_->setPlacement(p.render.texture);
    QString message = tr("Opened the project %1").arg(file);
    for (const std::string& w : warnings) message += "; " + QString::fromStdString(w);
    statusBar()->showMessage(message);
    return {};
  } catch (const Error& e) {
    return QString::fromStdString(e.what());
  }
}

QString MainWindow::autosavePath() const {
  if (!projectPath_.isEmpty()) return projectPath_ + ".autosave";
  return clip_ ? QDir(QString::fromStdString(clip_->folder().string()))
                     .filePath("results/autosave.weft")
               : QString();
}

void MainWindow::autosave() {
  if (!clip_) return;
  try {
    std::filesystem::create_directories(
        std::filesystem::path(autosavePath().toStdString()).parent_path());
    writeProject(autosavePath().toStdString(), currentProject());
  } catch (const std::exception& e) {
    statusBar()->showMessage(tr("Autosave failed: %1").arg(QString::fromUtf8(e.what())));
  }
}

ImportDialog* MainWindow::openImportDialog() {
  if (!clip_) {
    QMessageBox::information(this, tr("Import"),
                             tr("Open a clip first: layers are imported into it."));
    return nullptr;
  }
  auto* dialog = new ImportDialog(QString::fromStdString(clip_->folder().string()),
                                  QString::fromStdString(clip_->assetFolder().string()), this);
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  connect(dialog, &ImportDialog::imported, this, [this] {
    autosave();  // after each finished job
    discardProxy();
    reopenClip();
  });
  dialog->show();
  return dialog;
}

ExportDialog* MainWindow::openExportDialog() {
  QString missing;
  if (!clip_)
    missing = tr("Open a clip first.");
  else if (!std::filesystem::exists(std::filesystem::path(fitResultFolder().toStdString()) / "uv"))
    missing = tr(
        "Fit the clip first (the Fit panel): the export draws the texture through the fitted map.");
  else if (texturePanel_->placement().file.empty())
    missing = tr("Choose a texture first: click one on the shelf or drop an image on the viewer.");
  if (!missing.isEmpty()) {
    QMessageBox::information(this, tr("Export"), missing);
    return nullptr;
  }
  auto* dialog =
      new ExportDialog(*clip_, colors_, fitResultFolder(), texturePanel_->placement(), this);
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  connect(dialog->runner(), &JobRunner::finished, this,
          &MainWindow::autosave);  // after each finished job
  dialog->show();
  return dialog;
}

void MainWindow::setMaskTool(const QString& tool) {
  const MaskEditor::Tool t = tool == "brush"    ? MaskEditor::Tool::Brush
                             : tool == "eraser" ? MaskEditor::Tool::Eraser
                             : tool == "box"    ? MaskEditor::Tool::Box
                                                : MaskEditor::Tool::None;
  maskEditor_->setTool(t);
  brush_->setChecked(t == MaskEditor::Tool::Brush);
  eraser_->setChecked(t == MaskEditor::Tool::Eraser);
  box_->setChecked(t == MaskEditor::Tool::Box);
  viewer_->setPainting(t != MaskEditor::Tool::None);
  if (t != MaskEditor::Tool::None) {
    setLayer("mask");
    statusBar()->showMessage(
        tr("Painting the mask of frame %1: left button paints, middle button pans, Ctrl+Z undoes")
            .arg(timeline_->frame()));
  }
}

QString MainWindow::fitResultFolder() const {
  if (!clip_) return {};
  Project where;
  where.clip = clip_->folder().string();
  where.assets = clip_->assetFolder().string();
  where.result = projectResult_;
  return QString::fromStdString(resultFolder(where).string());
}

void MainWindow::updatePlacementHandles(int index, const std::string& layer) {
  const bool on = place_->isChecked() && (layer == "retextured" || layer == "split") &&
                  clip_->has(ClipLayer::Mask, index);
  if (on && anchor_.frame != index) anchor_ = placementAnchor(index);
  if (!on || anchor_.radius <= 0) {
    viewer_->setPlacementHandles(false);
    return;
  }
  viewer_->setPlacementHandles(true, anchor_.centre, anchor_.radius,
                               texturePanel_->placement().rotationDegrees);
}

MainWindow::PlacementAnchor MainWindow::placementAnchor(int index) const {
  // About the garment's centre, a fifth of its size across.
  PlacementAnchor a;
  a.frame = index;
  const Image mask = clip_->mask(index);
  double sx = 0, sy = 0, n = 0;
  int x0 = mask.width, y0 = mask.height, x1 = 0, y1 = 0;
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x)
      if (mask.at(x, y) >= 0.5f) {
        sx += x + 0.5, sy += y + 0.5, ++n;
        x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
      }
  if (n == 0) return a;
  a.centre = QPointF(sx / n, sy / n);
  a.radius = 0.2 * std::min(x1 - x0 + 1, y1 - y0 + 1);
  // The map under the centre: where the drags are measured on the cloth.
  const UvMap uv =
      readUvMap(std::filesystem::path(fitResultFolder().toStdString()) / "uv", *clip_, index);
  const int cx = std::clamp(int(a.centre.x()), 0, uv.width - 1),
            cy = std::clamp(int(a.centre.y()), 0, uv.height - 1);
  a.onCloth = uv.at(cx, cy, 3) > 0.5f && uvJacobian(uv, cx, cy, seamStep(uv), a.jacobian);
  a.u = uv.at(cx, cy, 0);
  a.v = uv.at(cx, cy, 1);
  return a;
}

void MainWindow::dragPlacement(const QString& handle, QPointF from, QPointF to) {
  if (!clip_ || anchor_.frame != timeline_->frame() || !anchor_.onCloth)
    return;  // no map under the handles
  try {
    const float* J = anchor_.jacobian;
    const double k = clothCmPerPixel(*clip_), u = k * anchor_.u, v = k * anchor_.v;
    const TexturePlacement p = texturePanel_->placement();
    TexturePlacement changed = p;
    const QPointF c = anchor_.centre, d = to - from;
    if (handle == "move") {
      changed = draggedBy(p, k * (J[0] * d.x() + J[1] * d.y()), k * (J[2] * d.x() + J[3] * d.y()));
    } else if (handle == "rotate") {
      // Clockwise on screen turns the pattern clockwise (on a mirrored map the cloth's sense
      // flips).
      const double turn = std::atan2(to.y() - c.y(), to.x() - c.x()) -
                          std::atan2(from.y() - c.y(), from.x() - c.x());
      const double sign = J[0] * J[3] - J[1] * J[2] >= 0 ? 1 : -1;
      changed.rotationDegrees = std::remainder(p.rotationDegrees - sign * turn * 180 / M_PI, 360.0);
      changed = keepingPointFixed(p, changed, u, v);
    } else if (handle == "scale") {
      const double before = QLineF(c, from).length(), after = QLineF(c, to).length();
      if (before < 1) return;
      changed.cmPerRepeat = std::clamp(p.cmPerRepeat * after / before, 0.5, 1000.0);
      changed = keepingPointFixed(p, changed, u, v);
    }
    texturePanel_->setPlacement(changed);
  } catch (const Error& e) {
    statusBar()->showMessage(QString::fromStdString(e.what()));
  }
}

int MainWindow::personHeightPixels(const Clip& clip) {
  // DensePose's body parts on the first frame, where the clip has them; else the frame's height.
  if (!clip.has(ClipLayer::DensePose, 0)) return clip.height();
  const DensePoseIuv iuv = clip.densePose(0);
  int top = iuv.height, bottom = -1;
  for (int y = 0; y < iuv.height; ++y)
    for (int x = 0; x < iuv.width; ++x)
      if (iuv.part[iuv.index(x, y)] > 0) top = std::min(top, y), bottom = std::max(bottom, y);
  return bottom >= top ? bottom - top + 1 : clip.height();
}

QString MainWindow::proxyFolder() const {
  return QString::fromStdString(
      (std::filesystem::path(fitResultFolder().toStdString()).parent_path() / "proxy").string());
}

void MainWindow::buildProxy() {
  if (proxyRunner_->running()) return;
  const std::string clip = clip_->folder().string(), assets = clip_->assetFolder().string();
  const std::string out = proxyFolder().toStdString();
  statusBar()->showMessage(tr("Building the DensePose proxy of the clip…"));
  proxyRunner_->start([clip, assets, out](const ProgressSink& progress) {
    const Clip c = Clip::open(clip, assets);
    reportProgress(progress, 0.0, "building the DensePose proxy");
    const std::vector<UvMap> maps = densePoseProxy(c);
    writeUvMaps(std::filesystem::path(out) / "uv", c, maps);
  });
}

void MainWindow::showFrame(int index) {
  if (!clip_ || index < 0 || index >= clip_->frameCount()) return;
  std::string layer = layer_->currentData().toString().toStdString();
  gridAction_->setVisible(layer == "uv-grid" || layer == "proxy-grid");
  splitAction_->setVisible(layer == "split");
  // A layer this frame lacks falls back to the bare frame, and the status bar says so.
  if ((layer == "mask" && !clip_->has(ClipLayer::Mask, index)) ||
      (layer == "normals" && !clip_->has(ClipLayer::Normals, index))) {
    statusBar()->showMessage(tr("Frame %1 has no %2").arg(index).arg(layer_->currentText()));
    layer = "none";
  }
  const std::filesystem::path result = fitResultFolder().toStdString(), uvFolder = result / "uv";
  const std::string frameFile = frameFileName(clip_->frameNumber(index), ".exr");
  // While a fit runs, the current map of this frame (drawn every few seconds).
  const bool live =
      layer == "uv-grid" && liveMap_ && liveFrame_ == index && fitPanel_->controller()->running();
  const bool fitted = live || std::filesystem::exists(uvFolder / frameFile);
  if ((layer == "uv-grid" || layer == "uv-colours" || layer == "fit-quality" ||
       layer == "retextured" || layer == "split") &&
      !fitted) {
    statusBar()->showMessage(tr("No fitted UV map yet: run a fit in the Fit panel"));
    layer = "none";
  }
  if ((layer == "retextured" || layer == "split") && texturePanel_->placement().file.empty()) {
    statusBar()->showMessage(
        tr("No texture yet: pick one on the shelf or drop an image on the viewer"));
    layer = "none";
  }
  const std::filesystem::path proxyUv = std::filesystem::path(proxyFolder().toStdString()) / "uv";
  if (layer == "proxy-grid" && !std::filesystem::exists(proxyUv / frameFile)) {
    if (clip_->layerCount(ClipLayer::DensePose) < clip_->frameCount())
      statusBar()->showMessage(
          tr("The proxy needs DensePose for every frame: import it with File ▸ Import"));
    else
      buildProxy();
    layer = "none";
  }
  try {
    if (layer == "retextured") {
      viewer_->setImage(retexturedPreview(index, opacity_->value() / 100.0f));
      updatePlacementHandles(index, layer);
      return;
    }
    const UvMap map = live ? *liveMap_
                      : layer == "uv-grid" || layer == "uv-colours"
                          ? readUvMap(uvFolder, *clip_, index)
                      : layer == "proxy-grid" ? readUvMap(proxyUv, *clip_, index)
                                              : UvMap();
    const Image quality =
        layer == "fit-quality" ? readImage(result / "quality" / frameFile) : Image();
    const PreviewMaps maps{map.pixels.empty() ? nullptr : &map,
                           quality.pixels.empty() ? nullptr : &quality,
                           float(gridSpacing_->value())};
    const std::string drawn = layer == "proxy-grid" ? "uv-grid" : layer == "split" ? "none" : layer;
    Image frame = previewFrame(*clip_, *colors_, index, drawn, opacity_->value() / 100.0f, maps);
    colors_->toDisplay(frame, clip_->settings().colorSpace, preferences_.display.toStdString(),
                       preferences_.view.toStdString());
    QImage shown = toQImage(frame);
    if (layer == "split") {
      // Before on the left of the line, after on its right.
      const QImage after = retexturedPreview(index, 1.0f);
      const int at = shown.width() * split_->value() / 100;
      for (int y = 0; y < shown.height(); ++y)
        for (int x = at; x < shown.width(); ++x) shown.setPixel(x, y, after.pixel(x, y));
      for (int y = 0; y < shown.height(); ++y)
        shown.setPixel(std::min(at, shown.width() - 1), y, qRgb(255, 255, 255));
    }
    viewer_->setImage(shown);
    updatePlacementHandles(index, layer);
    if (live)
      statusBar()->showMessage(
          tr("Live UV grid of the network as it trains (frame %1)").arg(index));
  } catch (const Error& e) {
    timeline_->stop();
    statusBar()->showMessage(QString::fromStdString(e.what()));
  }
}

QImage MainWindow::retexturedPreview(int index, float opacity) {
  const std::filesystem::path result = fitResultFolder().toStdString();
  RenderSettings settings;
  settings.texture = texturePanel_->placement();
  if (!previewShading_) {
    previewShading_ = clipShading(*clip_, *colors_, result / "uv", settings.shading, nullptr);
    gpuFrame_ = -1;
  }
  if (!previewTexture_) {
    previewTexture_ = std::make_unique<FabricTexture>(settings.texture, *colors_, result / "cache");
    gpuTextureStale_ = true;
  }
  const float a = opacity;
  if (gpu_) {
    try {
      if (gpuTextureStale_) gpu_->setTexture(*previewTexture_);
      gpuTextureStale_ = false;
      if (gpuFrame_ != index) {
        const ClipFrame in(*clip_, *colors_, result / "uv", index, true,
                           previewShading_->needsNormals());
        gpu_->setFrame(retextureLayers(*clip_, in, *previewShading_));
        gpuFrame_ = index;
      }
      return gpu_->render(settings.featherPixels, a);
    } catch (const Error& e) {
      gpu_.reset();
      previewBackend_ =
          tr("CPU (the GPU preview failed: %1)").arg(QString::fromStdString(e.what()));
      updateGpuDisplay();
      statusBar()->showMessage(previewBackend_);
    }
  }
  const ClipFrame in(*clip_, *colors_, result / "uv", index, true, previewShading_->needsNormals());
  Image out = retexturedFrame(*clip_, *colors_, in, *previewShading_, *previewTexture_, settings);
  // The opacity blends the result over the frame (in the clip's encoding, as the viewer shows it).
  for (size_t p = 0; p < out.pixels.size(); ++p)
    out.pixels[p] = a * out.pixels[p] + (1 - a) * in.stored.pixels[p];
  colors_->toDisplay(out, clip_->settings().colorSpace, preferences_.display.toStdString(),
                     preferences_.view.toStdString());
  return toQImage(out);
}

JobRunner* MainWindow::estimateNormals(const QString& model) {
  if (!clip_) return nullptr;
  const std::string folder = clip_->folder().string(), assets = clip_->assetFolder().string(),
                    file = model.toStdString();
  const std::string device = fitPanel_->settings().device;
  auto warnings = std::make_shared<std::vector<std::string>>();
  auto* runner = new JobRunner(this);
  connect(runner, &JobRunner::progressed, this,
          [this](double f, const QString& m, const QString& eta) {
            statusBar()->showMessage(
                tr("Estimating normals: %1% — %2 (%3 left)").arg(int(f * 100)).arg(m, eta));
          });
  connect(runner, &JobRunner::finished, this, [this, runner, warnings] {
    setLayer("normals");
    reopenClip();
    // The convention check's findings stay in the Clip panel, under its report, naming the frames.
    if (!warnings->empty()) {
      QString findings =
          tr("\nThe estimated normals look suspicious (set the output convention in the model's "
             "JSON, docs/ingest.md):");
      for (const std::string& w : *warnings) findings += "\n  " + QString::fromStdString(w);
      report_->appendPlainText(findings);
    }
    statusBar()->showMessage(
        warnings->empty() ? tr("Normals estimated for every frame")
                          : tr("Normals estimated; they look suspicious: see the Clip panel"));
    autosave();  // after each finished job
    runner->deleteLater();
  });
  connect(runner, &JobRunner::failed, this, [this, runner](const QString& m) {
    QMessageBox::warning(this, tr("Cannot estimate the normals"), m);
    runner->deleteLater();
  });
  runner->start([folder, assets, file, device, warnings](const ProgressSink& progress) {
    *warnings = runNormalModel(Clip::open(folder, assets), file, device, progress);
  });
  return runner;
}

JobRunner* MainWindow::propagateMasks(bool confirmed) {
  if (!clip_) return nullptr;
  std::vector<int> keys = maskEditor_->editedFrames();
  if (keys.empty() && clip_->has(ClipLayer::Mask, timeline_->frame())) keys = {timeline_->frame()};
  if (keys.empty()) {
    QMessageBox::information(
        this, tr("Propagate"),
        tr("Paint or box the garment's mask on a frame first: its mask is carried to the others."));
    return nullptr;
  }
  std::sort(keys.begin(), keys.end());
  QStringList names;
  for (int k : keys) names << QString::number(k);
  if (!confirmed &&
      QMessageBox::question(
          this, tr("Propagate the masks?"),
          tr("Carry the masks of frame(s) %1 to the other %2 frames along the optical flow, each "
             "refined "
             "by GrabCut? Their masks are replaced; the keyframes stay exactly as they are.")
              .arg(names.join(", "))
              .arg(clip_->frameCount() - int(keys.size()))) != QMessageBox::Yes)
    return nullptr;
  MaskSettings settings;
  settings.propagateFrom = keys;
  const std::string folder = clip_->folder().string(), assets = clip_->assetFolder().string();
  auto* runner = new JobRunner(this);
  connect(runner, &JobRunner::progressed, this,
          [this](double f, const QString& m, const QString& eta) {
            statusBar()->showMessage(
                tr("Propagating: %1% — %2 (%3 left)").arg(int(f * 100)).arg(m, eta));
          });
  auto done = [this, runner](const QString& message) {
    discardProxy();
    reopenClip();
    statusBar()->showMessage(message);
    runner->deleteLater();
  };
  connect(runner, &JobRunner::finished, this, [this, done] {
    done(tr("Propagated the masks to every frame"));
    autosave();  // after each finished job
  });
  connect(runner, &JobRunner::cancelled, this,
          [done] { done(QObject::tr("Propagation stopped")); });
  connect(runner, &JobRunner::failed, this, [this, done](const QString& m) {
    done(tr("Propagation failed"));
    QMessageBox::warning(this, tr("Cannot propagate the masks"), m);
  });
  runner->start([folder, assets, settings](const ProgressSink& progress) {
    runMaskEdit(Clip::open(folder, assets), settings, progress);
  });
  return runner;
}

void MainWindow::rememberRecent(const QString& folder) {
  QSettings settings;
  QStringList recent = settings.value(kRecentKey).toStringList();
  recent.removeAll(folder);
  recent.prepend(folder);
  while (recent.size() > kMaxRecent) recent.removeLast();
  settings.setValue(kRecentKey, recent);
  updateRecentMenu();
}

void MainWindow::updateRecentMenu() {
  recentMenu_->clear();
  const QStringList recent = QSettings().value(kRecentKey).toStringList();
  for (const QString& folder : recent)
    recentMenu_->addAction(folder, this, [this, folder] { openClipOrExplain(folder); });
  recentMenu_->setEnabled(!recent.isEmpty());
}

void MainWindow::openDropped(const QString& path) {
  QFileInfo info(path);
  // An image from outside a clip's frames/ is a texture for the open clip.
  if (clip_ && info.isFile() && info.dir().dirName() != "frames" &&
      isImageFile(path.toStdString())) {
    texturePanel_->applyTexture(info.absoluteFilePath());
    statusBar()->showMessage(tr("Texture: %1").arg(info.fileName()));
    return;
  }
  // A file dropped from inside a clip (clip.json, a frame) opens the clip it belongs to.
  QString folder = info.isDir() ? info.absoluteFilePath() : info.absolutePath();
  if (!info.isDir() && info.dir().dirName() == "frames") folder = QFileInfo(folder).absolutePath();
  const bool inClip =
      QFileInfo::exists(folder + "/clip.json") || QFileInfo::exists(folder + "/frames");
  if (!inClip && (info.isFile() || info.isDir())) {
    openFootage(info.absoluteFilePath());
    return;
  }
  openClipOrExplain(folder);
}

JobRunner* MainWindow::footageImport() const {
  return importRunner_.data();
}

void MainWindow::openFootage(const QString& path) {
  // The clip made for it sits beside it, NAME.clip, and opens as it is when dropped again.
  const QFileInfo info(path);
  const QString clipFolder = info.absolutePath() + "/" +
                             (info.isDir() ? info.fileName() : info.completeBaseName()) + ".clip";
  if (QFileInfo::exists(clipFolder + "/clip.json")) {
    openClipOrExplain(clipFolder);
    return;
  }
  if (info.isFile()) {
    try {
      writeVideoClip(path.toStdString(), clipFolder.toStdString());
    } catch (const Error& e) {
      QMessageBox::warning(
          this, tr("Cannot open the file"),
          tr("%1\n\nDrop a video, an image-sequence folder or a clip folder (docs/clip-format.md).")
              .arg(QString::fromStdString(e.what())));
      return;
    }
    openClipOrExplain(clipFolder);
    if (clip_)
      statusBar()->showMessage(tr("Made the clip %1 for %2: frames are read from the video")
                                   .arg(clipFolder, info.fileName()));
    return;
  }
  // A folder of images: its frames are copied into a new clip, in the background.
  auto* runner = new JobRunner(this);
  connect(
      runner, &JobRunner::progressed, this, [this](double f, const QString& m, const QString& eta) {
        statusBar()->showMessage(tr("Importing: %1% — %2 (%3 left)").arg(int(f * 100)).arg(m, eta));
      });
  connect(runner, &JobRunner::finished, this, [this, runner, clipFolder] {
    openClipOrExplain(clipFolder);
    runner->deleteLater();
  });
  connect(runner, &JobRunner::failed, this, [this, runner, clipFolder](const QString& m) {
    std::error_code ignored;
    std::filesystem::remove_all(clipFolder.toStdString(), ignored);
    QMessageBox::warning(this, tr("Cannot import the image sequence"), m);
    runner->deleteLater();
  });
  const std::string source = path.toStdString(), out = clipFolder.toStdString();
  runner->start([source, out](const ProgressSink& progress) {
    runImport(source, out, ImportSettings{}, progress);
  });
  importRunner_ = runner;
}

}  // namespace weft::ui
