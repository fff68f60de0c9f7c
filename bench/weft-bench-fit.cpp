// weft-bench-fit: fits the UV map of generated clips with the trainer exactly as `weft-cli fit`
// does (flow by DIS: the generator's flow lies in gt/, which fitting never reads), scores every
// result with the evaluator, and writes the table into docs/benchmarks.md: the default, the
// network and the paper preset on the four synthetic presets, the paper's ablations on the dress,
// and the dress with noisy normals, each with its step count and wall time.
//
// usage: weft-bench-fit [--docs DIR] [--work DIR] [--frames N] [--iters N] [--paper-iters N]
//                       [--commit HASH] [--only TEXT] [--make-clips | --part K/N | --collect]
//                       [--rescore]
// --make-clips only generates the clips; --part K/N then runs every N-th fit (from the K-th) and
// leaves its row in WORK/rows, so that N processes can share the cores; --collect only writes the
// table from WORK/rows; --rescore scores the saved maps again instead of fitting them.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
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
#include "uvfit/FitJob.h"
#include "uvfit/Trainer.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {

struct Run {
  std::string id, clip, method;  // method: proxy, or the preset of a fit with its change
  FitSettings settings;
};

std::vector<Run> plannedRuns(int iters, int paperIters) {
  std::vector<Run> runs;
  auto fit = [&](const std::string& clip, const std::string& method, FitSettings s, int steps) {
    s.iterations = steps;
    s.threads = 1;  // every solver on one thread, as the table says
    runs.push_back({clip + "-" + method, clip, method, s});
  };
  for (const bench::Preset& p : bench::presets()) {
    runs.push_back({std::string(p.name) + "-proxy", p.name, "proxy", {}});
    fit(p.name, "local-global", FitSettings::named("local-global"), 0);
    fit(p.name, "default", FitSettings::named("default"), iters);
    fit(p.name, "network", FitSettings::named("network"), iters);
    fit(p.name, "paper", FitSettings::named("paper"), paperIters);
  }
  FitSettings s = FitSettings::named("default");
  s.geoTerms = GeoTerms::Distance;
  fit("dress", "default, distance terms only", s, iters);
  s = FitSettings::named("default");
  s.geoTerms = GeoTerms::Angle;
  fit("dress", "default, angle term only", s, iters);
  s = FitSettings::named("default");
  s.weightTmp = 0;
  fit("dress", "default, without L_tmp", s, iters);
  s = FitSettings::named("default");
  s.weightProx = 0;
  fit("dress", "default, without L_prox", s, iters);
  // The proxy's weight, measured for each solver: the paper's 0.2 against a gauge-like 0.001.
  s = FitSettings::named("default");
  s.weightProx = 0.001;
  fit("dress", "default, weight_prox 0.001", s, iters);
  fit("tshirt", "default, weight_prox 0.001", s, iters);
  for (const double weight : {0.2, 0.01, 1e-4}) {
    s = FitSettings::named("local-global");
    s.weightProx = weight;
    char name[64];
    std::snprintf(name, sizeof name, "local-global, weight_prox %g", weight);
    fit("dress", name, s, 0);
    fit("tshirt", name, s, 0);
  }
  s = FitSettings::named("local-global");
  s.weightTmp = 0;
  fit("dress", "local-global, without L_tmp", s, 0);
  // The flow links' weight: the 82-frame dress's temporal error fell from 1.247 to 1.214 px at
  // 3000 (benchmarks.md, "speed"); what it costs the garments here.
  s = FitSettings::named("local-global");
  s.weightTmp = 3000;
  for (const bench::Preset& p : bench::presets())
    fit(p.name, "local-global, weight_tmp 3000", s, 0);
  // Folds that hide cloth: the map may jump across fold lines by 40 px per radian of the
  // normal's turn (docs/method.md, "Folds that hide cloth"; tuned on seed 7).
  s = FitSettings::named("local-global");
  s.foldHiddenPx = 40;
  for (const bench::Preset& p : bench::presets())
    fit(p.name, "local-global, fold_hidden_px 40", s, 0);
  runs.push_back({"dress-noisy-proxy", "dress-noisy", "proxy", {}});
  fit("dress-noisy", "local-global", FitSettings::named("local-global"), 0);
  fit("dress-noisy", "default", FitSettings::named("default"), iters);
  return runs;
}

