// weft_walkthrough OUT_DIR: drives the real main window through the whole job on a copy of the
// bundled clip (open, fit, apply a texture with the on-canvas handles, export a video and a
// sequence, save the project) the way a user clicks, and saves a screenshot after each step into
// OUT_DIR. weft_walkthrough --reopen OUT_DIR: a fresh start that opens the saved project and
// exports the sequence again. scripts/walkthrough.sh runs both under Xvfb and compares the frames.
#include <QAction>
#include <QApplication>
#include <QDoubleSpinBox>
#include <QEventLoop>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>
#include <QTimer>
#include <cstdio>
#include <filesystem>

#include "ExportDialog.h"
#include "FitController.h"
#include "FitPanel.h"
#include "JobRunner.h"
#include "MainWindow.h"
#include "TexturePanel.h"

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
  return 0;
}
