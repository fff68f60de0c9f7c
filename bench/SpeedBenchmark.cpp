// weft-bench-speed: the speed targets. Fits an 82-frame 256 px synthetic dress from a cold start
// (preparation, DIS flow, training and the full-resolution UV EXRs, in a fresh result folder) with
// the default preset and with the paper's, scores both and the DensePose proxy against the ground
// truth, and fits one frame alone, noting when the first live map (FitPeek, as the GUI's view
// draws it) arrived and how good it was. Peak memory is the process's resident peak during each
// fit (reset before it). The paper preset takes hours here, so its row is read from
// bench/paper-dress-82.json, written by a run with --run-paper at the commit it names.
//
// usage: weft-bench-speed [--work DIR] [--docs DIR] [--record FILE] [--run-paper] [--commit HASH]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "BenchReport.h"
#include "clip/Clip.h"
#include "common/Allocator.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "eval/Evaluator.h"
#include "prepare/DensePoseProxy.h"
#include "synth/SynthJob.h"
#include "uvfit/FitJob.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {

constexpr unsigned kSeed = 103;  // the dress's benchmark seed (never used while tuning)

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Linux: writing 5 to clear_refs resets the peak resident size that VmHWM reports.
void resetPeakMemory() {
  std::ofstream("/proc/self/clear_refs") << "5";
}
double peakMemoryGiB() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / (1024.0 * 1024.0);  // kB
  return 0;
}

fs::path synthClip(const fs::path& folder, int frames) {
  if (!fs::exists(folder / "clip.json")) {
    SynthSettings s;
    s.preset = "dress";
    s.seed = kSeed;
    s.frames = frames;
    s.size = 256;
    runSynth(s, folder, nullptr);
  }
  return folder;
}

struct Run {
  std::string name;
  int iterations = 0;
  double seconds = 0, peakGiB = 0;
  EvalReport scores;
};

nlohmann::json toJson(const Run& r, const std::string& commit) {
  return {{"name", r.name},
          {"iterations", r.iterations},
          {"seconds", r.seconds},
          {"peak_gib", r.peakGiB},
          {"uv_cm", r.scores.uvErrorCm},
          {"uv_frame_cm", r.scores.uvErrorFrameCm},
          {"geometric", r.scores.geometric},
          {"temporal_px", r.scores.temporalPx},
          {"commit", commit}};
}

Run fromJson(const nlohmann::json& j) {
  Run r;
  r.name = j.at("name");
  r.iterations = j.at("iterations");
  r.seconds = j.at("seconds");
  r.peakGiB = j.at("peak_gib");
  r.scores.uvErrorCm = j.at("uv_cm");
  r.scores.uvErrorFrameCm = j.at("uv_frame_cm");
  r.scores.geometric = j.at("geometric");
  r.scores.temporalPx = j.at("temporal_px");
  return r;
}

Run fit(const Clip& clip, const std::string& preset, const fs::path& result) {
  fs::remove_all(result);  // a cold start: no checkpoint, no flow cache
  const FitSettings settings = FitSettings::named(preset);
  resetPeakMemory();
  const auto start = std::chrono::steady_clock::now();
  runFit(clip, settings, result, false, [&](double fraction, const std::string& line) {
    std::fprintf(stderr, "\r%s %5.1f%%  %s   ", preset.c_str(), 100 * fraction, line.c_str());
    return true;
  });
  Run r{preset, settings.stepsFor(clip.frameCount()), secondsSince(start), peakMemoryGiB(), {}};
  std::fprintf(stderr, "\n");
  r.scores = evaluate(readUvMaps(result / "uv", clip), clip, preset, nullptr);
  return r;
}

std::string row(const Run& r, const char* time) {
  char line[400];
  std::snprintf(line, sizeof line, "| %s | %d | %s | %.2f | %.2f | %.2f | %.4f | %.3f |\n",
                r.name.c_str(), r.iterations, time, r.peakGiB, r.scores.uvErrorCm,
                r.scores.uvErrorFrameCm, r.scores.geometric, r.scores.temporalPx);
  return line;
}

}  // namespace

