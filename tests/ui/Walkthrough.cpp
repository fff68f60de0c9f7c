// weft_walkthrough OUT_DIR: drives the real main window through the whole job on a copy of the
// bundled clip (open, fit, apply a texture, export, save the project) the way a user clicks, and
// saves a screenshot after each step into OUT_DIR. scripts/walkthrough.sh runs it under Xvfb.
#include <QApplication>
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

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  QApplication::setOrganizationName("WeftWalkthrough");
  const fs::path out = argc > 1 ? argv[1] : "walkthrough";
  fs::create_directories(out);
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
  shot(&window, out / "4-textured.png");

  weft::ui::ExportDialog* dialog = window.openExportDialog();
  if (!dialog) return 1;
  dialog->output()->setText(QString::fromStdString((clip.parent_path() / "retextured.mp4").string()));
  dialog->exportButton()->click();
  if (!waitFor(dialog->runner(), &weft::ui::JobRunner::finished, 600)) return 1;
  shot(dialog, out / "5-exported.png");
  dialog->close();

  if (!window.saveProject(QString::fromStdString((clip.parent_path() / "shot.weft").string())).isEmpty()) return 1;
  weft::ui::MainWindow reopened;
  reopened.resize(1280, 800);
  reopened.show();
  if (!reopened.openProject(QString::fromStdString((clip.parent_path() / "shot.weft").string())).isEmpty()) return 1;
  shot(&reopened, out / "6-reopened.png");
  return 0;
}
