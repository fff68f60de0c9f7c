#include <QCheckBox>
#include <QComboBox>
#include <QDateTime>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileInfo>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMimeData>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSignalSpy>
#include <QSpinBox>
#include <QStatusBar>
#include <QTest>
#include <QTimer>
#include <QUndoStack>
#include <QUrl>
#include <chrono>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <thread>

#include "ClipJobs.h"
#include "ClipViewer.h"
#include "EstimateDialog.h"
#include "ExportDialog.h"
#include "FitController.h"
#include "FitPanel.h"
#include "FoldClip.h"
#include "FootageDialog.h"
#include "FramePresenter.h"
#include "ImageConversion.h"
#include "ImportDialog.h"
#include "JobRunner.h"
#include "MainWindow.h"
#include "MaskEditor.h"
#include "Preferences.h"
#include "TempDir.h"
#include "TexturePanel.h"
#include "Timeline.h"
#include "TinyModels.h"
#include "clip/Clip.h"
#include "clip/ClipReport.h"
#include "clip/ClipSettings.h"
#include "color/ColorConfig.h"
#include "common/AtomicFile.h"
#include "io/ImageIO.h"
#include "prepare/Shading.h"
#include "project/Project.h"
#include "retexture/FabricTexture.h"
#include "retexture/RenderJob.h"
#include "uvfit/FitJob.h"

using namespace weft;

class MainWindowTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() {
    QCoreApplication::setOrganizationName("WeftTest");
    test::writeFoldClip(dir_.path() / "clip", {});
  }

  void opensAClipAndShowsItsFirstFrame() {
    ui::MainWindow window;
    QCOMPARE(window.openClip(clipPath()), QString());
    QVERIFY(window.clip());
    QCOMPARE(window.timeline()->frameCount(), 3);
    QCOMPARE(window.viewer()->image().size(), QSize(64, 48));
    QVERIFY(window.windowTitle().contains("clip"));
  }

  void scrubbingChangesTheFrame() {
    ui::MainWindow window;
    window.openClip(clipPath());
    const QImage first = window.viewer()->image();
    QSignalSpy spy(window.timeline(), &ui::Timeline::frameChanged);
    window.timeline()->setFrame(2);
    QCOMPARE(spy.count(), 1);
    QVERIFY(window.viewer()->image() != first);  // the cloth moved 4 px
  }

  void theMaskLayerTintsOnlyTheGarment() {
    ui::MainWindow window;
    window.openClip(clipPath());
    const QImage plain = window.viewer()->image();
    window.setLayer("mask");
    const QImage tinted = window.viewer()->image();
    QCOMPARE(tinted.pixel(0, 0), plain.pixel(0, 0));       // background corner
    QVERIFY(tinted.pixel(32, 24) != plain.pixel(32, 24));  // centre of the garment
  }

  void playbackAdvancesAndStops() {
    ui::MainWindow window;
    window.openClip(clipPath());
    QSignalSpy spy(window.timeline(), &ui::Timeline::frameChanged);
    window.timeline()->togglePlay();
    QVERIFY(window.timeline()->isPlaying());
    QTRY_VERIFY_WITH_TIMEOUT(spy.count() >= 2, 2000);
    window.timeline()->togglePlay();
    QVERIFY(!window.timeline()->isPlaying());
  }

  void aBadFolderGivesAMessageNamingIt() {
    ui::MainWindow window;
    const QString missing = QString::fromStdString((dir_.path() / "nope").string());
    const QString error = window.openClip(missing);
    QVERIFY(error.contains(missing));
    QVERIFY(!window.clip());
  }

  // After a fit every layer draws: the proxy is built in the background on first use, and the
  // split shows the frame on the left of the line and the re-textured frame on its right.
  void everyLayerDrawsAfterAFit() {
    test::writeFoldClip(dir_.path() / "layers", {});
    ui::MainWindow window;
    QCOMPARE(window.openClip(QString::fromStdString((dir_.path() / "layers").string())), QString());
    const QImage plain = window.viewer()->image();
    FitSettings quick = FitSettings::named("preview");
    quick.iterations = 30;
    runFit(*window.clip(), quick, window.fitResultFolder().toStdString(), false, nullptr);
    window.texturePanel()->applyTexture(WEFT_TEXTURE_SHELF "/checks.png");
    QTRY_VERIFY_WITH_TIMEOUT(!window.presenter()->textureLoading(), 20000);
    const QImage retextured = window.viewer()->image();
    auto garmentPixelsChanged = [&] {
      int changed = 0;
      const QImage now = window.viewer()->image();
      for (int y = 0; y < now.height(); ++y)
        for (int x = 0; x < now.width(); ++x) changed += now.pixel(x, y) != plain.pixel(x, y);
      return changed;
    };
    for (const char* layer : {"mask", "normals", "uv-grid", "uv-colours", "fit-quality"}) {
      window.setLayer(layer);
      QVERIFY2(garmentPixelsChanged() > 100, layer);
    }
    // The garment faces the camera everywhere: the facing-away layer leaves it as it is.
    window.setLayer("facing-away");
    QCOMPARE(window.layer(), QString("facing-away"));
    QCOMPARE(garmentPixelsChanged(), 0);
    // This clip's folds are gentle: the fold-lines layer shows the frame as it is, until the
    // quality map marks a line.
    window.setLayer("fold-lines");
    QCOMPARE(garmentPixelsChanged(), 0);
    const std::filesystem::path qualityFile =
        std::filesystem::path(window.fitResultFolder().toStdString()) / "quality/000000.exr";
    Image quality = readImage(qualityFile);
    for (int y = 10; y < 30; ++y)
      for (int x = 20; x < 30; ++x) quality.at(x, y, 2) = 0.5f;
    writeImage(qualityFile, quality, PixelType::Half);
    window.setLayer("none");
    window.setLayer("fold-lines");
    QVERIFY(garmentPixelsChanged() >= 200);
    window.setLayer("proxy-grid");
    const std::filesystem::path proxy = window.proxyFolder().toStdString();
    QTRY_VERIFY_WITH_TIMEOUT(std::filesystem::exists(proxy / "uv/000000.exr"), 20000);
    QTRY_VERIFY(garmentPixelsChanged() > 100);
    window.setLayer("split");
    const QImage split = window.viewer()->image();
    const int line = split.width() / 2;
    for (int y = 0; y < split.height(); ++y) {
      QCOMPARE(split.pixel(line - 3, y), plain.pixel(line - 3, y));
      QCOMPARE(split.pixel(line + 3, y), retextured.pixel(line + 3, y));
    }
  }

  // The OCIO config, display and view are preferences: kept in QSettings and used by the viewer;
  // a config that cannot be read is refused and changes nothing.
  void preferencesChooseTheViewersColourTransform() {
    const std::filesystem::path config = dir_.path() / "dim.ocio";
    writeTextAtomically(config, R"(ocio_profile_version: 2
roles:
  default: sRGB
  scene_linear: sRGB
displays:
  monitor:
    - !<View> {name: Standard, colorspace: sRGB}
    - !<View> {name: Dim, colorspace: Half}
colorspaces:
  - !<ColorSpace>
    name: sRGB
  - !<ColorSpace>
    name: Half
    to_scene_reference: !<MatrixTransform> {matrix: [2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1]}
)");
    ui::MainWindow window;
    QCOMPARE(window.openClip(clipPath()), QString());
    auto meanRed = [&] {
      const QImage image = window.viewer()->image();
      double sum = 0;
      for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) sum += qRed(image.pixel(x, y));
      return sum / (image.width() * image.height());
    };
    const double before = meanRed();
    ui::Preferences dim;
    dim.ocioConfig = QString::fromStdString(config.string());
    dim.display = "monitor";
    dim.view = "Dim";
    dim.autosaveMinutes = 5;
    QCOMPARE(window.applyPreferences(dim), QString());
    QVERIFY(ui::Preferences::load() == dim);
    QVERIFY2(std::abs(meanRed() - before / 2) < 1.5,
             qPrintable(QString::number(meanRed()) + " vs " + QString::number(before)));
    ui::Preferences broken = dim;
    broken.ocioConfig = QString::fromStdString((dir_.path() / "missing.ocio").string());
    QVERIFY(window.applyPreferences(broken).contains("missing.ocio"));
    QVERIFY(ui::Preferences::load() == dim);
    // A new window starts with them; the dialog shows the config's displays and views.
    ui::MainWindow next;
    QVERIFY(next.preferences() == dim);
    ui::PreferencesDialog dialog(dim);
    QCOMPARE(dialog.display()->currentData().toString(), QString("monitor"));
    QCOMPARE(dialog.view()->currentData().toString(), QString("Dim"));
    // And the names a colour-space setting accepts there, roles with the spaces they name.
    const QString names = dialog.colorNames()->toPlainText();
    QVERIFY2(names.contains("scene_linear -> sRGB") && names.contains("  Half"), qPrintable(names));
    QCOMPARE(window.applyPreferences(ui::Preferences{}), QString());
  }

  // A dropped video becomes a clip that reads its frames from it (NAME.clip beside it, opened
  // again on the next drop); a dropped folder of images is imported into one in the background.
  void droppingAVideoOrAnImageFolderMakesAClip() {
    test::FoldClipOptions video;
    video.video = true;
    test::writeFoldClip(dir_.path() / "videoclip", video);
    std::filesystem::create_directories(dir_.path() / "footage");
    std::filesystem::copy_file(dir_.path() / "videoclip/clip.mp4",
                               dir_.path() / "footage/dance.mp4");
    std::filesystem::copy(dir_.path() / "clip/frames", dir_.path() / "footage/shot");
    ui::MainWindow window;
    auto drop = [&](const std::filesystem::path& path) {
      QMimeData data;
      data.setUrls({QUrl::fromLocalFile(QString::fromStdString(path.string()))});
      QDragEnterEvent enter(QPoint(10, 10), Qt::CopyAction, &data, Qt::LeftButton, Qt::NoModifier);
      QCoreApplication::sendEvent(window.viewer(), &enter);
      QDropEvent event(QPointF(10, 10), Qt::CopyAction, &data, Qt::LeftButton, Qt::NoModifier);
      QCoreApplication::sendEvent(window.viewer(), &event);
    };
    // The dialog before anything is written: a whole video becomes a clip reading it in place.
    auto footage = [&] {
      QCoreApplication::sendPostedEvents(nullptr, QEvent::DeferredDelete);  // closed ones go
      return window.findChild<ui::FootageDialog*>();
    };
    drop(dir_.path() / "footage/dance.mp4");
    QVERIFY(footage());
    QCOMPARE(footage()->lastFrame()->value(), 2);
    footage()->importButton()->click();
    QVERIFY2(window.clip(), qPrintable(window.statusBar()->currentMessage()));
    QCOMPARE(window.clip()->folder(), dir_.path() / "footage/dance.clip");
    QVERIFY(window.clip()->isVideo());
    QCOMPARE(window.clip()->frameCount(), 3);
    QCOMPARE(window.clip()->settings().fps, 24.0);
    // A folder of images, every other frame: imported in the background.
    drop(dir_.path() / "footage/shot");
    QVERIFY(footage());
    footage()->step()->setValue(2);
    QSignalSpy imported(footage()->runner(), &ui::JobRunner::finished);
    footage()->importButton()->click();
    QVERIFY(imported.wait(30000));
    QCOMPARE(window.clip()->folder(), dir_.path() / "footage/shot.clip");
    QCOMPARE(window.clip()->frameCount(), 2);
    // One panel of a split-screen video: its top-left quarter, previewed, then imported.
    std::filesystem::copy_file(dir_.path() / "footage/dance.mp4", dir_.path() / "footage/grid.mp4");
    drop(dir_.path() / "footage/grid.mp4");
    QVERIFY(footage());
    footage()->panel()->setCurrentIndex(footage()->panel()->findText("Top-left quarter"));
    QCOMPARE(footage()->settings().crop, (std::array<int, 4>{0, 0, 32, 24}));
    QSignalSpy cropped(footage()->runner(), &ui::JobRunner::finished);
    footage()->importButton()->click();
    QVERIFY(cropped.wait(30000));
    QCOMPARE(window.clip()->folder(), dir_.path() / "footage/grid.clip");
    QCOMPARE(window.clip()->width(), 32);
    QCOMPARE(window.clip()->height(), 24);
    drop(dir_.path() / "footage/dance.mp4");  // the same clip again, with what was made for it
    QVERIFY(!footage());
    QCOMPARE(window.clip()->folder(), dir_.path() / "footage/dance.clip");
  }

  // The clip's scale, as cm per pixel or the person's height, goes into clip.json.
  void theClipScaleControlWritesClipJson() {
    test::writeFoldClip(dir_.path() / "scale", {});  // 0.5 cm per pixel
    const std::filesystem::path folder = dir_.path() / "scale";
    ui::MainWindow window;
    QCOMPARE(window.openClip(QString::fromStdString(folder.string())), QString());
    ui::TexturePanel* panel = window.texturePanel();
    QCOMPARE(panel->scaleMode()->currentData().toString(), QString("cm-per-pixel"));
    QCOMPARE(panel->scaleValue()->value(), 0.5);
    const int person = personHeightPixels(*window.clip());
    QVERIFY(person > 20 && person < 48);  // the DensePose extent, not the frame
    panel->scaleMode()->setCurrentIndex(panel->scaleMode()->findData("person"));
    panel->scaleValue()->setValue(180);
    QCOMPARE(*readClipSettings(folder / "clip.json").cmPerPixel, 180.0 / person);
    QCOMPARE(*window.clip()->settings().cmPerPixel, 180.0 / person);
    panel->scaleMode()->setCurrentIndex(panel->scaleMode()->findData("auto"));
    QVERIFY(!readClipSettings(folder / "clip.json").cmPerPixel);
    QCOMPARE(readClipSettings(folder / "clip.json").fps, 24.0);  // the rest of clip.json kept
  }

  void droppingAClipFolderOpensIt() {
    ui::MainWindow window;
    QMimeData data;
    data.setUrls({QUrl::fromLocalFile(clipPath())});
    // Enter first: Qt only delivers a drop to the widget that accepted the drag.
    QDragEnterEvent enter(QPoint(10, 10), Qt::CopyAction, &data, Qt::LeftButton, Qt::NoModifier);
    QCoreApplication::sendEvent(window.viewer(), &enter);
    QVERIFY(enter.isAccepted());
    QDropEvent drop(QPointF(10, 10), Qt::CopyAction, &data, Qt::LeftButton, Qt::NoModifier);
    QCoreApplication::sendEvent(window.viewer(), &drop);
    QVERIFY(window.clip());
    QCOMPARE(window.clip()->frameCount(), 3);
  }

  // Start, cancel, resume and finish a (short) fit through the Fit panel's buttons; progress and
  // losses arrive while the window stays live, and the UV grid layer shows the result.
  void fittingStartsCancelsAndResumesFromThePanel() {
    ui::MainWindow window;
    QCOMPARE(window.openClip(clipPath()), QString());
    ui::FitPanel* panel = window.fitPanel();
    QVERIFY(panel->startButton()->isEnabled());
    QVERIFY(!panel->cancelButton()->isEnabled());
    QVERIFY(!panel->resumeButton()->isEnabled());  // nothing to resume yet
    QSpinBox* steps = panel->stepsBox();
    steps->setValue(400);
    QSignalSpy progressed(panel->controller(), &ui::FitController::progressed);
    QSignalSpy cancelled(panel->controller(), &ui::FitController::cancelled);
    QSignalSpy finished(panel->controller(), &ui::FitController::finished);
    QSignalSpy previewed(panel->controller(), &ui::FitController::liveMapReady);
    panel->controller()->setLiveMapSeconds(0.2);
    const QImage plain = window.viewer()->image();
    panel->startButton()->click();
    QVERIFY(panel->cancelButton()->isEnabled());
    QTRY_VERIFY_WITH_TIMEOUT(panel->chartedPoints() >= 8, 60000);  // two loss reports charted
    QVERIFY(progressed.count() > 0);
    // The viewer draws the network's current grid while it trains, before any result exists.
    QTRY_VERIFY_WITH_TIMEOUT(previewed.count() >= 1, 30000);
    QCOMPARE(window.layer(), QString("uv-grid"));
    QVERIFY(!QFileInfo::exists(QDir(window.fitResultFolder()).filePath("uv")));
    QTRY_VERIFY(window.viewer()->image() != plain);
    panel->pauseButton()->click();
    QTRY_COMPARE_WITH_TIMEOUT(cancelled.count(), 1, 30000);
    QVERIFY(panel->resumeButton()->isEnabled());
    QVERIFY(QFileInfo::exists(QDir(window.fitResultFolder()).filePath("checkpoint.pt")));
    steps->setValue(60);  // resume with fewer steps: finishes at once from the checkpoint's step
    panel->resumeButton()->click();
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 60000);
    QCOMPARE(window.layer(), QString("uv-grid"));
    QCOMPARE(panel->progressBar()->value(), 1000);
    // Cancel, unlike Pause, discards the new fit's checkpoint: a refit cancelled leaves the
    // finished fit's result and checkpoint as they were.
    const QString checkpoint = QDir(window.fitResultFolder()).filePath("checkpoint.pt");
    auto contents = [](const QString& path) {
      QFile f(path);
      return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
    };
    const QByteArray finishedCheckpoint = contents(checkpoint);
    QVERIFY(!finishedCheckpoint.isEmpty());
    const QString firstMap = QDir(window.fitResultFolder()).filePath("uv/000000.exr");
    QVERIFY(QFileInfo::exists(firstMap));
    const QDateTime mapTime = QFileInfo(firstMap).lastModified();
    steps->setValue(400);
    panel->startButton()->click();
    QTRY_VERIFY_WITH_TIMEOUT(panel->cancelButton()->isEnabled() && panel->chartedPoints() >= 8,
                             60000);
    panel->cancelButton()->click();
    QTRY_COMPARE_WITH_TIMEOUT(cancelled.count(), 2, 30000);
    QCOMPARE(contents(checkpoint), finishedCheckpoint);
    QCOMPARE(QFileInfo(firstMap).lastModified(), mapTime);
    // Without an earlier checkpoint, a cancelled fit leaves nothing to resume.
    QVERIFY(QFile::remove(checkpoint));
    panel->startButton()->click();
    QTRY_VERIFY_WITH_TIMEOUT(panel->cancelButton()->isEnabled() && panel->chartedPoints() >= 8,
                             60000);
    panel->cancelButton()->click();
    QTRY_COMPARE_WITH_TIMEOUT(cancelled.count(), 3, 30000);
    QVERIFY(!QFileInfo::exists(checkpoint));
    QVERIFY(!panel->resumeButton()->isEnabled());
  }

  // The advanced settings reach the fit, and a preset fills them in.
  void advancedFitSettingsReachTheFit() {
    ui::MainWindow window;
    ui::FitPanel* panel = window.fitPanel();
    FitSettings paper = FitSettings::named("paper");
    panel->setSettings(paper);
    QCOMPARE(panel->settings(), paper);
    auto* batch = panel->findChild<QSpinBox*>("batch");
    auto* weightTmp = panel->findChild<QDoubleSpinBox*>("weightTmp");
    QVERIFY(batch && weightTmp);
    QCOMPARE(batch->value(), paper.batch);
    batch->setValue(512);
    weightTmp->setValue(7);
    QCOMPARE(panel->settings().batch, 512);
    QCOMPARE(panel->settings().weightTmp, 7.0);
    QCOMPARE(panel->settings().layers, paper.layers);
    // Another preset brings its own values.
    auto* preset = panel->findChild<QComboBox*>();
    preset->setCurrentIndex(preset->findData("preview"));
    QCOMPARE(batch->value(), FitSettings::named("preview").batch);
    // The preview runs the field solver: the network's own settings are not editable then.
    auto* solver = panel->findChild<QComboBox*>("solver");
    QVERIFY(solver);
    QCOMPARE(solver->currentData().toString(), QString("field"));
    QVERIFY(!batch->isEnabled());
    QCOMPARE(panel->settings().solver, SolverKind::Field);
    solver->setCurrentIndex(solver->findData("network"));
    QVERIFY(batch->isEnabled());
    QCOMPARE(panel->settings().solver, SolverKind::Network);
    // Converged is the local/global solver: no learning rate, no batch, its own proxy weight.
    preset->setCurrentIndex(preset->findData("local-global"));
    QCOMPARE(solver->currentData().toString(), QString("local-global"));
    QVERIFY(!batch->isEnabled());
    QVERIFY(!panel->findChild<QDoubleSpinBox*>("learningRate")->isEnabled());
    QCOMPARE(panel->settings().solver, SolverKind::LocalGlobal);
    QCOMPARE(panel->settings().weightProx, FitSettings::named("local-global").weightProx);
    // Fold jumps are the local/global solver's alone.
    auto* folds = panel->findChild<QDoubleSpinBox*>("foldHiddenPx");
    QVERIFY(folds && folds->isEnabled());
    folds->setValue(40);
    QCOMPARE(panel->settings().foldHiddenPx, 40.0);
    solver->setCurrentIndex(solver->findData("field"));
    QVERIFY(!folds->isEnabled());
    solver->setCurrentIndex(solver->findData("local-global"));
    preset->setCurrentIndex(preset->findData("preview"));
    // The proxy follows the cloth in the preview, not in the paper's preset, and the box says so.
    auto* alongFlow = panel->findChild<QCheckBox*>("proxyAlongFlow");
    QVERIFY(alongFlow);
    QVERIFY(alongFlow->isChecked());
    alongFlow->setChecked(false);
    QVERIFY(!panel->settings().proxyAlongFlow);
    panel->setSettings(paper);
    QVERIFY(!alongFlow->isChecked());
    // Stop when settled: off by default, 1% when ticked, a project's own share kept.
    auto* settled = panel->findChild<QCheckBox*>("stopOnPlateau");
    QVERIFY(settled && !settled->isChecked());
    QCOMPARE(panel->settings().plateauBelow, 0.0);
    settled->setChecked(true);
    QCOMPARE(panel->settings().plateauBelow, 0.01);
    FitSettings own = paper;
    own.plateauBelow = 0.003;
    panel->setSettings(own);
    QVERIFY(settled->isChecked());
    QCOMPARE(panel->settings().plateauBelow, 0.003);
  }

  // With a fitted map, dropping an image file on the viewer applies it as the texture and shows
  // the re-textured frame: the garment changes, the background stays exactly as it was.
  void droppingATextureAppliesIt() {
    ui::MainWindow window;
    QCOMPARE(window.openClip(clipPath()), QString());
    const QImage plain = window.viewer()->image();
    FitSettings quick = FitSettings::named("preview");
    quick.iterations = 40;
    runFit(*window.clip(), quick, window.fitResultFolder().toStdString(), false, nullptr);
    QMimeData data;
    data.setUrls({QUrl::fromLocalFile(WEFT_TEXTURE_SHELF "/checks.png")});
    QDragEnterEvent enter(QPoint(10, 10), Qt::CopyAction, &data, Qt::LeftButton, Qt::NoModifier);
    QCoreApplication::sendEvent(window.viewer(), &enter);
    QDropEvent drop(QPointF(10, 10), Qt::CopyAction, &data, Qt::LeftButton, Qt::NoModifier);
    QCoreApplication::sendEvent(window.viewer(), &drop);
    QCOMPARE(window.layer(), QString("retextured"));
    QCOMPARE(window.texturePanel()->placement().file,
             std::string(WEFT_TEXTURE_SHELF "/checks.png"));
    QTRY_VERIFY_WITH_TIMEOUT(!window.presenter()->textureLoading(), 20000);
    const QImage textured = window.viewer()->image();
    QCOMPARE(textured.pixel(0, 0), plain.pixel(0, 0));  // background
    int changed = 0;
    for (int y = 16; y < 32; ++y)
      for (int x = 24; x < 40; ++x) changed += textured.pixel(x, y) != plain.pixel(x, y);
    QVERIFY2(changed > 200, qPrintable(QString::number(changed)));
    // The offscreen platform has no OpenGL: the layer is the CPU render itself, and the window says
    // so.
    QVERIFY2(window.previewBackend().startsWith("CPU ("), qPrintable(window.previewBackend()));
    const auto colors = ColorConfig::load();
    const std::filesystem::path result = window.fitResultFolder().toStdString();
    RenderSettings settings;
    settings.texture = window.texturePanel()->placement();
    const auto shading = clipShading(*window.clip(), *colors, result / "uv", settings, nullptr);
    const ClipFrame in(*window.clip(), *colors, result / "uv", 0, true, shading->needsNormals());
    const FabricTexture texture(settings.texture, *colors, result / "cache");
    Image cpu = renderFrame(*window.clip(), *colors, in, *shading, texture, settings,
                            renderGrain(*window.clip(), settings));
    colors->toDisplay(cpu, window.clip()->settings().colorSpace);
    QCOMPARE(textured, ui::toQImage(cpu));

    // The light's colour from the plate: the project says so and the layer is that render.
    QComboBox* light = window.texturePanel()->lightColor();
    light->setCurrentIndex(light->findData("plate"));
    QCOMPARE(window.currentProject().render.shadingColor, ShadingColor::Plate);
    settings.shadingColor = ShadingColor::Plate;
    const auto tinted = clipShading(*window.clip(), *colors, result / "uv", settings, nullptr);
    Image plate = renderFrame(*window.clip(), *colors, in, *tinted, texture, settings,
                              renderGrain(*window.clip(), settings));
    colors->toDisplay(plate, window.clip()->settings().colorSpace);
    QVERIFY(ui::toQImage(plate) != textured);
    QTRY_COMPARE(window.viewer()->image(), ui::toQImage(plate));
    // Motion blur and no grain: the project says so and the layer is that render.
    window.texturePanel()->grain()->setChecked(false);
    window.texturePanel()->shutter()->setValue(360);
    QCOMPARE(window.currentProject().render.shutterAngle, 360.0);
    QVERIFY(!window.currentProject().render.grain);
    settings.grain = false;
    settings.shutterAngle = 360;
    const ClipFrame moving(*window.clip(), *colors, result / "uv", 0, true, tinted->needsNormals(),
                           true);
    Image blurred = renderFrame(*window.clip(), *colors, moving, *tinted, texture, settings, {});
    colors->toDisplay(blurred, window.clip()->settings().colorSpace);
    QVERIFY(ui::toQImage(blurred) != ui::toQImage(plate));
    QTRY_COMPARE(window.viewer()->image(), ui::toQImage(blurred));
    // Below full opacity the layer is the render blended over the frame, in the clip's encoding.
    window.presenter()->setOpacity(40);
    const float opacity = 40 / 100.0f;
    Image blended = renderFrame(*window.clip(), *colors, moving, *tinted, texture, settings, {});
    for (size_t p = 0; p < blended.pixels.size(); ++p)
      blended.pixels[p] = opacity * blended.pixels[p] + (1 - opacity) * moving.stored.pixels[p];
    colors->toDisplay(blended, window.clip()->settings().colorSpace);
    QVERIFY(ui::toQImage(blended) != ui::toQImage(blurred));
    QTRY_COMPARE(window.viewer()->image(), ui::toQImage(blended));
    window.presenter()->setOpacity(100);
    // A new clip starts grey, grained and sharp again.
    QCOMPARE(window.openClip(clipPath()), QString());
    QCOMPARE(window.currentProject().render.shadingColor, ShadingColor::Grey);
    QCOMPARE(window.currentProject().render.shutterAngle, 0.0);
    QVERIFY(window.currentProject().render.grain);
  }

  // A config that cannot be used says why in full, long path and all, inside the dialog.
  void aRefusedConfigSaysWhyInFull() {
    const std::filesystem::path folder =
        dir_.path() / "a-rather-long-folder-name-for-the-studio-config";
    std::filesystem::create_directories(folder);
    writeTextAtomically(folder / "broken.ocio",
                        "ocio_profile_version: 2\nroles:\n  default: nothere\n");
    ui::Preferences broken;
    broken.ocioConfig = QString::fromStdString((folder / "broken.ocio").string());
    ui::PreferencesDialog dialog(ui::Preferences{});
    dialog.show();
    QVERIFY(QTest::qWaitForWindowExposed(&dialog));
    auto* line = dialog.findChild<QLineEdit*>();
    line->setText(broken.ocioConfig);
    emit line->editingFinished();
    const QLabel* status = dialog.findChild<QLabel*>("status");
    QTRY_VERIFY(status->text().contains("broken.ocio"));
    QVERIFY2(status->text().contains("'default' role"), qPrintable(status->text()));
    // Every line of it inside the dialog, none cut off at its edge.
    QTRY_VERIFY(status->height() >= status->heightForWidth(status->width()));
    QVERIFY(status->geometry().bottom() < dialog.height());
    QVERIFY(status->geometry().right() < dialog.width());
    // And no display or view of the config before is left on offer.
    QCOMPARE(dialog.display()->count(), 1);
    QCOMPARE(dialog.view()->count(), 1);
  }

  // A thumbnail dragged from the shelf onto the viewer applies its texture.
  void aShelfThumbnailDragsOntoTheGarment() {
    ui::MainWindow window;
    QCOMPARE(window.openClip(clipPath()), QString());
    QListWidget* shelf = window.texturePanel()->shelf();
    QVERIFY(shelf->count() >= 2);
    const QModelIndex second = shelf->model()->index(1, 0);
    std::unique_ptr<QMimeData> data(shelf->model()->mimeData({second}));
    QVERIFY(data && data->hasUrls());
    QDragEnterEvent enter(QPoint(10, 10), Qt::CopyAction, data.get(), Qt::LeftButton,
                          Qt::NoModifier);
    QCoreApplication::sendEvent(window.viewer(), &enter);
    QDropEvent drop(QPointF(10, 10), Qt::CopyAction, data.get(), Qt::LeftButton, Qt::NoModifier);
    QCoreApplication::sendEvent(window.viewer(), &drop);
    QCOMPARE(QString::fromStdString(window.texturePanel()->placement().file),
             second.data(Qt::UserRole).toString());
  }

  // The Place tool's handles: dragging inside the ring moves the pattern with the cursor, the
  // square on the ring scales it, the ring turns it.
  void placementHandlesMoveTurnAndScaleTheTexture() {
    ui::MainWindow window;
    window.resize(900, 700);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QCOMPARE(window.openClip(clipPath()), QString());
    FitSettings quick = FitSettings::named("preview");
    quick.iterations = 40;
    runFit(*window.clip(), quick, window.fitResultFolder().toStdString(), false, nullptr);
    window.texturePanel()->applyTexture(WEFT_TEXTURE_SHELF "/checks.png");
    QTRY_VERIFY_WITH_TIMEOUT(!window.presenter()->textureLoading(), 20000);
    QAction* place = nullptr;
    for (QAction* a : window.findChildren<QAction*>())
      if (a->text() == "Place") place = a;
    QVERIFY(place);
    place->setChecked(true);
    ui::ClipViewer* viewer = window.viewer();
    QVERIFY(viewer->placementHandlesVisible());
    QSignalSpy dragged(viewer, &ui::ClipViewer::placementDragged);
    const TexturePlacement before = window.texturePanel()->placement();
    // The handles sit at the garment's centre; drag from there.
    const QImage shown = viewer->image();
    const QPointF centre = viewer->handleCentre();
    const double r = viewer->handleRadius();
    QVERIFY(r > 2);
    QTest::mousePress(viewer, Qt::LeftButton, Qt::NoModifier, widgetPoint(viewer, centre));
    QTest::mouseMove(viewer, widgetPoint(viewer, centre + QPointF(3, 0)));
    QTest::mouseRelease(viewer, Qt::LeftButton, Qt::NoModifier,
                        widgetPoint(viewer, centre + QPointF(3, 0)));
    QVERIFY(dragged.count() >= 1);
    QCOMPARE(dragged.first().at(0).toString(), QString("move"));
    const TexturePlacement moved = window.texturePanel()->placement();
    QVERIFY(moved.offsetU != before.offsetU || moved.offsetV != before.offsetV);
    QCOMPARE(moved.cmPerRepeat, before.cmPerRepeat);
    QVERIFY(viewer->image() != shown);
    // The square on the ring (at the rotation's angle, 0: to the right), dragged outwards.
    const QPointF knob = centre + QPointF(r, 0);
    QTest::mousePress(viewer, Qt::LeftButton, Qt::NoModifier, widgetPoint(viewer, knob));
    QTest::mouseMove(viewer, widgetPoint(viewer, knob + QPointF(r, 0)));
    QTest::mouseRelease(viewer, Qt::LeftButton, Qt::NoModifier,
                        widgetPoint(viewer, knob + QPointF(r, 0)));
    QCOMPARE(dragged.last().at(0).toString(), QString("scale"));
    const TexturePlacement scaled = window.texturePanel()->placement();
    QVERIFY2(std::abs(scaled.cmPerRepeat / moved.cmPerRepeat - 2.0) < 0.15,
             qPrintable(QString::number(scaled.cmPerRepeat)));
    // The ring's bottom, dragged a quarter turn to its left: clockwise on screen.
    const QPointF bottom = centre + QPointF(0, r);
    QTest::mousePress(viewer, Qt::LeftButton, Qt::NoModifier, widgetPoint(viewer, bottom));
    QTest::mouseMove(viewer, widgetPoint(viewer, centre + QPointF(-r * 0.7071, r * 0.7071)));
    QTest::mouseMove(viewer, widgetPoint(viewer, centre + QPointF(-r, 0)));
    QTest::mouseRelease(viewer, Qt::LeftButton, Qt::NoModifier,
                        widgetPoint(viewer, centre + QPointF(-r, 0)));
    QCOMPARE(dragged.last().at(0).toString(), QString("rotate"));
    QVERIFY2(std::abs(std::abs(window.texturePanel()->placement().rotationDegrees) - 90) < 12,
             qPrintable(QString::number(window.texturePanel()->placement().rotationDegrees)));
  }

  // Painting with the brush (B) changes the mask file; Ctrl+Z restores it, Ctrl+Shift+Z redoes.
  void paintingChangesTheMaskAndUndoRestoresIt() {
    test::writeFoldClip(dir_.path() / "paint", {});
    const std::filesystem::path folder = dir_.path() / "paint";
    ui::MainWindow window;
    window.resize(900, 700);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QCOMPARE(window.openClip(QString::fromStdString(folder.string())), QString());
    const Image before = Clip::open(folder).mask(0);
    // A background corner of the picture, where the mask is 0.
    QCOMPARE(before.at(4, 4), 0.0f);
    QTest::keyClick(&window, Qt::Key_B);
    QCOMPARE(window.layer(), QString("mask"));
    ui::ClipViewer* viewer = window.viewer();
    QTest::mousePress(viewer, Qt::LeftButton, Qt::NoModifier, widgetPoint(viewer, 4, 4));
    QTest::mouseMove(viewer, widgetPoint(viewer, 10, 4));
    QTest::mouseRelease(viewer, Qt::LeftButton, Qt::NoModifier, widgetPoint(viewer, 10, 4));
    QCOMPARE(Clip::open(folder).mask(0).at(4, 4), 1.0f);
    QCOMPARE(Clip::open(folder).mask(0).at(8, 4), 1.0f);
    QTest::keyClick(&window, Qt::Key_Z, Qt::ControlModifier);
    QCOMPARE(Clip::open(folder).mask(0).pixels, before.pixels);
    QTest::keyClick(&window, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
    QCOMPARE(Clip::open(folder).mask(0).at(4, 4), 1.0f);
    // Redo holds each of its keys once (a key registered twice is ambiguous and does nothing,
    // which the offscreen platform's own Redo keys would not show).
    int redoActions = 0;
    for (QAction* action : window.findChildren<QAction*>()) {
      const QList<QKeySequence> keys = action->shortcuts();
      if (!keys.contains(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z))) continue;
      ++redoActions;
      for (const QKeySequence& key : QKeySequence::keyBindings(QKeySequence::Redo))
        QCOMPARE(keys.count(key), 1);
      QCOMPARE(keys.count(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z)), 1);
    }
    QCOMPARE(redoActions, 1);
    QTest::keyClick(&window, Qt::Key_E);  // the eraser takes it away again
    QTest::mousePress(viewer, Qt::LeftButton, Qt::NoModifier, widgetPoint(viewer, 4, 4));
    QTest::mouseRelease(viewer, Qt::LeftButton, Qt::NoModifier, widgetPoint(viewer, 4, 4));
    QCOMPARE(Clip::open(folder).mask(0).at(4, 4), 0.0f);
  }

  // Paint ▸ Holdout: the same brush paints holdout/ (a new layer here) and leaves the mask alone.
  void paintingTheHoldoutLeavesTheMaskAlone() {
    test::writeFoldClip(dir_.path() / "holdout", {});
    const std::filesystem::path folder = dir_.path() / "holdout";
    ui::MainWindow window;
    window.resize(900, 700);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QCOMPARE(window.openClip(QString::fromStdString(folder.string())), QString());
    const Image mask = Clip::open(folder).mask(0);
    auto* layer = window.findChild<QComboBox*>("maskLayer");
    QVERIFY(layer);
    layer->setCurrentIndex(1);
    QTest::keyClick(&window, Qt::Key_B);
    QCOMPARE(window.layer(), QString("holdout"));
    ui::ClipViewer* viewer = window.viewer();
    QTest::mousePress(viewer, Qt::LeftButton, Qt::NoModifier, widgetPoint(viewer, 30, 24));
    QTest::mouseMove(viewer, widgetPoint(viewer, 36, 24));
    QTest::mouseRelease(viewer, Qt::LeftButton, Qt::NoModifier, widgetPoint(viewer, 36, 24));
    const Clip painted = Clip::open(folder);
    QVERIFY(painted.has(ClipLayer::Holdout, 0));
    QCOMPARE(painted.holdout(0).at(33, 24), 1.0f);
    QCOMPARE(painted.holdout(0).at(4, 4), 0.0f);
    QCOMPARE(painted.mask(0).pixels, mask.pixels);
    window.maskEditor()->undoStack()->undo();
    QCOMPARE(Clip::open(folder).holdout(0).at(33, 24), 0.0f);
  }

  // The box tool (G) lets GrabCut find the garment inside a dragged box, undoably; Propagate
  // carries the edited frame's mask to the others, leaving the keyframe as it is.
  void grabCutBoxAndPropagation() {
    test::writeFoldClip(dir_.path() / "grabcut", {});
    const std::filesystem::path folder = dir_.path() / "grabcut";
    std::filesystem::remove_all(folder / "masks");  // no masks yet: the artist makes them
    ui::MainWindow window;
    window.resize(900, 700);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QCOMPARE(window.openClip(QString::fromStdString(folder.string())), QString());
    window.setMaskTool("box");
    ui::ClipViewer* viewer = window.viewer();
    const QImage before = viewer->image();
    // Around the cloth (an ellipse on grey), leaving a grey border outside the box.
    QTest::mousePress(viewer, Qt::LeftButton, Qt::NoModifier, widgetPoint(viewer, 3, 2));
    QTest::mouseMove(viewer, widgetPoint(viewer, 40, 30));
    QTest::mouseMove(viewer, widgetPoint(viewer, 61, 46));
    QTest::mouseRelease(viewer, Qt::LeftButton, Qt::NoModifier, widgetPoint(viewer, 61, 46));
    const Image boxed = Clip::open(folder).mask(0);
    int inside = 0, outside = 0;
    for (int y = 0; y < boxed.height; ++y)
      for (int x = 0; x < boxed.width; ++x) {
        const bool inBox = x >= 3 && x < 61 && y >= 2 && y < 46;
        (inBox ? inside : outside) += boxed.at(x, y) >= 0.5f;
      }
    QVERIFY2(inside > 200, qPrintable(QString::number(inside)));
    QCOMPARE(outside, 0);
    QVERIFY(viewer->image() != before);
    window.maskEditor()->undoStack()->undo();
    const Image undone = Clip::open(folder).mask(0);
    QCOMPARE(*std::max_element(undone.pixels.begin(), undone.pixels.end()), 0.0f);
    window.maskEditor()->undoStack()->redo();
    ui::JobRunner* job = window.propagateMasks(true);
    QVERIFY(job);
    QSignalSpy done(job, &ui::JobRunner::finished);
    QVERIFY(done.wait(60000));
    const Clip after = Clip::open(folder);
    QCOMPARE(after.layerCount(ClipLayer::Mask), 3);
    QCOMPARE(after.mask(0).pixels, boxed.pixels);
    int carried = 0;
    for (float m : after.mask(2).pixels) carried += m >= 0.5f;
    QVERIFY2(carried > inside / 2, qPrintable(QString::number(carried)));
  }

  // Paint ▸ Holdout from motion needs a fit; after one it fills the holdout layer of every frame in
  // the background and shows it.
  void theHoldoutFromMotionFollowsAFit() {
    const std::filesystem::path folder = dir_.path() / "motion";
    test::writeFoldClip(folder, {});
    ui::MainWindow window;
    QCOMPARE(window.openClip(QString::fromStdString(folder.string())), QString());
    QTimer::singleShot(0, [] {
      if (QWidget* box = QApplication::activeModalWidget()) QTest::keyClick(box, Qt::Key_Enter);
    });
    QVERIFY(!window.jobs()->holdoutFromMotion(true));  // no fit yet: it explains instead
    FitSettings quick = FitSettings::named("local-global");
    runFit(*window.clip(), quick, window.fitResultFolder().toStdString(), false, nullptr);
    ui::JobRunner* job = window.jobs()->holdoutFromMotion(true);
    QVERIFY(job);
    QSignalSpy done(job, &ui::JobRunner::finished);
    QVERIFY(done.wait(60000));
    QCOMPARE(Clip::open(folder).layerCount(ClipLayer::Holdout), 3);
    QCOMPARE(window.layer(), QString("holdout"));
  }

  // A user's TorchScript normal estimator runs from Clip ▸ Estimate…, in the background, into the
  // clip; the convention check's findings are shown.
  void aNormalModelRunsFromTheWindow() {
    test::writeFoldClip(dir_.path() / "estimate", {});
    const std::filesystem::path folder = dir_.path() / "estimate";
    std::filesystem::remove_all(folder / "normals");
    // Flat grey frames: the tiny model's colours-as-normals then have a length (and face away,
    // which the convention check reports).
    for (int t = 0; t < 3; ++t)
      writeImage(folder / "frames" / (std::string("00000") + char('0' + t) + ".png"),
                 Image::make(64, 48, 3, 0.3f), PixelType::UInt8);
    test::writeTinyNormalModel(dir_.path() / "estimator.pt");
    ui::MainWindow window;
    QCOMPARE(window.openClip(QString::fromStdString(folder.string())), QString());
    QCOMPARE(window.clip()->layerCount(ClipLayer::Normals), 0);
    ui::EstimateDialog* dialog = window.openEstimateDialog();
    QVERIFY(dialog);
    QCOMPARE(dialog->settings().device, window.fitPanel()->settings().device);
    dialog->model("normals")->setCurrentText(
        QString::fromStdString((dir_.path() / "estimator.pt").string()));
    QSignalSpy done(dialog->runner(), &ui::JobRunner::finished);
    dialog->runButton()->click();
    QVERIFY(done.wait(60000));
    QCOMPARE(window.clip()->layerCount(ClipLayer::Normals), 3);
    const QString findings = dialog->findings()->toPlainText();
    QVERIFY2(findings.contains("Wrote normals/") && findings.contains("Warning:"),
             qPrintable(findings));
    // A parser without labels is refused with the reason, and nothing changes.
    dialog->model("normals")->setCurrentText("");
    dialog->model("parsing")->setCurrentText(
        QString::fromStdString((dir_.path() / "estimator.pt").string()));
    QSignalSpy failed(dialog->runner(), &ui::JobRunner::failed);
    dialog->runButton()->click();
    QVERIFY(failed.wait(20000));
    QVERIFY(dialog->findings()->toPlainText().contains("needs the garment's labels"));
  }

  // Each layer keeps its own opacity: overlays start at half, the re-textured frame at full.
  void eachLayerKeepsItsOpacity() {
    ui::MainWindow window;
    QCOMPARE(window.openClip(clipPath()), QString());
    window.setLayer("mask");
    QCOMPARE(window.presenter()->opacity(), 50);
    window.presenter()->setOpacity(30);
    window.setLayer("retextured");
    QCOMPARE(window.presenter()->opacity(), 100);
    window.setLayer("mask");
    QCOMPARE(window.presenter()->opacity(), 30);
  }

  void fitAndZoom() {
    ui::MainWindow window;
    window.resize(800, 600);
    window.openClip(clipPath());
    window.viewer()->setZoom(4.0);
    QCOMPARE(window.viewer()->zoom(), 4.0);
    window.viewer()->fitToWindow();
    QVERIFY(window.viewer()->zoom() != 4.0);
  }

  // The panels scroll rather than push the window past a laptop's screen (1366x768 less a task
  // bar): the window takes the size it is given and the whole picture fits in the viewer.
  void theWindowFitsALaptopScreen() {
    ui::MainWindow window;
    window.openClip(clipPath());
    QVERIFY2(window.minimumSizeHint().height() <= 700,
             qPrintable(QString::number(window.minimumSizeHint().height())));
    window.resize(1280, 700);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QCOMPARE(window.height(), 700);
    const ui::ClipViewer* viewer = window.viewer();
    QVERIFY(viewer->zoom() * viewer->image().height() <= viewer->height() + 0.5);
  }

 private:
  // Where a point of the picture lies in the viewer widget (ClipViewer::toImage the other way).
  static QPoint widgetPoint(const ui::ClipViewer* viewer, QPointF p) {
    const QPointF origin = viewer->toImage(QPointF(0, 0));
    return QPoint(int((p.x() - origin.x()) * viewer->zoom()),
                  int((p.y() - origin.y()) * viewer->zoom()));
  }
  static QPoint widgetPoint(const ui::ClipViewer* viewer, double x, double y) {
    return widgetPoint(viewer, QPointF(x, y));
  }
  QString clipPath() const { return QString::fromStdString((dir_.path() / "clip").string()); }
  test::TempDir dir_;
};

QTEST_MAIN(MainWindowTest)
#include "MainWindowTest.moc"
