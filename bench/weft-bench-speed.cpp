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
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "BenchReport.h"
#include "CommandTable.h"
#include "clip/Clip.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "common/LargeBuffers.h"
#include "common/Process.h"
#include "eval/Evaluator.h"
#include "eval/Procrustes.h"
#include "prepare/DensePoseProxy.h"
#include "prepare/PreparedClip.h"
#include "synth/SynthJob.h"
#include "uvfit/FitJob.h"
#include "uvfit/Trainer.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {

constexpr unsigned kSeed = 103;  // the dress's benchmark seed (never used while tuning)
// glibc (2.35 and later) then asks for transparent huge pages for what malloc maps, where the
// kernel grants them on request (its "madvise" mode, Debian's default): a fresh process faults
// its memory in 2 MiB at a time instead of 4 KiB.
const std::string kHugePages = "GLIBC_TUNABLES=glibc.malloc.hugetlb=1";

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

Run fit(const Clip& clip, const std::string& name, const FitSettings& settings,
        const fs::path& result) {
  fs::remove_all(result);  // a cold start: no checkpoint, no flow cache
  resetPeakMemory();
  const auto start = std::chrono::steady_clock::now();
  runFit(clip, settings, result, false, bench::progressLine(name));
  // The steps it ran (a direct solver stops when it has converged).
  const int steps = static_cast<int>(bench::lossTrace(result).size());
  Run r{name, steps, bench::secondsSince(start), peakMemoryGiB(), {}};
  std::fprintf(stderr, "\n");
  r.scores = evaluate(readUvMaps(result / "uv", clip), clip, name, nullptr);
  return r;
}

// The preset as a user runs it: `weft-cli fit` in a fresh process, with `environment` added to
// ours and `more` arguments; its peak memory is its own (runProgram). The rows fitted here share
// this process, whose later fits reuse the memory that the first one faulted in.
Run freshProcess(const Clip& clip, const std::string& name, const std::string& preset,
                 const fs::path& result, const std::vector<std::string>& environment = {},
                 const std::vector<std::string>& more = {}) {
  fs::remove_all(result);
  const std::string cli = (fs::canonical("/proc/self/exe").parent_path() / "weft-cli").string();
  std::vector<std::string> args{cli,    "fit",   clip.folder().string(), "--preset",
                                preset, "--out", result.string()};
  args.insert(args.end(), more.begin(), more.end());
  const auto start = std::chrono::steady_clock::now();
  const ProgramRun run = runProgram(args, false, environment);
  if (run.status != 0) throw Error(cli + " fit " + clip.folder().string() + ": failed");
  Run r{name,
        static_cast<int>(bench::lossTrace(result).size()),
        bench::secondsSince(start),
        run.peakMemoryKiB / double(1 << 20),
        {}};
  r.scores = evaluate(readUvMaps(result / "uv", clip), clip, name, nullptr);
  return r;
}

// What a map that follows the visible surface exactly can reach on this clip. Where neighbouring
// pixels' true UV differs by more than kHiddenStep px, a fold hides cloth between them, which no
// map fitted to the visible normals can know about: the truth with each such step replaced by the
// one the normals show, re-integrated from its steps in least squares (conjugate gradients, pinned
// weakly to the truth), scored frame-aligned like the fits. Also returns the hidden steps' share of
// the truth's arc length.
constexpr double kHiddenStep = 5;

struct ClosedFolds {
  double uvFrameCm = 0;
  double hiddenShare = 0;
  std::vector<UvMap> maps;  //!< the closed truth, each frame at its alignment to the truth
};

