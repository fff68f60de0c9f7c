// weft-bench-baselines: generates the four synthetic presets, scores the methods that need no
// training (ground truth, identity map, extrapolated-DensePose proxy) with the evaluator, prints
// the tables and writes them into docs/benchmarks.md, with contact sheets and AP plots in
// docs/images.
//
// usage: weft-bench-baselines [--docs DIR] [--frames N] [--size S] [--commit HASH] [--work DIR]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>

#include "BenchReport.h"
#include "CommandTable.h"
#include "clip/Clip.h"
#include "common/Error.h"
#include "common/LargeBuffers.h"
#include "eval/Evaluator.h"
#include "prepare/DensePoseProxy.h"
#include "synth/ContactSheet.h"
#include "synth/SynthJob.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {

struct Preset {
  const char* name;
  unsigned seed;  // not used while building or tuning the generator and the methods
};

}  // namespace

int main(int argc, char** argv) {
  reuseLargeBuffers();  // as weft-cli does
  const weft::cli::Arguments args = weft::cli::parseOrExit(
      argc, argv,
      {"weft-bench-baselines",
       {"weft-bench-baselines [OPTIONS]"},
       "The baselines that need no training (identity, proxy) on the synthetic clips.",
       {{"docs", "DIR", "where benchmarks.md is (default docs)"},
        {"work", "DIR", "clips and results (default the temp folder)"},
        {"frames", "N", "frames per clip (default 16)"},
        {"size", "S", "frame side (default 256)"},
        {"commit", "ID", "the commit the table is for"}},
       nullptr});
  const fs::path docs = args.value("docs", "docs"),
                 work = args.value("work",
                                   (fs::temp_directory_path() / "weft-bench-baselines").string());
  const int frames = static_cast<int>(args.number("frames", 16)),
            size = static_cast<int>(args.number("size", 256));
  const std::string commit = args.value("commit", "unknown");
  const Preset presets[] = {{"sheet", 101}, {"skirt", 102}, {"dress", 103}, {"tshirt", 104}};
  std::ostringstream generator, scores;
  generator
      << "| preset | seed | frames | cm/px | mean strain | tilted > 25 deg | mean flow px/frame | "
         "occluded next frame | simulate + render s |\n|---|---|---|---|---|---|---|---|---|\n";
  scores << markdownHeader();
  try {
    for (const Preset& p : presets) {
      SynthSettings s;
      s.preset = p.name;
      s.seed = p.seed;
      s.frames = frames;
      s.size = size;
      const fs::path clipPath = work / p.name;
      fs::remove_all(clipPath);
      auto start = std::chrono::steady_clock::now();
      const SynthReport synth = runSynth(s, clipPath, nullptr);
      char row[256];
      std::snprintf(row, sizeof row,
                    "| %s | %u | %d | %.3f | %.4f | %.1f%% | %.2f | %.2f%% | %.1f |\n", p.name,
                    p.seed, frames, synth.cmPerPixel, synth.meanStrain, 100 * synth.tiltedFraction,
                    synth.meanFlow, 100 * synth.occludedFraction, bench::secondsSince(start));
      generator << row;
      std::fputs(row, stdout);
      writeContactSheet(clipPath, docs / "images" / ("synth-" + std::string(p.name) + ".png"));

      const Clip clip = Clip::open(clipPath);
      std::vector<EvalReport> reports;
      reports.push_back(
          evaluate(readUvMaps(clipPath / "gt/uv", clip), clip, "ground truth", nullptr));
      reports.push_back(evaluate(identityUvMaps(clip), clip, "identity", nullptr));
      reports.push_back(evaluate(densePoseProxy(clip), clip, "proxy", nullptr));
      for (const auto& r : reports) {
        scores << markdownRow(r, p.name);
        std::fputs(markdownRow(r, p.name).c_str(), stdout);
      }
      writeApPlot(docs / "images" / ("ap-" + std::string(p.name) + ".png"), reports,
                  std::string("AP, synthetic ") + p.name);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "weft-bench-baselines: %s\n", e.what());
    return 1;
  }
  std::ostringstream section;
  section
      << "## Synthetic benchmark: the generator and the baselines\n\n"
      << "Written by `weft-bench-baselines` (`scripts/benchmark.sh`) at commit `" << commit
      << "` on " << bench::machineDescription() << ". Clips: " << frames << " frames at " << size
      << "x" << size << " px, generated with the seeds shown (never used while tuning).\n\n"
      << "### The generated clips\n\n"
      << generator.str() << "\n### Scores (definitions in docs/synthetic.md)\n\n"
      << scores.str()
      << "\nThe ground-truth rows are the floors of the metrics on these clips: the photometric "
         "floor is the shading that moves over the cloth between frame 0 and frame t; the "
         "geometric floor is what a piecewise-linear map on a 1 cm render mesh leaves against "
         "interpolated normals, largest where the dress folds hide cloth; the temporal floor is "
         "bilinear interpolation. AP curves: `docs/images/ap-PRESET.png`; contact sheets: "
         "`docs/images/synth-PRESET.png`.\n";
  bench::writeSection(docs / "benchmarks.md", "baselines", section.str());
  std::printf("wrote %s\n", (docs / "benchmarks.md").c_str());
  return 0;
}