// The run's maps: the proxy's, or its result's uv/.
std::vector<UvMap> mapsOf(const Run& run, const fs::path& work, const Clip& clip) {
  return run.method == "proxy" ? densePoseProxy(clip)
                               : readUvMaps(work / "results" / run.id / "uv", clip);
}

// Scores the run's maps and writes its row, with the wall time and commit it was measured with.
void writeRow(const Run& run, const fs::path& work, const Clip& clip,
              const std::vector<UvMap>& maps, double seconds, const std::string& commit) {
  const std::vector<double> losses =
      run.method == "proxy" ? std::vector<double>{} : bench::lossTrace(work / "results" / run.id);
  const int steps = static_cast<int>(losses.size());
  const bool direct = run.settings.solver == SolverKind::LocalGlobal;
  std::string label = run.method;
  if (steps)
    label += " (" + std::to_string(steps) + (direct ? " iterations, " : " steps, ") +
             std::to_string(int(std::lround(seconds))) + " s)";
  const EvalReport report = evaluate(maps, clip, label, nullptr);
  const nlohmann::json row = {{"clip", run.clip},
                              {"method", run.method},
                              {"row", markdownRow(report, run.clip)},
                              {"uv_cm", report.uvErrorCm},
                              {"geo", report.geometric},
                              {"seconds", seconds},
                              {"steps", steps},
                              {"late_fall", lossFall(losses, 0.1, 0.02)},
                              {"facing_away_share", report.facingAwayShare},
                              {"uv_facing_cm", report.uvErrorFacingCm},
                              {"uv_facing_away_cm", report.uvErrorFacingAwayCm},
                              {"commit", commit}};
  fs::create_directories(work / "rows");
  writeAtomically(work / "rows" / (run.id + ".json"),
                  [&](const fs::path& temporary) { std::ofstream(temporary) << row.dump(1); });
  std::fputs(row["row"].get<std::string>().c_str(), stdout);
  std::fflush(stdout);
}

void runOne(const Run& run, const fs::path& work, const std::string& commit) {
  const Clip clip = Clip::open(work / "clips" / run.clip);
  const auto start = std::chrono::steady_clock::now();
  if (run.method != "proxy") {
    const fs::path result = work / "results" / run.id;
    fs::remove_all(result);
    runFit(clip, run.settings, result, false, nullptr);
  }
  const std::vector<UvMap> maps = mapsOf(run, work, clip);
  writeRow(run, work, clip, maps, bench::secondsSince(start), commit);
}

// Scores a run's saved maps again, as the evaluator scores them now, keeping the wall time and
// the commit its row was measured with: for a score added after the fits were run.
void rescoreOne(const Run& run, const fs::path& work) {
  const fs::path file = work / "rows" / (run.id + ".json");
  std::ifstream in(file);
  if (!in) throw Error(file.string() + ": missing; run the fit first");
  const nlohmann::json old = nlohmann::json::parse(in);
  const Clip clip = Clip::open(work / "clips" / run.clip);
  writeRow(run, work, clip, mapsOf(run, work, clip), old["seconds"].get<double>(),
           old.value("commit", "unknown"));
}

