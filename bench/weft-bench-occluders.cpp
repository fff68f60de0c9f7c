// weft-bench-occluders: an arm in front of the garment. For the T-shirt and the dress of the
// benchmark (generator seeds 104 and 103), the clip without it and the same clip with an arm
// sweeping in front of the cloth (`weft-cli synth --occluder arm`), fitted by the local/global
// solver and the default (field) solver, with no holdout (the arm's pixels inside the mask, as a
// user who made none would have them), with the holdout found from motion in that fit and with the
// generator's true holdout; scored by the
// evaluator on the cloth that shows (gt/holdout is left out of every score). Writes the
// "occluders" section of docs/benchmarks.md.
//
// usage: weft-bench-occluders [--docs DIR] [--work DIR] [--frames N] [--commit HASH]
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "BenchClips.h"
#include "BenchReport.h"
#include "CommandTable.h"
#include "clip/Clip.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "common/LargeBuffers.h"
#include "common/SingleThreadedMath.h"
#include "eval/Evaluator.h"
#include "prepare/DensePoseProxy.h"
#include "synth/SynthJob.h"
#include "uvfit/FitSettings.h"
#include "uvfit/MotionHoldout.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {

constexpr double kArmShare = 0.4;

struct Variant {
  std::string name, description;
};
const std::vector<Variant>& variants() {
  static const std::vector<Variant> list{{"clean", "no arm"},
                                         {"arm", "arm, no holdout"},
                                         {"arm-motion", "arm, holdout from motion"},
                                         {"arm-holdout", "arm, the true holdout"}};
  return list;
}

void makeClips(const fs::path& folder, const std::string& garment, unsigned seed, int frames) {
  SynthSettings s;
  s.preset = garment;
  s.seed = seed;
  s.frames = frames;
  s.occluderShare = kArmShare;
  const fs::path clean = folder / (garment + "-clean"), arm = folder / (garment + "-arm"),
                 held = folder / (garment + "-arm-holdout");
  if (!fs::exists(clean / "clip.json")) runSynth(s, clean, nullptr);
  if (!fs::exists(arm / "clip.json")) {
    s.occluder = "arm";
    runSynth(s, arm, nullptr);
  }
  if (!fs::exists(held / "clip.json")) {
    fs::remove_all(held);
    fs::copy(arm, held, fs::copy_options::recursive);
    fs::copy(arm / "gt/holdout", held / "holdout", fs::copy_options::recursive);
  }
}

// The arm clip with the holdout `weft-cli mask --holdout-from-motion` finds from the fit of it
// without one, scored against the truth.
bench::HoldoutScore makeMotionClip(const fs::path& arm, const fs::path& fit, const fs::path& out) {
  fs::remove_all(out);
  fs::copy(arm, out, fs::copy_options::recursive);
  runHoldoutFromMotion(Clip::open(out), fit, MotionHoldoutSettings{}, nullptr);
  return bench::scoreHoldout(Clip::open(out));  // as it is now, with holdout/
}

// A preset's fit on one thread, as the other tables have them.
bench::ScoredFit fitOneThread(const Clip& clip, const std::string& preset, const fs::path& result) {
  FitSettings settings = FitSettings::named(preset);
  settings.threads = 1;
  return bench::fitAndScore(clip, settings, result);
}

