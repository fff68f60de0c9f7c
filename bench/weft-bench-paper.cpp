// weft-bench-paper: the paper preset run until its training loss plateaus (plateau_below 0.01:
// less than 1% change over the last 20% of the steps, docs/method.md), on one image and on the
// 8-frame benchmark dress (seed 103, 256 px), and readings of what the paper leaves unstated,
// each scored against the ground truth and the DensePose proxy. A run takes from minutes to
// hours, so each is recorded alone in RECORDS/CLIP-READING.json (with the commit and the machine)
// by --run, and the table is written from the records; several --run processes can share the
// cores, and a run on another machine (a GPU: --device cuda) adds its record. A run stopped on
// the way continues from its last checkpoint with --resume; its wall time counts every part.
//
// usage: weft-bench-paper [--run CLIP/READING [--resume] [--most-steps N]] [--device DEVICE]
//                         [--records DIR] [--work DIR] [--docs DIR] [--commit HASH] [--list]
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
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
#include "uvfit/FitJob.h"
#include "uvfit/Trainer.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {

constexpr double kPlateau = 0.01;
constexpr int kMostSteps = 20000;  // unless --most-steps says otherwise

struct TestClip {
  std::string name, description;
  int frames;
};
const std::vector<TestClip> kClips{{"one", "one image (the dress, 1 frame)", 1},
                                   {"dress8", "the 8-frame dress", 8}};

// What the paper leaves unstated, read one way each; "paper" is the preset as it is.
struct Reading {
  std::string name, description;
  std::function<void(FitSettings&)> change;
};
const std::vector<Reading>& readings() {
  static const std::vector<Reading> list{
      {"paper", "the preset as it is", [](FitSettings&) {}},
      {"cosine", "its rate decaying on a cosine to 5% over 3000 steps (no plateau rule)",
       [](FitSettings& s) {
         s.schedule = Schedule::Cosine;
         s.iterations = 3000;
         s.plateauBelow = 0;
       }},
      {"sigma4", "Fourier frequencies of std 4 cycles per half crop (the preset: 1)",
       [](FitSettings& s) { s.fourierSigma = 4; }},
      {"warm-start",
       "300 steps on L_prox alone first: a warm start at the proxy (the `paper-warm` preset)",
       [](FitSettings& s) { s.proxWarmup = 300; }},
      {"resnet18",
       "the paper's 256 feature channels: ResNet-18's stem and first three stages, "
       "trained with the map (`\"encoder\": \"resnet18\"`)",
       [](FitSettings& s) { s.encoder = Encoder::ResNet18; }},
  };
  return list;
}

fs::path clipFolder(const fs::path& work, const TestClip& c) {
  const fs::path folder = work / ("dress-" + std::to_string(c.frames));
  if (!fs::exists(folder / "clip.json"))
    runSynth(bench::synthSettings({"dress", 103}, c.frames, 256), folder, nullptr);
  return folder;
}

nlohmann::json scoresJson(const EvalReport& r) {
  return {{"uv_cm", r.uvErrorCm},
          {"uv_frame_cm", r.uvErrorFrameCm},
          {"geometric", r.geometric},
          {"temporal_px", r.temporalPx}};
}

// The wall seconds a run spent before its latest part, kept beside its checkpoint and brought up
// to date every minute, so a part that is killed still counts (to its last minute; the steps it
// made after its last checkpoint are made again and count twice).
class RunClock {
 public:
  explicit RunClock(fs::path result, bool resume) : file_(std::move(result) / "bench-seconds") {
    if (resume && fs::exists(file_))
      before_ = nlohmann::json::parse(readTextFile(file_)).at("seconds").get<double>();
  }
  double before() const { return before_; }
  void note(double partSeconds) const {
    writeTextAtomically(file_, nlohmann::json{{"seconds", before_ + partSeconds}}.dump() + "\n");
  }

 private:
  fs::path file_;
  double before_ = 0;
};

