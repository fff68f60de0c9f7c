// weft-bench-masks: mask propagation against the truth. For the benchmark's skirt, dress and
// T-shirt (generator seeds 102-104) in front of a cluttered wall close to the garment's colour
// (`weft-cli synth --background cluttered`), 48 frames each, the true masks of the first and the
// last frame are the keyframes; `weft-cli mask --propagate` carries them to the 46 frames between,
// once with each refinement (snapcut, grabcut), and every carried mask is scored against the
// generator's: intersection over union, and the mean distance between the two edges. Writes the
// "propagation" section of docs/benchmarks.md.
//
// usage: weft-bench-masks [--docs DIR] [--work DIR] [--frames N] [--commit HASH]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "BenchClips.h"
#include "BenchReport.h"
#include "CommandTable.h"
#include "clip/Clip.h"
#include "common/Error.h"
#include "ingest/MaskJob.h"
#include "ingest/MaskMatrix.h"
#include "synth/SynthJob.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {

// Mean distance from the edge pixels of `a` to the edge of `b`.
double edgeToEdge(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat edgeA, edgeB, distanceToB;
  cv::morphologyEx(a, edgeA, cv::MORPH_GRADIENT, cv::Mat());
  cv::morphologyEx(b, edgeB, cv::MORPH_GRADIENT, cv::Mat());
  cv::distanceTransform(255 - edgeB, distanceToB, cv::DIST_L2, 3);
  double sum = 0;
  int count = 0;
  for (int i = 0; i < a.rows * a.cols; ++i)
    if (edgeA.data[i]) sum += distanceToB.at<float>(i), ++count;
  return count ? sum / count : 0;
}

struct Scores {
  double meanIou = 0, minIou = 1, edge = 0, seconds = 0;
};

Scores propagateAndScore(const fs::path& truth, const fs::path& work, const std::string& method,
                         int frames) {
  fs::remove_all(work);
  fs::create_directories(work / "masks");
  fs::copy(truth / "frames", work / "frames");
  fs::copy(truth / "clip.json", work / "clip.json");
  for (int k : {0, frames - 1})
    fs::copy(truth / "masks" / frameFileName(k, ".png"), work / "masks" / frameFileName(k, ".png"));
  MaskSettings settings;
  settings.propagateFrom = {0, frames - 1};
  settings.propagation = method;
  const auto start = std::chrono::steady_clock::now();
  runMaskEdit(Clip::open(work), settings, nullptr);
  Scores s;
  s.seconds = bench::secondsSince(start);
  const Clip made = Clip::open(work), real = Clip::open(truth);
  for (int t = 1; t + 1 < frames; ++t) {
    const cv::Mat a = maskMatrix(made.mask(t)), b = maskMatrix(real.mask(t));
    const double iou = double(cv::countNonZero(a & b)) / std::max(1, cv::countNonZero(a | b));
    s.meanIou += iou / (frames - 2);
    s.minIou = std::min(s.minIou, iou);
    s.edge += 0.5 * (edgeToEdge(a, b) + edgeToEdge(b, a)) / (frames - 2);
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const weft::cli::Arguments args = weft::cli::parseOrExit(
      argc, argv,
      {"weft-bench-masks",
       {"weft-bench-masks [OPTIONS]"},
       "Mask propagation from two keyframes against the truth, on cluttered backgrounds.",
       {{"docs", "DIR", "where benchmarks.md is (default docs)"},
        {"work", "DIR", "clips and results (default the temp folder)"},
        {"frames", "N", "frames per clip (default 48)"},
        {"seed", "K",
         "one generator seed for every garment instead of the benchmark's (a check "
         "on clips the method was not tuned on; writes no table)"},
        {"commit", "ID", "the commit the table is for"}},
       nullptr});
  const fs::path docs = args.value("docs", "docs"),
                 work =
                     args.value("work", (fs::temp_directory_path() / "weft-bench-masks").string());
  const int frames = static_cast<int>(args.number("frames", 48));
  const std::string commit = args.value("commit", "unknown");
  const auto seed = args.value("seed");
  try {
    std::ostringstream table;
    table << "| garment | propagation | mean IoU | lowest IoU | edge error px | wall s |\n"
             "|---|---|---|---|---|---|\n";
    for (const bench::Preset& p : bench::presets()) {
      if (std::string(p.name) == "sheet") continue;  // not a garment on a person
      const unsigned clipSeed = seed ? static_cast<unsigned>(std::stoul(*seed)) : p.seed;
      const fs::path truth = work / "clips" / (p.name + ("-" + std::to_string(clipSeed)));
      if (!fs::exists(truth / "clip.json")) {
        SynthSettings s;
        s.preset = p.name;
        s.seed = clipSeed;
        s.frames = frames;
        s.background = "cluttered";
        runSynth(s, truth, nullptr);
      }
      for (const std::string method : {"snapcut", "grabcut"}) {
        const Scores s = propagateAndScore(truth, work / "propagated" / (p.name + ("-" + method)),
                                           method, frames);
        char line[256];
        std::snprintf(line, sizeof line, "| %s | %s | %.4f | %.4f | %.2f | %.1f |\n", p.name,
                      method.c_str(), s.meanIou, s.minIou, s.edge, s.seconds);
        std::fputs(line, stdout);
        std::fflush(stdout);
        table << line;
      }
    }
    if (seed) return 0;
    std::ostringstream section;
    section << "## Mask propagation\n\n"
            << "Written by `weft-bench-masks` (`scripts/benchmark.sh masks`) at commit `" << commit
            << "` on " << bench::machineDescription()
            << ". Clips: the benchmark's skirt, dress and "
            << "T-shirt (seeds 102-104), " << frames
            << " frames at 256x256 px, in front of a cluttered wall (`weft-cli synth --background "
               "cluttered`: wallpaper within a few percent of the garment's main colour, posters "
               "of other prints). Keyframes: the true masks of the first and the last frame; "
               "`weft-cli mask --propagate 0,"
            << frames - 1
            << "` makes the others one frame at a time, each reached from both keyframes and the "
               "two masks blended by their signed distances (docs/ingest.md). Scores over "
               "the frames between, against the generator's masks: intersection over union (mean "
               "and lowest), and the edge error, the mean distance from each mask's edge pixels "
               "to the other's edge, both ways. Wall time: the whole propagation (DIS flow on "
               "every core).\n\n"
            << table.str();
    bench::writeSection(docs / "benchmarks.md", "propagation", section.str());
    std::printf("wrote %s\n", (docs / "benchmarks.md").c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "weft-bench-masks: %s\n", e.what());
    return 1;
  }
  return 0;
}