ClosedFolds closedFolds(const Clip& clip) {
  const std::vector<UvMap> truth = readUvMaps(clip.folder() / "gt/uv", clip);
  ClosedFolds result;
  result.maps = truth;
  double hidden = 0, arc = 0;
  for (size_t t = 0; t < truth.size(); ++t) {
    const UvMap& m = truth[t];
    const Image normals = clip.normals(static_cast<int>(t));
    const int w = m.width, h = m.height;
    std::vector<int> index(size_t(w) * h, -1);
    std::vector<std::pair<int, int>> pixels;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (m.at(x, y, 3) >= 0.5f)
          index[size_t(y) * w + x] = static_cast<int>(pixels.size()), pixels.push_back({x, y});
    struct Step {
      int from, to;
      double d[2];
    };
    std::vector<Step> steps;
    for (const auto& [x, y] : pixels)
      for (int axis = 0; axis < 2; ++axis) {
        const int nx = x + (axis == 0), ny = y + (axis == 1);
        if (nx >= w || ny >= h || index[size_t(ny) * w + nx] < 0 ||
            m.at(nx, ny, 2) != m.at(x, y, 2))
          continue;
        Step s{index[size_t(y) * w + x],
               index[size_t(ny) * w + nx],
               {m.at(nx, ny, 0) - m.at(x, y, 0), m.at(nx, ny, 1) - m.at(x, y, 1)}};
        const double length = std::hypot(s.d[0], s.d[1]);
        arc += length;
        if (length > kHiddenStep) {
          // The visible arc length of one pixel along this axis: sqrt(1 + (n_axis / n_z)^2).
          auto visible = [&](int px, int py) {
            const double a = normals.at(px, py, axis),
                         z = std::max(std::fabs(double(normals.at(px, py, 2))), 0.2);
            return std::sqrt(1 + a * a / (z * z));
          };
          const double shown = std::min(kHiddenStep, 0.5 * (visible(x, y) + visible(nx, ny)));
          hidden += length - shown;
          s.d[0] *= shown / length, s.d[1] *= shown / length;
        }
        steps.push_back(s);
      }
    const size_t n = pixels.size();
    const double pin = 1e-4;
    std::vector<double> degree(n, pin);
    for (const Step& s : steps) degree[s.from] += 1, degree[s.to] += 1;
    auto apply = [&](const std::vector<double>& v, std::vector<double>& out) {
      for (size_t i = 0; i < n; ++i) out[i] = degree[i] * v[i];
      for (const Step& s : steps) out[s.from] -= v[s.to], out[s.to] -= v[s.from];
    };
    std::vector<double> closed[2];
    for (int c = 0; c < 2; ++c) {
      std::vector<double> x(n), b(n), r(n), p(n), ap(n);
      for (size_t i = 0; i < n; ++i)
        x[i] = m.at(pixels[i].first, pixels[i].second, c), b[i] = pin * x[i];
      for (const Step& s : steps) b[s.to] += s.d[c], b[s.from] -= s.d[c];
      apply(x, ap);
      double rr = 0;
      for (size_t i = 0; i < n; ++i) r[i] = b[i] - ap[i], p[i] = r[i], rr += r[i] * r[i];
      for (int iteration = 0; iteration < 5000 && rr > 1e-10; ++iteration) {
        apply(p, ap);
        double pap = 0, next = 0;
        for (size_t i = 0; i < n; ++i) pap += p[i] * ap[i];
        const double alpha = rr / pap;
        for (size_t i = 0; i < n; ++i)
          x[i] += alpha * p[i], r[i] -= alpha * ap[i], next += r[i] * r[i];
        for (size_t i = 0; i < n; ++i) p[i] = r[i] + next / rr * p[i];
        rr = next;
      }
      closed[c] = std::move(x);
    }
    std::map<int, ProcrustesFit> fits;
    for (size_t i = 0; i < n; ++i) {
      const auto [x, y] = pixels[i];
      fits[int(m.at(x, y, 2))].add(closed[0][i], closed[1][i], m.at(x, y, 0), m.at(x, y, 1));
    }
    std::map<int, Similarity> align;
    for (const auto& [chart, fit] : fits) align[chart] = fit.solve();
    double error = 0;
    for (size_t i = 0; i < n; ++i) {
      const auto [x, y] = pixels[i];
      double qx, qy;
      align[int(m.at(x, y, 2))].apply(closed[0][i], closed[1][i], qx, qy);
      error += std::hypot(qx - m.at(x, y, 0), qy - m.at(x, y, 1));
      result.maps[t].at(x, y, 0) = static_cast<float>(qx);
      result.maps[t].at(x, y, 1) = static_cast<float>(qy);
    }
    result.uvFrameCm += n ? error / n * clip.settings().cmPerPixel.value_or(1) / truth.size() : 0;
  }
  result.hiddenShare = arc > 0 ? hidden / arc : 0;
  return result;
}

