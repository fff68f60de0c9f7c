// weft_walkthrough OUT_DIR: drives the real main window through the whole job on a copy of the
// bundled clip (open, fit, apply a texture with the on-canvas handles, export a video and a
// sequence, save the project) the way a user clicks, then the path of real footage (a split-screen
// video with frames only: its question about the unsaved project, one panel made into a clip, a
// Box mask propagated, flat normals, fit, texture, export) and back to the project; it saves a
// screenshot after each step into OUT_DIR. weft_walkthrough --reopen OUT_DIR: a fresh start that
// opens the saved project and exports the sequence again. scripts/walkthrough.sh runs both under
// Xvfb and compares the frames.
#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QEventLoop>
#include <QLineEdit>
#include <QMessageBox>
#include <QPushButton>
#include <QSpinBox>
#include <QTimer>
#include <cstdio>
#include <filesystem>

#include "ClipJobs.h"
#include "ExportDialog.h"
#include "FitController.h"
#include "FitPanel.h"
#include "FootageDialog.h"
#include "FramePresenter.h"
#include "JobRunner.h"
#include "MainWindow.h"
#include "MaskEditor.h"
#include "TexturePanel.h"
#include "Timeline.h"
#include "clip/Clip.h"
#include "io/VideoWriter.h"

namespace fs = std::filesystem;

namespace {
// Runs the event loop until `signal` fires (or `seconds` pass).
template <typename Sender, typename Signal>
bool waitFor(Sender* sender, Signal signal, int seconds) {
  QEventLoop loop;
  QObject::connect(sender, signal, &loop, &QEventLoop::quit);
  QTimer::singleShot(seconds * 1000, &loop, [&] { loop.exit(1); });
  return loop.exec() == 0;
}

void settle(int ms) {
  QEventLoop loop;
  QTimer::singleShot(ms, &loop, &QEventLoop::quit);
  loop.exec();
}

void shot(QWidget* widget, const fs::path& file) {
  settle(300);
  widget->grab().save(QString::fromStdString(file.string()));
  std::printf("wrote %s\n", file.c_str());
}
}  // namespace

// Exports through the dialog, as a user would; false when it fails.
bool exportThroughTheDialog(weft::ui::MainWindow& window, const fs::path& output,
                            const fs::path& screenshot) {
  weft::ui::ExportDialog* dialog = window.openExportDialog();
  if (!dialog) return false;
  dialog->output()->setText(QString::fromStdString(output.string()));
  dialog->exportButton()->click();
  if (!waitFor(dialog->runner(), &weft::ui::JobRunner::finished, 600)) return false;
  if (!screenshot.empty()) shot(dialog, screenshot);
  dialog->close();
  return true;
}

// Footage as it arrives from a shoot: a 2x2 split-screen video (frames only, no masks or normals)
// with the bundled clip's frames in its top-left panel and other takes in the others. Returns the
// garment's box on frame 0 in that panel (what an artist would drag).
QRectF writeSplitScreenVideo(const fs::path& clipFolder, const fs::path& video) {
  const weft::Clip clip = weft::Clip::open(clipFolder);
  const int w = clip.width(), h = clip.height();
  weft::VideoWriter writer(video, 2 * w, 2 * h, clip.settings().fps);
  for (int t = 0; t < clip.frameCount(); ++t) {
    const weft::Image frame = clip.frame(t);
    weft::Image grid = weft::Image::make(2 * w, 2 * h, 3);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 3; ++c) {
          const float v = frame.at(x, y, c);
          grid.at(x, y, c) = v;
          grid.at(2 * w - 1 - x, y, c) = v;             // mirrored
          grid.at(x, h + y, c) = 0.6f * v;              // darker
          grid.at(2 * w - 1 - x, h + y, c) = 1.0f - v;  // inverted
        }
    writer.write(grid);
  }
  writer.close();
  const weft::Image mask = clip.mask(0);
  QRectF box;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (mask.at(x, y, 0) > 0.5f) box |= QRectF(x, y, 1, 1);
  return box.adjusted(-8, -8, 8, 8);
}

// Answers the next message box with `button` after saving a screenshot of it.
void answerNextBox(QMessageBox::StandardButton button, const fs::path& screenshot) {
  auto* poll = new QTimer(qApp);
  QObject::connect(poll, &QTimer::timeout, poll, [poll, button, screenshot] {
    auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
    if (!box || !box->isVisible()) return;
    box->grab().save(QString::fromStdString(screenshot.string()));
    std::printf("wrote %s\n", screenshot.c_str());
    box->button(button)->click();
    poll->deleteLater();
  });
  poll->start(50);
}

