// weft-bench-gui: how responsive the window stays while it works. Opens a copy of the bundled
// clip in the real main window (offscreen, or on the display with --gpu), starts a fit from the
// Fit panel and, once it has finished, drops a 12000 px texture onto the viewer; while each runs
// it measures how late a 10 ms timer fires on the event loop (the delay any click or repaint would
// see). Then it drops a second such texture and closes the window while its MIP levels are made,
// timing how long the close waits for the worker to stop. Writes the table into
// docs/benchmarks.md (the --gpu run its own section).
//
// usage: weft-bench-gui [--docs DIR] [--clip DIR] [--iters N] [--texture-size PX] [--gpu]
//                       [--commit HASH]
#include <QApplication>
#include <QElapsedTimer>
#include <QPushButton>
#include <QSpinBox>
#include <QStatusBar>
#include <QTimer>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <vector>

#include "BenchReport.h"
#include "CommandTable.h"
#include "FitController.h"
#include "FitPanel.h"
#include "FramePresenter.h"
#include "MainWindow.h"
#include "ProjectDocument.h"
#include "common/LargeBuffers.h"
#include "common/SingleThreadedMath.h"
#include "io/ImageIO.h"

namespace fs = std::filesystem;

namespace {

// How late a 10 ms timer fires while it runs: each tick's delay past its interval.
class LatenessProbe {
 public:
  LatenessProbe() {
    timer_.setInterval(10);
    QObject::connect(&timer_, &QTimer::timeout, [this] {
      late_.push_back(std::max(0.0, clock_.nsecsElapsed() / 1e6 - 10.0));
      clock_.restart();
    });
  }
  void start() {
    late_.clear();
    wall_.start();
    clock_.start();
    timer_.start();
  }
  //! Stops and gives the table's row: what, wall s, ticks, mean, 99th percentile, worst.
  std::string stop(const std::string& what) {
    timer_.stop();
    const double seconds = wall_.elapsed() / 1000.0;
    std::sort(late_.begin(), late_.end());
    double mean = 0;
    for (double v : late_) mean += v;
    mean /= std::max<size_t>(1, late_.size());
    const double p99 = late_.empty() ? 0 : late_[late_.size() * 99 / 100];
    const double worst = late_.empty() ? 0 : late_.back();
    char row[300];
    std::snprintf(row, sizeof row, "| %s | %.1f | %zu | %.1f | %.1f | %.1f |\n", what.c_str(),
                  seconds, late_.size(), mean, p99, worst);
    return row;
  }

 private:
  QTimer timer_;
  QElapsedTimer clock_, wall_;
  std::vector<double> late_;
};

// A woven-looking RGB test image of side `size` (8 bits a channel), written as PNG; `shift`
// makes another image of the same kind.
void writeLargeTexture(const fs::path& file, int size, int shift) {
  weft::Image image = weft::Image::make(size, size, 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const bool warp = ((x / 24) + (y / 8) + shift) % 2 == 0;
      image.at(x, y, 0) = warp ? 0.8f : 0.2f;
      image.at(x, y, 1) = 0.3f + 0.4f * float((x * 7 + y * 3) % 97) / 97.0f;
      image.at(x, y, 2) = warp ? 0.25f : 0.7f;
    }
  weft::writeImage(file, image, weft::PixelType::UInt8);
}

}  // namespace