// The default fit started from given maps instead of the proxy (`L_prox` then holds it to them),
// with the `L_tmp` weight given: where the method's own losses take a map that already follows
// the visible surface. No tracking, since the start already sits where the truth is.
Run fitFrom(const Clip& clip, const std::vector<UvMap>& start, double weightTmp,
            const std::string& name, const fs::path& cache, const fs::path& checkpoint) {
  FitSettings settings = FitSettings::named("default");
  settings.proxyAlongFlow = false;
  settings.weightTmp = weightTmp;
  PreparedClip prepared = PreparedClip::prepare(clip, settings.preparation(), cache, nullptr);
  startFromMaps(prepared, start);
  Trainer trainer(std::move(prepared), settings);
  fs::remove(checkpoint);
  trainer.run(checkpoint, bench::progressLine(name));
  std::fprintf(stderr, "\n");
  Run r{name, settings.stepsFor(clip.frameCount()), 0, 0, {}};
  r.scores = evaluate(trainer.uvMaps(clip), clip, r.name, nullptr);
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
  const weft::cli::Arguments args = weft::cli::parseOrExit(
      argc, argv,
      {"weft-bench-speed",
       {"weft-bench-speed [OPTIONS]"},
       "The 82-frame dress: the default fit's time, memory and scores against the proxy and the "
       "paper preset.",
       {{"work", "DIR", "clips and results (default /tmp/weft-bench-speed)"},
        {"docs", "DIR", "where benchmarks.md is (default docs)"},
        {"record", "FILE", "the paper preset's recorded run (default bench/paper-dress-82.json)"},
        {"run-paper", "", "run the paper preset's fit (hours) and record it"},
        {"commit", "ID", "the commit the table is for"}},
       nullptr});
  const fs::path work = args.value("work", "/tmp/weft-bench-speed"),
                 docs = args.value("docs", "docs"),
                 record = args.value("record", "bench/paper-dress-82.json");
  const std::string commit = args.value("commit", "unknown");
  const bool runPaper = args.flag("run-paper");
  try {
    fs::create_directories(work);
    const Clip clip = Clip::open(synthClip(work / "dress-82", 82));
    if (runPaper) {
      const Run paper = fit(clip, "paper", FitSettings::named("paper"), work / "paper");
      writeTextAtomically(record, toJson(paper, commit).dump(2) + "\n");
      std::printf("wrote %s\n", record.c_str());
      return 0;
    }
    if (!fs::exists(record))
      throw Error(record.string() + ": no paper run recorded (run with --run-paper once)");
    const nlohmann::json paperJson = nlohmann::json::parse(readTextFile(record));
    const Run paper = fromJson(paperJson);
    const Run fast = fit(clip, "default", FitSettings::named("default"), work / "default");
    FitSettings oneThread = FitSettings::named("local-global");
    oneThread.threads = 1;
    const Run direct = fit(clip, "local-global, 1 thread", oneThread, work / "local-global-1");
    const Run directAll = fit(clip, "local-global (every core)", FitSettings::named("local-global"),
                              work / "local-global");
    FitSettings foldJumps = FitSettings::named("local-global");
    foldJumps.foldHiddenPx = 40;
    const Run directFolds = fit(clip, "local-global, fold_hidden_px 40 (every core)", foldJumps,
                                work / "local-global-folds");
    // As a clip too long for one system is solved (docs/method.md), in a process of its own, so
    // that its peak is its own.
    writeTextAtomically(work / "windows.json", "{\"window_frames\": 21}\n");
    const Run directWindows = freshProcess(
        clip, "local-global, window_frames 21 (every core), a fresh weft-cli fit", "local-global",
        work / "local-global-21", {}, {"--settings", (work / "windows.json").string()});
    const Run directFresh = freshProcess(clip, "local-global (every core), a fresh weft-cli fit",
                                         "local-global", work / "local-global-cli");
    const Run directHuge =
        freshProcess(clip, "local-global (every core), a fresh weft-cli fit, huge pages",
                     "local-global", work / "local-global-cli", {kHugePages});
    Run proxy{"DensePose proxy", 0, 0, 0, evaluate(densePoseProxy(clip), clip, "proxy", nullptr)};

    // One frame alone: when the first live map arrives and how far it is from the final one.
    const Clip one = Clip::open(synthClip(work / "dress-1", 1));
    fs::remove_all(work / "one");
    // The GUI's live view draws what a peek sees; the last one within a second is the preview then.
    double previewAt = -1, previewUv = 0;
    const auto start = std::chrono::steady_clock::now();
    FitPeek peek{0.1, [&](const Trainer& trainer) {
                   const double now = bench::secondsSince(start);
                   if (now > 1.0) return;
                   previewAt = now;
                   previewUv = evaluate({trainer.uvMap(one, 0)}, one, "peek", nullptr).uvErrorCm;
                 }};
    runFit(one, FitSettings::named("default"), work / "one", false, nullptr, {}, peek);
    const double oneSeconds = bench::secondsSince(start);
    const double oneUv = evaluate(readUvMaps(work / "one/uv", one), one, "one", nullptr).uvErrorCm;
    const double oneProxy = evaluate(densePoseProxy(one), one, "proxy", nullptr).uvErrorCm;

    std::ostringstream table;
    char time[64];
    std::snprintf(time, sizeof time, "%.0f", fast.seconds);
    table << row(fast, time);
    std::snprintf(time, sizeof time, "%.1f", direct.seconds);
    table << row(direct, time);
    std::snprintf(time, sizeof time, "%.1f", directAll.seconds);
    table << row(directAll, time);
    std::snprintf(time, sizeof time, "%.1f", directFolds.seconds);
    table << row(directFolds, time);
    std::snprintf(time, sizeof time, "%.1f", directWindows.seconds);
    table << row(directWindows, time);
    std::snprintf(time, sizeof time, "%.1f", directFresh.seconds);
    table << row(directFresh, time);
    std::snprintf(time, sizeof time, "%.1f", directHuge.seconds);
    table << row(directHuge, time);
    std::snprintf(time, sizeof time, "%.0f (commit %s%s)", paper.seconds,
                  paperJson.value("commit", "?").c_str(),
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
            << "` on " << bench::machineDescription()
            << ", one thread of math unless the row says otherwise (the preparation, its flow and "
               "the writing of the maps run on every core). The fits run one after another in "
               "this process, except the rows that say `weft-cli`: the whole command in a fresh "
               "process, as a user runs it, start-up included; the fits here reuse memory that "
               "the first one faulted in, where a fresh process faults in its own, 4 KiB at a "
               "time. `huge pages`: the same command with `"
            << kHugePages
            << "` in its environment, so that glibc asks the kernel for 2 MiB pages "
               "(README, Command line). The synthetic dress (seed "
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
    std::snprintf(
        single, sizeof single,
        "\nOne frame alone (the same dress, 1 frame, from a cold start): the default fit took "
        "%.1f s in all. The live map (a peek every 0.1 s, as the GUI's view draws it) at %.2f s, "
        "the last within the first second: UV error %.2f cm; the final map %.2f cm; the proxy %.2f "
        "cm.\n",
        oneSeconds, previewAt, previewUv, oneUv, oneProxy);
    section << single;
    const ClosedFolds floor = closedFolds(clip);
    char folds[900];
    std::snprintf(
        folds, sizeof folds,
        "\nHidden cloth: on this dress, %.0f%% of the truth's arc length between neighbouring "
        "pixels lies in "
        "steps of more than %.0f px, where a fold hides cloth that no map fitted to the visible "
        "normals "
        "can know about. The truth with those steps closed to what the normals show (re-integrated "
        "in least squares) scores %.2f cm frame-aligned: about the least a map that follows the "
        "visible "
        "surface exactly could reach; half the proxy's clip-aligned error is %.2f cm.\n",
        100 * floor.hiddenShare, kHiddenStep, floor.uvFrameCm, 0.5 * proxy.scores.uvErrorCm);
    section << folds;
    // Where the method's losses take that map (after the timed fits, so as not to disturb them).
    const fs::path cache = work / "default/cache";
    const Run settled = fitFrom(clip, floor.maps, FitSettings::named("default").weightTmp,
                                "default from the floor", cache, work / "floor.pt");
    const Run geoOnly = fitFrom(clip, floor.maps, 0, "default without L_tmp from the floor", cache,
                                work / "floor.pt");
    char losses[900];
    std::snprintf(
        losses, sizeof losses,
        "\nThe losses move away from it: the default fit started from those maps (its proxy "
        "replaced by them, so that `L_prox` holds it there) ends at %.2f cm clip-aligned (%.2f "
        "frame-aligned), %.2fx the proxy's; without `L_tmp` (`L_geo` against `L_prox`) at %.2f "
        "(%.2f), %.2fx. The minimum of the method's losses near the best visible map lies above "
        "half the proxy's error on this dress.\n",
        settled.scores.uvErrorCm, settled.scores.uvErrorFrameCm,
        settled.scores.uvErrorCm / proxy.scores.uvErrorCm, geoOnly.scores.uvErrorCm,
        geoOnly.scores.uvErrorFrameCm, geoOnly.scores.uvErrorCm / proxy.scores.uvErrorCm);
    section << losses;
    if (paperJson.contains("note"))
      section << "\nThe paper preset's run: " << paperJson["note"].get<std::string>() << ".\n";
    bench::writeSection(docs / "benchmarks.md", "speed", section.str());
    std::fputs(section.str().c_str(), stdout);
  } catch (const Error& e) {
    std::fprintf(stderr, "weft-bench-speed: %s\n", e.what());
    return 1;
  }
  return 0;
}