std::string number(double v, const char* format) {
  if (std::isnan(v)) return "-";
  char text[32];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  reuseLargeBuffers();
  restartWithSingleThreadedMath(argv);
  const weft::cli::Arguments args = weft::cli::parseOrExit(
      argc, argv,
      {"weft-bench-occluders",
       {"weft-bench-occluders [OPTIONS]"},
       "An arm in front of the T-shirt and the dress: the fit with and without its holdout.",
       {{"docs", "DIR", "where benchmarks.md is (default docs)"},
        {"work", "DIR", "clips and results (default the temp folder)"},
        {"frames", "N", "frames per clip (default 16)"},
        {"commit", "ID", "the commit the table is for"}},
       nullptr});
  const fs::path docs = args.value("docs", "docs"),
                 work = args.value("work",
                                   (fs::temp_directory_path() / "weft-bench-occluders").string());
  const int frames = static_cast<int>(args.number("frames", 16));
  const std::string commit = args.value("commit", "unknown");
  try {
    std::ostringstream table;
    table << "| garment | arm | method | UV error cm | / no arm | L_geo | temporal px | wall s "
             "|\n|---|---|---|---|---|---|---|---|\n";
    std::ostringstream found;
    found << "| garment | from the fit of | IoU in the arm's frames | pixels held out in the "
             "others |\n|---|---|---|---|\n";
    std::string armFrames;
    for (const bench::Preset& p : bench::presets()) {
      const std::string garment = p.name;
      if (garment != "tshirt" && garment != "dress") continue;
      makeClips(work / "clips", garment, p.seed, frames);
      {
        const Clip arm = Clip::open(work / "clips" / (garment + "-arm"));
        const auto report = nlohmann::json::parse(readTextFile(arm.folder() / "gt/synth.json"));
        armFrames += (armFrames.empty() ? "" : "; ") + garment + ": in " +
                     std::to_string(report["report"]["occluder_frames"].get<int>()) + " of " +
                     std::to_string(frames) + " frames, hiding " +
                     number(100 * report["report"]["occluder_cover"].get<double>(), "%.1f") +
                     "% of the garment in them";
      }
      for (const std::string method : {"proxy", "local-global", "default"}) {
        double cleanUv = 0;
        for (const Variant& v : variants()) {
          // The proxy reads no holdout: its rows are the clips without one.
          if (method == "proxy" && v.name != "clean" && v.name != "arm") continue;
          fs::path clipPath = work / "clips" / (garment + "-" + v.name);
          if (v.name == "arm-motion") {
            clipPath += "-" + method;
            const bench::HoldoutScore h =
                makeMotionClip(work / "clips" / (garment + "-arm"),
                               work / "results" / (garment + "-arm-" + method), clipPath);
            found << "| " << garment << " | " << method << " | " << number(h.iou, "%.2f") << " | "
                  << h.falsePixels << " |\n";
          }
          const Clip clip = Clip::open(clipPath);
          bench::ScoredFit fit;
          fit.seconds = NAN;
          if (method == "proxy")
            fit.report = evaluate(densePoseProxy(clip), clip, method, nullptr);
          else
            fit = fitOneThread(clip, method,
                               work / "results" / (garment + "-" + v.name + "-" + method));
          const EvalReport& r = fit.report;
          if (v.name == "clean") cleanUv = r.uvErrorCm;
          const std::string line =
              "| " + garment + " | " + v.description + " | " + method + " | " +
              number(r.uvErrorCm, "%.2f") + " | " + number(r.uvErrorCm / cleanUv, "%.3f") + " | " +
              number(r.geometric, "%.4f") + " | " + number(r.temporalPx, "%.3f") + " | " +
              number(fit.seconds, "%.1f") + " |\n";
          std::fputs(line.c_str(), stdout);
          std::fflush(stdout);
          table << line;
        }
      }
    }
    std::ostringstream section;
    section
        << "## An arm in front of the garment\n\n"
        << "Written by `weft-bench-occluders` (`scripts/benchmark.sh occluders`) at commit `"
        << commit << "` on " << bench::machineDescription()
        << ". Clips: the benchmark's T-shirt and dress "
        << "(seeds 104 and 103), " << frames
        << " frames at 256x256 px, without and with an arm (`weft-cli synth --occluder arm "
           "--occluder-share "
        << kArmShare << "`; " << armFrames
        << "). `arm, no holdout`: the clip as a user who made no holdout has it, the arm's "
           "pixels inside the garment's mask with the arm's normals and DensePose; `arm, the "
           "true holdout`: the generator's gt/holdout copied to the clip's holdout/; `arm, holdout "
           "from motion`: the holdout `weft-cli mask --holdout-from-motion` finds from the "
           "same method's fit without one (threshold 3 px), fitted again with it. Every "
           "score leaves out the pixels the arm hides (gt/holdout), so the rows compare the "
           "same cloth. `/ no arm`: the UV error over the same method's on the clip without "
           "the arm. Flow: DIS from the trainer's preparation. The solvers on one thread.\n\n"
        << table.str()
        << "\nThe holdout from motion against the truth (gt/holdout), within the garment's "
           "mask: the mean intersection over union over the frames the arm is in, and the "
           "pixels it holds out in the frames without the arm.\n\n"
        << found.str();
    bench::writeSection(docs / "benchmarks.md", "occluders", section.str());
    std::printf("wrote %s\n", (docs / "benchmarks.md").c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "weft-bench-occluders: %s\n", e.what());
    return 1;
  }
  return 0;
}