void collect(const std::vector<Run>& runs, const fs::path& work, const fs::path& docs,
             const std::string& commit, int frames) {
  std::ostringstream table, ratios, convergence, back;
  table << markdownHeader();
  ratios << "| clip | method | UV error / proxy's | L_geo / proxy's |\n|---|---|---|---|\n";
  convergence << "| clip | method | steps or iterations | loss fall over the last 10% |\n"
                 "|---|---|---|---|\n";
  std::map<std::string, nlohmann::json> proxy;
  std::vector<nlohmann::json> rows;
  for (const Run& run : runs) {
    std::ifstream in(work / "rows" / (run.id + ".json"));
    if (!in)
      throw Error((work / "rows" / (run.id + ".json")).string() + ": missing; run the fits first");
    rows.push_back(nlohmann::json::parse(in));
    if (run.method == "proxy") proxy[run.clip] = rows.back();
  }
  // The rows of a partial run (--only) keep the commit they were measured at.
  std::map<std::string, std::set<std::string>> methodsAt;
  for (const auto& row : rows)
    methodsAt[row.value("commit", commit)].insert(row["method"].get<std::string>());
  std::string measuredAt = commit, others;
  size_t most = 0;
  for (const auto& [at, methods] : methodsAt)
    if (methods.size() > most) measuredAt = at, most = methods.size();
  for (const auto& [at, methods] : methodsAt) {
    if (at == measuredAt) continue;
    others += others.empty() ? " (except the rows of" : "; and of";
    for (const std::string& m : methods) others += " `" + m + "`,";
    others.back() = ' ';
    others += "measured at `" + at + "`";
  }
  if (!others.empty()) others += ")";
  back << "| clip | method | pixels facing away | UV error cm, facing | UV error cm, facing away "
          "|\n|---|---|---|---|---|\n";
  for (const auto& row : rows) {
    const std::string method = row["method"];
    // Rows measured before the split was scored lack it; the solvers' main rows have it.
    if (!row.contains("facing_away_share") || row["facing_away_share"].is_null() ||
        !(method == "proxy" || method == "default" || method == "local-global" ||
          method == "local-global, fold_hidden_px 40"))
      continue;
    char line[256];
    const auto cm = [&](const char* key) {
      if (row[key].is_null()) return std::string("-");
      char number[32];
      std::snprintf(number, sizeof number, "%.2f", row[key].get<double>());
      return std::string(number);
    };
    std::snprintf(line, sizeof line, "| %s | %s | %.1f%% | %s | %s |\n",
                  row["clip"].get<std::string>().c_str(), method.c_str(),
                  100 * row["facing_away_share"].get<double>(), cm("uv_facing_cm").c_str(),
                  cm("uv_facing_away_cm").c_str());
    back << line;
  }
  for (const auto& row : rows) {
    table << row["row"].get<std::string>();
    if (row["method"] == "proxy") continue;
    const auto& base = proxy.at(row["clip"].get<std::string>());
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %s | %.2f | %.3f |\n",
                  row["clip"].get<std::string>().c_str(), row["method"].get<std::string>().c_str(),
                  row["uv_cm"].get<double>() / base["uv_cm"].get<double>(),
                  row["geo"].get<double>() / base["geo"].get<double>());
    ratios << line;
    std::snprintf(line, sizeof line, "| %s | %s | %d | %.2g%% |\n",
                  row["clip"].get<std::string>().c_str(), row["method"].get<std::string>().c_str(),
                  row["steps"].get<int>(), 100 * row["late_fall"].get<double>());
    convergence << line;
  }
  std::ostringstream section;
  section
      << "## The trainer on the synthetic benchmark\n\n"
      << "Written by `weft-bench-fit` (`scripts/benchmark.sh`) at commit `" << measuredAt << "`"
      << others << " on " << bench::machineDescription() << ". Clips: " << frames
      << " frames at 256x256 px, generator seeds 101-104 (never used while tuning; tuning used "
         "seed 7). "
         "Flow: OpenCV DIS computed by the trainer's preparation (the generator's flow, in gt/, is "
         "not read). "
         "`default` is the field solver, `local-global` the local/global solver (run until it "
         "converges), `network` Weft's network, `paper` the paper's settings (docs/method.md). "
         "Wall time: preparation, training and writing the result, the solvers on one thread "
         "(the preparation and the writing on every core). "
         "`dress-noisy`: the dress "
         "with Gaussian noise of std "
      << bench::kNormalNoise << " added to each normal component.\n\n"
      << table.str() << "\n"
      << ratios.str() << "\n"
      << "How far each fit was from converged when it stopped: the fall of its training loss "
         "over the last 10% of its steps (the mean of the last 2% of the steps against the mean "
         "of the 2% ending at 90%), relative to where it ended. `local-global` stops by itself "
         "when an iteration changes its loss by less than 1e-4. The other presets' losses are "
         "measured on random windows or batches, so their fall is noisy (negative: it rose), and "
         "the field solver's cosine schedule shrinks its steps towards the end, so a small fall "
         "there does not mean converged: on the analytic surfaces ten times its steps still cut "
         "its UV error by a factor of up to 26 (\"solver\", below).\n\n"
      << convergence.str() << "\n"
      << "Cloth that shows its back: the scored pixels whose normal points away from the camera "
         "(cloth folded over, `weft-cli preview --layer facing-away`), and the UV error "
         "(clip-aligned) over them and over the rest. Every fit is one continuous map of the "
         "visible surface with one orientation, which the mirrored cloth there does not have "
         "(docs/method.md, \"The sheet shows its back\"). Rows measured before this split "
         "was scored have it from their saved maps (`--rescore`).\n\n"
      << back.str();
  bench::writeSection(docs / "benchmarks.md", "fit", section.str());
  std::printf("wrote %s\n", (docs / "benchmarks.md").c_str());
}

}  // namespace