int main(int argc, char** argv) {
  weft::restartWithSingleThreadedMath(argv);
  weft::reuseLargeBuffers();
  const bool gpu = std::any_of(argv + 1, argv + argc,
                               [](const char* a) { return std::strcmp(a, "--gpu") == 0; });
  if (!gpu) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  const weft::cli::Arguments args = weft::cli::parseOrExit(
      argc, argv,
      {"weft-bench-gui",
       {"weft-bench-gui [OPTIONS]"},
       "The GUI's event-loop lateness while a fit runs and while a large texture loads.",
       {{"docs", "DIR", "where benchmarks.md is (default docs)"},
        {"clip", "CLIP", "the clip (default the bundled clip)"},
        {"iters", "N", "fit steps (default 300)"},
        {"texture-size", "PX", "side of the dropped texture (default 12000)"},
        {"gpu", "", "on the display, with the GPU preview (run under xvfb-run for Mesa's)"},
        {"commit", "ID", "the commit the table is for"}},
       nullptr});
  const fs::path docs = args.value("docs", "docs"), clip = args.value("clip", WEFT_DEFAULT_CLIP);
  const std::string commit = args.value("commit", "unknown");
  const int iters = static_cast<int>(args.number("iters", 300));
  const fs::path work = fs::temp_directory_path() / "weft-bench-gui";
  fs::remove_all(work);
  fs::copy(clip, work, fs::copy_options::recursive);

  const int textureSize = static_cast<int>(args.number("texture-size", 12000));
  const fs::path texture = fs::temp_directory_path() / "weft-bench-gui-texture.png";
  const fs::path second = fs::temp_directory_path() / "weft-bench-gui-texture-2.png";
  std::printf("writing two %d px textures...\n", textureSize);
  writeLargeTexture(texture, textureSize, 0);
  writeLargeTexture(second, textureSize, 1);

  weft::ui::MainWindow window;
  window.show();
  if (!window.openClip(QString::fromStdString(work.string())).isEmpty()) return 1;
  weft::ui::FitPanel* panel = window.fitPanel();
  panel->stepsBox()->setValue(iters);

  LatenessProbe probe;
  // exit(), not quit(): Qt 6's quit() closes the windows, and this one would ask to save.
  QObject::connect(panel->controller(), &weft::ui::FitController::finished, &app,
                   [&] { app.exit(0); });
  QObject::connect(panel->controller(), &weft::ui::FitController::failed, &app,
                   [&] { app.exit(1); });
  QTimer::singleShot(0, [&] {
    probe.start();
    panel->startButton()->click();
  });
  if (app.exec() != 0) return 1;
  const std::string fitRow = probe.stop("fit, " + std::to_string(iters) + " steps");
  std::fputs(fitRow.c_str(), stdout);

  // The texture dropped onto the viewer: read, converted and MIP-mapped on a worker thread while
  // the viewer shows the bare frame; done half a second after it is loaded (the re-textured frame
  // drawn).
  QTimer poll;
  poll.setInterval(20);
  // Loaded: measured on for half a second more, so that the drawing it set off counts too.
  QObject::connect(&poll, &QTimer::timeout, [&] {
    if (window.presenter()->textureLoading()) return;
    poll.stop();
    QTimer::singleShot(500, &app, [&] { app.exit(0); });
  });
  QTimer::singleShot(0, [&] {
    probe.start();
    window.openDropped(QString::fromStdString(texture.string()));
    poll.start();
  });
  app.exec();
  const std::string textureRow =
      probe.stop("a " + std::to_string(textureSize) + " px PNG texture dropped");
  std::fputs(textureRow.c_str(), stdout);
  const QString status = window.statusBar()->currentMessage();
  std::printf("status: %s\n", status.toUtf8().constData());
  if (!status.contains(QString::number(textureSize))) return 1;  // it must have been drawn

  const QString preview = window.presenter()->backend();
  if (gpu != preview.startsWith("GPU")) {
    std::printf("the preview is %s\n", preview.toUtf8().constData());
    return 1;
  }

  // The second texture, and the window closed once its MIP levels are being made: the close
  // cancels the load and waits for its worker to stop.
  QString lastStatus;
  QObject::connect(window.statusBar(), &QStatusBar::messageChanged,
                   [&](const QString& m) { lastStatus = m; });
  QTimer mipping;
  mipping.setInterval(20);
  QObject::connect(&mipping, &QTimer::timeout, [&] {
    if (lastStatus.contains("MIP level 1")) app.exit(0);
  });
  QTimer::singleShot(0, [&] {
    window.openDropped(QString::fromStdString(second.string()));
    mipping.start();
  });
  app.exec();
  mipping.stop();
  window.document()->markClean(window.currentProject());  // so that the close asks nothing
  QElapsedTimer closing;
  closing.start();
  const bool closed = window.close();
  const double closeSeconds = closing.elapsed() / 1000.0;
  QCoreApplication::processEvents();  // the loader's end is signalled through the event loop
  std::printf("closed while MIP-mapping in %.2f s\n", closeSeconds);
  if (!closed || window.presenter()->textureLoading()) return 1;
  char closeRow[200];
  std::snprintf(closeRow, sizeof closeRow,
                "| the window closed while a %d px texture is MIP-mapped | %.2f | | | | |\n",
                textureSize, closeSeconds);

  std::ostringstream section;
  section << (gpu ? "## The window while it works, with the GPU preview\n\n"
                  : "## The window while it works\n\n")
          << "Written by `weft-bench-gui` (`scripts/benchmark.sh gui`) at commit `" << commit
          << "` on " << weft::bench::machineDescription() << ". The real main window ("
          << (gpu ? "on the display, the re-textured layer drawn by the GPU preview: " +
                        preview.toStdString()
                  : std::string("offscreen platform, so the re-textured layer is the CPU render"))
          << ") with a copy of the bundled clip. A 10 ms timer on the event loop records "
             "how late it fires: the delay a click, a scrub or a repaint would see. First the Fit "
             "panel's Start runs the Standard preset on its worker thread (one thread of math), "
             "with the progress bar, the loss chart and the live UV grid (drawn from the map "
             "being fitted every 3 s) updating; then a "
          << textureSize << " x " << textureSize
          << " PNG is dropped onto the viewer and read, converted and MIP-mapped on a worker "
             "thread until the re-textured frame is drawn with it. Last, a second such texture "
             "is dropped and the window closed while its MIP levels are made: the wall time is "
             "how long the close waits for the load to stop. Targets: under 50 ms while a fit "
             "runs, worst under 100 ms while a large texture loads.\n\n"
          << "| while | wall s | timer ticks | mean late ms | 99th percentile ms | worst ms |\n"
          << "|---|---|---|---|---|---|\n"
          << fitRow << textureRow << closeRow;
  weft::bench::writeSection(docs / "benchmarks.md", gpu ? "gui-gpu" : "gui", section.str());
  return 0;
}