// The real-footage path, from a saved project with an unsaved change; false when a step fails.
bool realFootage(weft::ui::MainWindow& window, const fs::path& work, const fs::path& out) {
  const fs::path video = work / "footage/dance-grid.mp4";
  fs::create_directories(video.parent_path());
  const QRectF box = writeSplitScreenVideo(work / "clip", video);
  answerNextBox(QMessageBox::Discard, out / "8-unsaved-question.png");
  window.openDropped(QString::fromStdString(video.string()));
  auto* footage = window.findChild<weft::ui::FootageDialog*>();
  if (!footage) return false;
  footage->panel()->setCurrentIndex(footage->panel()->findText("Top-left quarter"));
  shot(footage, out / "9-footage-dialog.png");
  footage->importButton()->click();
  if (!waitFor(footage->runner(), &weft::ui::JobRunner::finished, 120)) return false;
  settle(300);
  if (!window.clip() || window.clip()->width() * 2 != 512) return false;
  shot(&window, out / "10-real-footage-checklist.png");

  // The garment's mask: a box on the first frame, GrabCut inside it, carried to the others.
  window.setMaskTool("box");
  weft::ui::MaskEditor* editor = window.maskEditor();
  editor->beginStroke(box.topLeft());
  editor->continueStroke(box.bottomRight());
  editor->endStroke();
  window.setMaskTool("none");
  weft::ui::JobRunner* propagation = window.propagateMasks(true);
  if (!propagation || !waitFor(propagation, &weft::ui::JobRunner::finished, 120)) return false;
  weft::ui::JobRunner* flat = window.jobs()->writeFlatNormals(true);
  if (!flat || !waitFor(flat, &weft::ui::JobRunner::finished, 60)) return false;
  settle(300);
  window.setLayer("mask");
  window.timeline()->setFrame(window.clip()->frameCount() / 2);
  shot(&window, out / "11-real-footage-mask.png");

  weft::ui::FitPanel* fit = window.fitPanel();
  if (!fit->startButton()->isEnabled()) return false;
  fit->startButton()->click();
  if (!waitFor(fit->controller(), &weft::ui::FitController::finished, 600)) return false;
  window.texturePanel()->applyTexture(QString(WEFT_TEXTURE_SHELF) + "/stripes.png");
  while (window.presenter()->textureLoading()) settle(50);
  shot(&window, out / "12-real-footage-textured.png");
  if (!exportThroughTheDialog(window, work / "real.mp4", {})) return false;

  // Back to the project: the real clip had no changes to ask about.
  if (!window.openProject(QString::fromStdString((work / "shot.weft").string())).isEmpty())
    return false;
  shot(&window, out / "13-back-to-the-project.png");
  return true;
}

int reopen(const fs::path& out) {
  const fs::path work = fs::temp_directory_path() / "weft-walkthrough";
  weft::ui::MainWindow window;
  window.resize(1280, 800);
  window.show();
  if (!window.openProject(QString::fromStdString((work / "shot.weft").string())).isEmpty())
    return 1;
  shot(&window, out / "7-reopened.png");
  return exportThroughTheDialog(window, work / "second/frame.####.png", {}) ? 0 : 1;
}

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  QApplication::setOrganizationName("WeftWalkthrough");
  const bool reopening = argc > 2 && std::string(argv[1]) == "--reopen";
  const fs::path out = argc > 1 ? argv[reopening ? 2 : 1] : "walkthrough";
  fs::create_directories(out);
  if (reopening) return reopen(out);
  const fs::path clip = fs::temp_directory_path() / "weft-walkthrough/clip";
  fs::remove_all(clip.parent_path());
  fs::create_directories(clip.parent_path());
  fs::copy(WEFT_DEFAULT_CLIP, clip, fs::copy_options::recursive);

  weft::ui::MainWindow window;
  window.resize(1280, 800);
  window.show();
  if (!window.openClip(QString::fromStdString(clip.string())).isEmpty()) return 1;
  shot(&window, out / "1-open.png");

  weft::ui::FitPanel* fit = window.fitPanel();
  fit->stepsBox()->setValue(400);
  fit->startButton()->click();
  settle(8000);
  shot(&window, out / "2-fitting.png");
  if (!waitFor(fit->controller(), &weft::ui::FitController::finished, 600)) return 1;
  shot(&window, out / "3-fitted.png");

  window.texturePanel()->applyTexture(QString(WEFT_TEXTURE_SHELF) + "/checks.png");
  while (window.presenter()->textureLoading()) settle(50);  // read in the background
  // The Place tool's handles over the garment; a 30 degree turn typed into the panel.
  for (QAction* action : window.findChildren<QAction*>())
    if (action->text() == "Place") action->setChecked(true);
  window.texturePanel()->findChild<QDoubleSpinBox*>("rotation")->setValue(30);
  shot(&window, out / "4-textured.png");
  window.setLayer("split");
  shot(&window, out / "5-before-after.png");
  window.setLayer("retextured");

  if (!exportThroughTheDialog(window, clip.parent_path() / "retextured.mp4",
                              out / "6-exported.png"))
    return 1;
  if (!exportThroughTheDialog(window, clip.parent_path() / "first/frame.####.png", {})) return 1;
  if (!window.saveProject(QString::fromStdString((clip.parent_path() / "shot.weft").string()))
           .isEmpty())
    return 1;
  // A change not saved: opening the footage asks about it (Discard keeps shot.weft as exported).
  window.texturePanel()->findChild<QDoubleSpinBox*>("rotation")->setValue(45);
  return realFootage(window, clip.parent_path(), out) ? 0 : 1;
}