int main(int argc, char** argv) {
  reuseLargeBuffers();  // as weft-cli does
  restartWithSingleThreadedMath(argv);
  const weft::cli::Arguments args = weft::cli::parseOrExit(
      argc, argv,
      {"weft-bench-fit",
       {"weft-bench-fit [OPTIONS]"},
       "The 8-frame synthetic benchmark: every preset on four garments, scored against the truth.",
       {{"docs", "DIR", "where benchmarks.md is (default docs)"},
        {"work", "DIR", "clips and results (default the temp folder)"},
        {"frames", "N", "frames per clip (default 8)"},
        {"iters", "N", "steps of the network presets (default 1000)"},
        {"paper-iters", "N", "steps of the paper preset (default 600)"},
        {"part", "K/N", "run the K-th of N parts (to run two halves side by side)"},
        {"collect", "", "only collect the parts' rows into the table"},
        {"only", "TEXT", "run only the fits whose method contains TEXT (the others' rows stay)"},
        {"make-clips", "", "only make the clips"},
        {"rescore", "",
         "score the saved results again (a score added since), keeping their rows' times and "
         "commits"},
        {"commit", "ID", "the commit the table is for"}},
       nullptr});
  fs::path docs = args.value("docs", "docs"),
           work = args.value("work", (fs::temp_directory_path() / "weft-bench-fit").string());
  const int frames = static_cast<int>(args.number("frames", 8)),
            iters =
                static_cast<int>(args.number("iters", 1000)),  // step budgets that fit a session
      paperIters = static_cast<int>(args.number("paper-iters", 600));
  int part = 1, parts = 1;
  if (const auto p = args.value("part");
      p && std::sscanf(p->c_str(), "%d/%d", &part, &parts) != 2) {
    std::fprintf(stderr, "weft-bench-fit: --part needs K/N, not '%s'\n", p->c_str());
    return 2;
  }
  const bool collectOnly = args.flag("collect"), clipsOnly = args.flag("make-clips"),
             rescore = args.flag("rescore");
  const std::string commit = args.value("commit", "unknown");
  try {
    const std::vector<Run> runs = plannedRuns(iters, paperIters);
    if (!collectOnly) {
      bench::makeClips(work / "clips", frames);
      if (clipsOnly) return 0;
      const std::string only = args.value("only", "");
      for (size_t i = 0; i < runs.size(); ++i)
        if (static_cast<int>(i % parts) == part - 1 &&
            runs[i].method.find(only) != std::string::npos)
          rescore ? rescoreOne(runs[i], work) : runOne(runs[i], work, commit);
    }
    if (collectOnly || parts == 1) collect(runs, work, docs, commit, frames);
  } catch (const Error& e) {
    std::fprintf(stderr, "weft-bench-fit: %s\n", e.what());
    return 1;
  }
  return 0;
}
