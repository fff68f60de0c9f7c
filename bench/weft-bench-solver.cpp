// weft-bench-solver: the solvers on analytic developable surfaces whose UV map is exact (folds,
// diagonal folds, a wrinkled tube; synth/Developable.h), a 256 px frame of each and an 82-frame
// moving clip of each, fitted as `weft-cli fit` does from the clip's exact flow, and scored by the
// evaluator against gt/uv (one pixel is one "cm" there). Rows: the flat map (the identity), the
// local/global solver, and the field solver at its automatic step count (and at ten times that on
// single frames). Then one frame's solve alone, timed on one thread from its prepared clip.
// Writes the "solver" section of docs/benchmarks.md.
//
// usage: weft-bench-solver [--docs DIR] [--work DIR] [--frames N] [--commit HASH]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "BenchReport.h"
#include "CommandTable.h"
#include "clip/Clip.h"
#include "common/Error.h"
#include "common/LargeBuffers.h"
#include "common/SingleThreadedMath.h"
#include "eval/Evaluator.h"
#include "synth/Developable.h"
#include "uvfit/FitJob.h"
#include "uvfit/Trainer.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {

// The solvers on one thread, as the tables say (the local/global preset uses every core).
FitSettings oneThread(FitSettings s) {
  s.threads = 1;
  return s;
}

using bench::fitAndScore;
using Scored = bench::ScoredFit;

std::string row(const std::string& surface, int frames, const std::string& method, const Scored& s,
                const EvalReport& flat) {
  char temporal[32] = "-", steps[32] = "-", seconds[32] = "-", line[400];
  if (!std::isnan(s.report.temporalPx))
    std::snprintf(temporal, sizeof temporal, "%.3f", s.report.temporalPx);
  if (s.steps) {
    std::snprintf(steps, sizeof steps, "%d", s.steps);
    std::snprintf(seconds, sizeof seconds, "%.1f", s.seconds);
  }
  std::snprintf(line, sizeof line, "| %s | %d | %s | %.3f | %.3f | %.4f | %.5f | %s | %s | %s |\n",
                surface.c_str(), frames, method.c_str(), s.report.uvErrorFrameCm,
                s.report.uvErrorCm, s.report.uvErrorFrameCm / flat.uvErrorFrameCm,
                s.report.geometric, temporal, steps, seconds);
  return line;
}

}  // namespace