void runOne(const std::string& id, bool resume, int mostSteps, const std::string& device,
            const fs::path& work, const fs::path& records, const std::string& commit) {
  const size_t slash = id.find('/');
  const std::string clipName = id.substr(0, slash), readingName = id.substr(slash + 1);
  const TestClip* clip = nullptr;
  for (const TestClip& c : kClips)
    if (c.name == clipName) clip = &c;
  const Reading* reading = nullptr;
  for (const Reading& r : readings())
    if (r.name == readingName) reading = &r;
  if (slash == std::string::npos || !clip || !reading)
    throw Error("--run " + id + ": not a CLIP/READING of --list");
  const fs::path result = work / "results" / (clipName + "-" + readingName);
  if (resume && !fs::exists(result / "checkpoint.pt"))
    throw Error("--resume: " + (result / "checkpoint.pt").string() + " is not there");
  const Clip opened = Clip::open(clipFolder(work, *clip));
  FitSettings s = FitSettings::named("paper");
  s.iterations = mostSteps;
  s.plateauBelow = kPlateau;
  s.checkpointEvery = 1000;
  s.device = device;
  reading->change(s);
  const RunClock clock(result, resume);
  const auto start = std::chrono::steady_clock::now();
  auto lastNote = start;
  const ProgressSink line = bench::progressLine(id);
  const ProgressSink progress = [&](double fraction, const std::string& message) {
    if (const auto now = std::chrono::steady_clock::now(); now - lastNote > std::chrono::minutes(1))
      clock.note(bench::secondsSince(start)), lastNote = now;
    return line(fraction, message);
  };
  bench::ScoredFit fit = bench::fitAndScore(opened, s, result, progress, resume);
  fit.seconds += clock.before();
  clock.note(fit.seconds - clock.before());
  const EvalReport proxy = evaluate(densePoseProxy(opened), opened, "proxy", nullptr);
  const nlohmann::json record{{"clip", clipName},
                              {"reading", readingName},
                              {"steps", fit.steps},
                              {"most_steps", s.iterations},
                              {"plateau", s.plateauBelow > 0 && fit.steps < s.iterations},
                              {"seconds", fit.seconds},
                              {"device", device},
                              {"machine", bench::machineDescription()},
                              {"commit", commit},
                              {"fit", scoresJson(fit.report)},
                              {"proxy", scoresJson(proxy)}};
  fs::create_directories(records);
  const fs::path file = records / (clipName + "-" + readingName + ".json");
  writeTextAtomically(file, record.dump(2) + "\n");
  std::printf("%s: %d steps, %.0f s, UV %.2f cm (proxy %.2f); wrote %s\n", id.c_str(), fit.steps,
              fit.seconds, fit.report.uvErrorCm, proxy.uvErrorCm, file.c_str());
}

