// weft-bench-gui: how responsive the window stays while a fit runs. Opens a copy of the bundled
// clip in the real main window (offscreen), starts a fit from the Fit panel and, while it runs,
// measures how late a 10 ms timer fires on the event loop (the delay any click or repaint would
// see), and writes the table into docs/benchmarks.md.
//
// usage: weft-bench-gui [--docs DIR] [--clip DIR] [--iters N] [--commit HASH]
#include <QApplication>
#include <QElapsedTimer>
#include <QPushButton>
#include <QSpinBox>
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
#include "MainWindow.h"
#include "common/LargeBuffers.h"
#include "common/SingleThreadedMath.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  weft::restartWithSingleThreadedMath(argv);
  weft::reuseLargeBuffers();
  qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  const weft::cli::Arguments args = weft::cli::parseOrExit(
      argc, argv,
      {"weft-bench-gui",
       {"weft-bench-gui [OPTIONS]"},
       "The GUI's event-loop lateness while a fit, playback and scrubbing run.",
       {{"docs", "DIR", "where benchmarks.md is (default docs)"},
        {"clip", "CLIP", "the clip (default the bundled clip)"},
        {"iters", "N", "fit steps (default 300)"},
        {"commit", "ID", "the commit the table is for"}},
       nullptr});
  const fs::path docs = args.value("docs", "docs"), clip = args.value("clip", WEFT_DEFAULT_CLIP);
  const std::string commit = args.value("commit", "unknown");
  const int iters = static_cast<int>(args.number("iters", 300));
  const fs::path work = fs::temp_directory_path() / "weft-bench-gui";
  fs::remove_all(work);
  fs::copy(clip, work, fs::copy_options::recursive);

  weft::ui::MainWindow window;
  window.show();
  if (!window.openClip(QString::fromStdString(work.string())).isEmpty()) return 1;
  weft::ui::FitPanel* panel = window.fitPanel();
  panel->stepsBox()->setValue(iters);

  std::vector<double> lateness;  // ms past the 10 ms interval
  QElapsedTimer clock;
  QTimer probe;
  probe.setInterval(10);
  QObject::connect(&probe, &QTimer::timeout, [&] {
    const double elapsed = clock.nsecsElapsed() / 1e6;
    lateness.push_back(std::max(0.0, elapsed - 10.0));
    clock.restart();
  });
  QElapsedTimer wall;
  QObject::connect(panel->controller(), &weft::ui::FitController::finished, &app,
                   &QApplication::quit);
  QObject::connect(panel->controller(), &weft::ui::FitController::failed, &app,
                   [&] { app.exit(1); });
  QTimer::singleShot(0, [&] {
    wall.start();
    clock.start();
    probe.start();
    panel->startButton()->click();
  });
  if (app.exec() != 0) return 1;
  const double seconds = wall.elapsed() / 1000.0;
  std::sort(lateness.begin(), lateness.end());
  double mean = 0;
  for (double v : lateness) mean += v;
  mean /= std::max<size_t>(1, lateness.size());
  const double p99 = lateness.empty() ? 0 : lateness[lateness.size() * 99 / 100];
  const double worst = lateness.empty() ? 0 : lateness.back();
  char row[300];
  std::snprintf(row, sizeof row, "| %d | %.1f | %zu | %.1f | %.1f | %.1f |\n", iters, seconds,
                lateness.size(), mean, p99, worst);
  std::ostringstream section;
  section << "## The window while a fit runs\n\n"
          << "Written by `weft-bench-gui` (`scripts/benchmark.sh gui`) at commit `" << commit
          << "` on " << weft::bench::machineDescription()
          << ". The real main window (offscreen platform) with a copy of the bundled clip; the Fit "
             "panel's Start "
             "runs the Standard preset on its worker thread (one thread of math) while a 10 ms "
             "timer on the "
             "event loop records how late it fires: the delay a click, a scrub or a repaint would "
             "see, with the "
             "progress bar, the loss chart and the live UV grid (drawn from the map being fitted "
             "every 3 s) updating. "
             "Target: under 50 ms.\n\n"
          << "| steps | wall s | timer ticks | mean late ms | 99th percentile ms | worst ms |\n"
          << "|---|---|---|---|---|---|\n"
          << row;
  weft::bench::writeSection(docs / "benchmarks.md", "gui", section.str());
  std::fputs(row, stdout);
  return 0;
}