int main(int argc, char** argv) {
  reuseLargeBuffers();
  restartWithSingleThreadedMath(argv);
  const weft::cli::Arguments args = weft::cli::parseOrExit(
      argc, argv,
      {"weft-bench-solver",
       {"weft-bench-solver [OPTIONS]"},
       "The solvers against analytic surfaces with exact UV, single frames and moving clips.",
       {{"docs", "DIR", "where benchmarks.md is (default docs)"},
        {"work", "DIR", "clips and results (default the temp folder)"},
        {"frames", "N", "frames of the moving clips (default 82)"},
        {"commit", "ID", "the commit the table is for"}},
       nullptr});
  const fs::path docs = args.value("docs", "docs"),
                 work =
                     args.value("work", (fs::temp_directory_path() / "weft-bench-solver").string());
  const int frames = args.integer("frames", 82, 2, 1000);
  const std::string commit = args.value("commit", "unknown");
  try {
    std::ostringstream table, timing;
    table << "| surface | frames | method | UV error px (frame-aligned) | UV error px "
             "(clip-aligned) | / flat map's | geometric L_geo | temporal px | steps | wall s "
             "|\n|---|---|---|---|---|---|---|---|---|---|\n";
    timing << "| surface | garment px | prepare s | build and factor s | iterations | "
              "iterations s | solve s | last change |\n|---|---|---|---|---|---|---|---|\n";
    for (const std::string& surface : developablePresets()) {
      for (const int count : {1, frames}) {
        const fs::path clipPath = work / (surface + "-" + std::to_string(count));
        if (!fs::exists(clipPath / "clip.json"))
          writeDevelopableClip(surface, count, 256, clipPath);
        const Clip clip = Clip::open(clipPath);
        Scored flat;
        flat.report = evaluate(identityUvMaps(clip), clip, "flat", nullptr);
        table << row(surface, count, "flat map", flat, flat.report);
        const fs::path results = work / "results" / (surface + "-" + std::to_string(count));
        const Scored direct = fitAndScore(clip, oneThread(FitSettings::named("local-global")),
                                          results / "local-global");
        table << row(surface, count, "local-global", direct, flat.report);
        const FitSettings field = FitSettings::named("default");
        table << row(surface, count, "default (field, automatic steps)",
                     fitAndScore(clip, field, results / "default"), flat.report);
        if (count == 1) {
          FitSettings longer = field;
          longer.iterations = 10 * field.stepsFor(1);
          table << row(surface, count, "default (field, 10x the steps)",
                       fitAndScore(clip, longer, results / "default-long"), flat.report);
        }
        std::printf("%s", table.str().c_str());
        std::fflush(stdout);
        if (count != 1) continue;

        // The solve alone, from the prepared frame: build (metric roots, flow links, the sparse
        // Cholesky factorisation), then the iterations to convergence.
        const FitSettings settings = oneThread(FitSettings::named("local-global"));
        auto start = std::chrono::steady_clock::now();
        PreparedClip prepared =
            PreparedClip::prepare(clip, settings.preparation(), results / "cache", nullptr);
        const double prepare = bench::secondsSince(start);
        const size_t pixels = prepared.report.garmentPixels;
        start = std::chrono::steady_clock::now();
        Trainer trainer(std::move(prepared), settings);
        const double build = bench::secondsSince(start);
        start = std::chrono::steady_clock::now();
        trainer.run({}, nullptr);
        const double iterate = bench::secondsSince(start);
        const auto& trace = trainer.trace();
        const double change =
            trace.size() >= 2
                ? std::abs(trace[trace.size() - 2].total - trace.back().total) / trace.back().total
                : NAN;
        char line[300];
        std::snprintf(line, sizeof line, "| %s | %zu | %.2f | %.3f | %zu | %.3f | %.3f | %.1e |\n",
                      surface.c_str(), pixels, prepare, build, trace.size(), iterate,
                      build + iterate, change);
        timing << line;
      }
    }
    std::ostringstream section;
    section << "## The solvers on surfaces with exact UV\n\n"
            << "Written by `weft-bench-solver` (`scripts/benchmark.sh solver`) at commit `"
            << commit << "` on " << bench::machineDescription()
            << ", the solvers on one thread (the preparation and the writing of the maps on "
               "every core). Analytic developable surfaces (`weft-cli synth --preset folds`, "
               "`diagonal-folds`, `tube`; docs/synthetic.md), 256x256 px: one frame of each, "
               "and a moving clip of "
            << frames
            << " frames of each whose folds deepen, flatten and travel over the cloth while the "
               "sheet drifts. Their UV is exact, there is no hidden cloth, and the fits read the "
               "clip's exact flow, so the errors are the solvers' own. UV error in pixels after "
               "a similarity alignment (per frame, or one for the clip); `/ flat map's`: the "
               "frame-aligned error over that of the identity map. Wall time: preparation, the "
               "solve and writing the result.\n\n"
            << table.str()
            << "\nOne frame's solve alone (local-global, to a change of its loss under 1e-4), "
               "timed from its prepared frame on one thread: building the system (metric "
               "roots, the sparse Cholesky factorisation) and the iterations.\n\n"
            << timing.str();
    bench::writeSection(docs / "benchmarks.md", "solver", section.str());
    std::printf("wrote %s\n", (docs / "benchmarks.md").c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "weft-bench-solver: %s\n", e.what());
    return 1;
  }
  return 0;
}