std::string table(const fs::path& records) {
  std::ostringstream out;
  out << "| clip | reading | steps | wall s | machine, commit | UV error cm | / proxy's | "
         "L_geo | / proxy's | temporal px | / proxy's |\n"
         "|---|---|---|---|---|---|---|---|---|---|---|\n";
  int rows = 0;
  for (const TestClip& c : kClips)
    for (const Reading& r : readings()) {
      const fs::path file = records / (c.name + "-" + r.name + ".json");
      if (!fs::exists(file)) continue;
      const nlohmann::json j = nlohmann::json::parse(readTextFile(file));
      const nlohmann::json &fit = j.at("fit"), &proxy = j.at("proxy");
      const auto ratio = [&](const char* key) {
        char text[32];
        if (fit.at(key).is_null() || proxy.at(key).is_null()) return std::string("-");
        std::snprintf(text, sizeof text, "%.2f",
                      fit.at(key).get<double>() / proxy.at(key).get<double>());
        return std::string(text);
      };
      const auto value = [&](const char* key, const char* format) {
        char text[32];
        if (fit.at(key).is_null()) return std::string("-");
        std::snprintf(text, sizeof text, format, fit.at(key).get<double>());
        return std::string(text);
      };
      const int steps = j.at("steps");
      const std::string stop = j.at("plateau").get<bool>()              ? " (plateau)"
                               : steps >= j.at("most_steps").get<int>() ? " (all)"
                                                                        : "";
      char line[700];
      std::snprintf(
          line, sizeof line,
          "| %s | %s | %d%s | %.0f | %s, %s, `%s` | %s | %s | %s | %s | %s | %s |\n",
          c.name.c_str(), r.name.c_str(), steps, stop.c_str(), j.at("seconds").get<double>(),
          j.at("machine").get<std::string>().c_str(), j.at("device").get<std::string>().c_str(),
          j.at("commit").get<std::string>().c_str(), value("uv_cm", "%.2f").c_str(),
          ratio("uv_cm").c_str(), value("geometric", "%.4f").c_str(), ratio("geometric").c_str(),
          value("temporal_px", "%.3f").c_str(), ratio("temporal_px").c_str());
      out << line;
      ++rows;
    }
  if (rows == 0) throw Error(records.string() + ": no runs recorded (run with --run first)");
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  reuseLargeBuffers();  // as weft-cli does
  restartWithSingleThreadedMath(argv);
  const cli::Arguments args = cli::parseOrExit(
      argc, argv,
      {"weft-bench-paper",
       {"weft-bench-paper [OPTIONS]"},
       "The paper preset run to its plateau, and readings of what the paper leaves unstated.",
       {{"run", "CLIP/READING", "run one fit and record it (--list names them)"},
        {"resume", "", "with --run: continue the run's last checkpoint"},
        {"most-steps", "N", "with --run: stop there if it has not settled (default 20000)"},
        {"device", "DEVICE", "where --run trains: cpu or cuda (default cpu)"},
        {"records", "DIR", "one JSON file per run (default bench/paper-runs)"},
        {"work", "DIR", "clips and results (default /tmp/weft-bench-paper)"},
        {"docs", "DIR", "where benchmarks.md is (default docs)"},
        {"commit", "ID", "the commit a run is made at"},
        {"list", "", "the clips and readings"}},
       nullptr});
  const fs::path records = args.value("records", "bench/paper-runs"),
                 work = args.value("work", "/tmp/weft-bench-paper"),
                 docs = args.value("docs", "docs");
  try {
    if (args.flag("list")) {
      for (const TestClip& c : kClips)
        std::printf("clip %s: %s\n", c.name.c_str(), c.description.c_str());
      for (const Reading& r : readings())
        std::printf("reading %s: %s\n", r.name.c_str(), r.description.c_str());
      return 0;
    }
    if (const auto id = args.value("run")) {
      const double mostSteps = args.number("most-steps", kMostSteps);
      if (!(mostSteps >= Trainer::kPlateauFirstStep && mostSteps <= 1e7))
        throw Error("--most-steps must be from " + std::to_string(Trainer::kPlateauFirstStep) +
                    " to 10000000");
      runOne(*id, args.flag("resume"), static_cast<int>(mostSteps), args.value("device", "cpu"),
             work, records, args.value("commit", "unknown"));
      return 0;
    }
    std::ostringstream section;
    section << "## The paper preset run to its plateau\n\n"
            << "Written by `weft-bench-paper` (`scripts/benchmark.sh paper`) from the runs "
               "recorded in `bench/paper-runs/`, each made by `weft-bench-paper --run` at the "
               "commit and on the machine its row names. The synthetic dress (seed 103, 256x256): "
               "one image (1 frame) and the 8 frames of the fit benchmark. Each fit is the "
               "`paper` preset with `plateau_below` "
            << kPlateau << " (it stops when its training loss changed by less than 1% over "
            << "the last 20% of its steps, from step " << Trainer::kPlateauFirstStep
            << " on; at most " << kMostSteps
            << " steps unless its run was given more), changed as its reading says; `(plateau)`: "
               "it stopped there, `(all)`: it ran every step it was given. The map written is the "
               "best by the smoothed training loss "
               "(docs/method.md). Wall time: preparation, DIS flow, training and writing the "
               "maps, the training on one thread; a run stopped on the way and continued from its "
               "checkpoint (`--resume`) counts the time of every part. Ratios: the fit's score "
               "over the DensePose proxy's on the same clip (below 1: better). docs/method.md "
               "(\"The paper's settings run to the end\") gives the runs stopped by hand and "
               "scored from their checkpoints.\n\nReadings:\n\n";
    for (const Reading& r : readings())
      section << "- `" << r.name << "`: " << r.description << "\n";
    section << "\n" << table(records);
    std::printf("%s", section.str().c_str());
    bench::writeSection(docs / "benchmarks.md", "paper-plateau", section.str());
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "weft-bench-paper: %s\n", e.what());
    return 1;
  }
}