int main(int argc, char** argv) {
  reuseLargeBuffers();  // as weft-cli does
  fs::path work = "/tmp/weft-bench-speed", docs = "docs", record = "bench/paper-dress-82.json";
  std::string commit = "unknown";
  bool runPaper = false;
  for (int i = 1; i < argc; ++i) {
    const bool value = i + 1 < argc;
    if (!std::strcmp(argv[i], "--run-paper"))
      runPaper = true;
    else if (value && !std::strcmp(argv[i], "--work"))
      work = argv[++i];
    else if (value && !std::strcmp(argv[i], "--docs"))
      docs = argv[++i];
    else if (value && !std::strcmp(argv[i], "--record"))
      record = argv[++i];
    else if (value && !std::strcmp(argv[i], "--commit"))
      commit = argv[++i];
    else {
      std::fprintf(stderr, "weft-bench-speed: unknown option '%s'\n", argv[i]);
      return 2;
    }
  }
  try {
    fs::create_directories(work);
    const Clip clip = Clip::open(synthClip(work / "dress-82", 82));
    if (runPaper) {
      const Run paper = fit(clip, "paper", work / "paper");
      writeTextAtomically(record, toJson(paper, commit).dump(2) + "\n");
      std::printf("wrote %s\n", record.c_str());
      return 0;
    }
    if (!fs::exists(record))
      throw Error(record.string() + ": no paper run recorded (run with --run-paper once)");
    const nlohmann::json paperJson = nlohmann::json::parse(readTextFile(record));
    const Run paper = fromJson(paperJson);
    const Run fast = fit(clip, "default", work / "default");
    Run proxy{"DensePose proxy", 0, 0, 0, evaluate(densePoseProxy(clip), clip, "proxy", nullptr)};

    // One frame alone: when the first live map arrives and how far it is from the final one.
    const Clip one = Clip::open(synthClip(work / "dress-1", 1));
    fs::remove_all(work / "one");
    // The GUI's live view draws what a peek sees; the last one within a second is the preview then.
    double previewAt = -1, previewUv = 0;
    const auto start = std::chrono::steady_clock::now();
    FitPeek peek{0.1, [&](const Trainer& trainer) {
                   const double now = secondsSince(start);
                   if (now > 1.0) return;
                   previewAt = now;
                   previewUv = evaluate({trainer.uvMap(one, 0)}, one, "peek", nullptr).uvErrorCm;
                 }};
    runFit(one, FitSettings::named("default"), work / "one", false, nullptr, {}, peek);
    const double oneSeconds = secondsSince(start);
    const double oneUv = evaluate(readUvMaps(work / "one/uv", one), one, "one", nullptr).uvErrorCm;
    const double oneProxy = evaluate(densePoseProxy(one), one, "proxy", nullptr).uvErrorCm;

    std::ostringstream table;
    char time[64];
    std::snprintf(time, sizeof time, "%.0f", fast.seconds);
    table << row(fast, time);
    std::snprintf(time, sizeof time, "%.0f (commit %s%s)", paper.seconds, paperJson.value("commit", "?").c_str(),
                  paperJson.contains("note") ? ", see below" : "");
    table << row(paper, time);
    table << row(proxy, "-");
    char ratios[600];
    std::snprintf(ratios, sizeof ratios,
                  "| default / paper | %.3f | %.2f | %.2f | %.2f | %.2f | %.2f |\n"
                  "| default / proxy | | | %.2f | %.2f | %.2f | %.2f |\n",
                  fast.seconds / paper.seconds, fast.peakGiB / paper.peakGiB,
                  fast.scores.uvErrorCm / paper.scores.uvErrorCm,
                  fast.scores.uvErrorFrameCm / paper.scores.uvErrorFrameCm,
                  fast.scores.geometric / paper.scores.geometric,
                  fast.scores.temporalPx / paper.scores.temporalPx,
                  fast.scores.uvErrorCm / proxy.scores.uvErrorCm,
                  fast.scores.uvErrorFrameCm / proxy.scores.uvErrorFrameCm,
                  fast.scores.geometric / proxy.scores.geometric,
                  fast.scores.temporalPx / proxy.scores.temporalPx);
    std::ostringstream section;
    section << "## Speed: an 82-frame clip on the CPU\n\n"
            << "Written by `weft-bench-speed` (`scripts/benchmark.sh speed`) at commit `" << commit
            << "` on " << bench::machineDescription() << ", one thread. The synthetic dress (seed "
            << kSeed
            << ", 82 frames, 256x256), each fit from a cold start in a fresh result folder: wall "
               "time covers "
               "preparation, DIS flow, training and writing the full-resolution UV and quality "
               "EXRs. Peak memory: "
               "the process's resident peak during the fit. The paper preset's row was measured "
               "once by "
               "`weft-bench-speed --run-paper` at the commit shown and is read from "
               "`bench/paper-dress-82.json`.\n\n"
            << "| preset | steps | wall s | peak GiB | UV error cm (clip-aligned) | UV error cm "
               "(frame-aligned) | "
               "geometric L_geo | temporal px |\n|---|---|---|---|---|---|---|---|\n"
            << table.str()
            << "\n| ratio | wall | peak memory | UV (clip-aligned) | UV (frame-aligned) | "
               "geometric | temporal |\n"
               "|---|---|---|---|---|---|---|\n"
            << "| default / paper | "
            << std::string(ratios).substr(std::strlen("| default / paper | "));
    char single[400];
    std::snprintf(single, sizeof single,
                  "\nOne frame alone (the same dress, 1 frame, from a cold start): the default fit took "
                  "%.1f s in all. The live map (a peek every 0.1 s, as the GUI's view draws it) at %.2f s, "
                  "the last within the first second: UV error %.2f cm; the final map %.2f cm; the proxy %.2f cm.\n",
                  oneSeconds, previewAt, previewUv, oneUv, oneProxy);
    section << single;
    if (paperJson.contains("note")) section << "\nThe paper preset's run: " << paperJson["note"].get<std::string>() << ".\n";
    bench::writeSection(docs / "benchmarks.md", "speed", section.str());
    std::fputs(section.str().c_str(), stdout);
  } catch (const Error& e) {
    std::fprintf(stderr, "weft-bench-speed: %s\n", e.what());
    return 1;
  }
  return 0;
}
