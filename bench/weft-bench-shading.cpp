// weft-bench-shading: scores every shading estimate against the synthetic clips' true shading
// (the error shadingError reports: mean absolute difference over garment pixels after the best
// scale), on the benchmark clips of weft-bench-fit, and writes the table into docs/benchmarks.md.
// The normals-based estimate is also scored with degraded normals, the way a normal estimator
// would deliver them: with per-pixel noise, and blurred (fine wrinkles lost).
//
// usage: weft-bench-shading [--docs DIR] [--work DIR] [--frames N] [--commit HASH]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "BenchClips.h"
#include "BenchReport.h"
#include "CommandTable.h"
#include "clip/Clip.h"
#include "color/ColorConfig.h"
#include "common/Error.h"
#include "common/LargeBuffers.h"
#include "io/ImageIO.h"
#include "prepare/Shading.h"
#include "synth/SynthJob.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {
constexpr double kBlurPixels = 2.0;  // the std of the blur of the "blurred normals" column

void renormalise(Image& n) {
  for (size_t p = 0; p + 2 < n.pixels.size(); p += 3) {
    float* v = &n.pixels[p];
    const float len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (len > 1e-6f)
      for (int c = 0; c < 3; ++c) v[c] /= len;
  }
}

std::vector<Image> noisy(std::vector<Image> normals, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<float> noise(0.0f, static_cast<float>(bench::kNormalNoise));
  for (Image& n : normals) {
    for (float& v : n.pixels)
      if (v != 0) v += noise(random);
    renormalise(n);
  }
  return normals;
}

std::vector<Image> blurred(std::vector<Image> normals) {
  for (Image& n : normals) {
    cv::Mat m(n.height, n.width, CV_32FC3, n.pixels.data());
    cv::GaussianBlur(m, m, cv::Size(),
                     kBlurPixels);  // the background's zero vectors add no direction
    renormalise(n);
  }
  return normals;
}

// One row of the table: every column's estimate of the clip at `path` against its true shading.
std::string scoreRow(const fs::path& path, const bench::Preset& preset,
                     const std::vector<std::string>& columns,
                     std::map<std::string, double>& seconds, int& framesScored) {
  const auto colors = ColorConfig::builtIn();
  std::ostringstream table;
  const Clip clip = Clip::open(path);
  std::vector<Image> linear, masks, truth, normals;
  std::vector<UvMap> uv;
  for (int t = 0; t < clip.frameCount(); ++t) {
    Image f = clip.frame(t);
    colors->convert(f, clip.settings().colorSpace, colors->linearSpace());
    linear.push_back(std::move(f));
    masks.push_back(clip.mask(t));
    normals.push_back(clip.normals(t));
    truth.push_back(readImage(path / "gt/shading" / (frameFileName(t, "") + ".exr")));
    uv.push_back(readImage(path / "gt/uv" / (frameFileName(t, "") + ".exr")));
  }
  framesScored += clip.frameCount();
  table << "| " << preset.name;
  for (const std::string& column : columns) {
    const std::string method = column.rfind("normals", 0) == 0 ? "normals" : column;
    const std::vector<Image> given = column == "normals, noisy"     ? noisy(normals, preset.seed)
                                     : column == "normals, blurred" ? blurred(normals)
                                                                    : normals;
    const auto start = std::chrono::steady_clock::now();
    const std::vector<Image> estimate =
        estimateShading(linear, masks, uv, given, parseEnum<ShadingMethod>(method), nullptr);
    seconds[column] +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    char cell[32];
    std::snprintf(cell, sizeof cell, " | %.3f", shadingError(estimate, truth, masks));
    table << cell;
  }
  table << " |\n";
  return table.str();
}
}  // namespace

int main(int argc, char** argv) {
  reuseLargeBuffers();  // as weft-cli does
  const weft::cli::Arguments args =
      weft::cli::parseOrExit(argc, argv,
                             {"weft-bench-shading",
                              {"weft-bench-shading [OPTIONS]"},
                              "The shading estimates against the synthetic clips' true shading.",
                              {{"docs", "DIR", "where benchmarks.md is (default docs)"},
                               {"work", "DIR", "clips and results (default /tmp/weft-bench-fit)"},
                               {"frames", "N", "frames per clip (default 8)"},
                               {"commit", "ID", "the commit the table is for"}},
                              nullptr});
  const fs::path docs = args.value("docs", "docs"),
                 work = args.value("work", "/tmp/weft-bench-fit");
  const std::string commit = args.value("commit", "unknown");
  const int frames = static_cast<int>(args.number("frames", 8));
  try {
    bench::makeClips(work / "clips", frames);
    const auto colors = ColorConfig::builtIn();
    const std::vector<std::string> columns{"constant",        "blurred-luminance", "bilateral",
                                           "texture-median",  "normals",           "normals, noisy",
                                           "normals, blurred"};
    std::ostringstream table;
    std::map<std::string, double> seconds;
    int framesScored = 0;
    for (const bench::Preset& preset : bench::presets()) {
      table << scoreRow(work / "clips" / preset.name, preset, columns, seconds, framesScored);
      std::printf("%s done\n", preset.name);
    }
    table << "| ms per frame";
    for (const std::string& column : columns) {
      char cell[32];
      std::snprintf(cell, sizeof cell, " | %.0f", 1000 * seconds[column] / framesScored);
      table << cell;
    }
    table << " |\n";
    std::ostringstream section;
    section << "## Shading estimates against the true shading\n\n"
            << "Written by `weft-bench-shading` (`scripts/benchmark.sh shading`) at commit `"
            << commit << "` on " << bench::machineDescription()
            << ", one thread. The benchmark clips (seeds 101-104, " << frames
            << " frames, 256 px); the error is the mean absolute difference to the true shading "
               "over garment pixels "
               "after the one scale that fits best (the true shading runs from 0.3 to 1). "
               "texture-median reads the "
               "true UV maps (its best case). `normals, noisy`: Gaussian noise of std "
            << bench::kNormalNoise
            << " on each normal component; `normals, blurred`: the normal maps blurred by a "
            << kBlurPixels
            << " px Gaussian. The clips are rendered with Lambertian shading of exactly the "
               "normals they come with "
               "(no cast shadows), which is the normals method's best case; real footage has no "
               "true shading to score against.\n\n"
            << "| clip |";
    for (const std::string& column : columns) section << " " << column << " |";
    section << "\n|---|";
    for (size_t i = 0; i < columns.size(); ++i) section << "---|";
    section << "\n" << table.str();
    std::fputs(table.str().c_str(), stdout);
    bench::writeSection(docs / "benchmarks.md", "shading", section.str());

    // Weiss's method needs the light to move over the cloth: the same clips under a moving key.
    std::ostringstream moving;
    std::map<std::string, double> movingSeconds;
    int movingFrames = 0;
    for (const bench::Preset& preset : bench::presets()) {
      const fs::path path = work / "moving-light" / preset.name;
      if (!fs::exists(path / "clip.json")) {
        SynthSettings s = bench::synthSettings(preset, frames, 256);
        s.light = "moving";
        runSynth(s, path, nullptr);
      }
      moving << scoreRow(path, preset, columns, movingSeconds, movingFrames);
      std::printf("%s under a moving light done\n", preset.name);
    }
    std::ostringstream movingSection;
    movingSection << "## Shading estimates under a moving light\n\n"
                  << "Written by `weft-bench-shading` at commit `" << commit
                  << "`, as the table above, on the same clips made with `weft-cli synth --light "
                     "moving`: a white key that sweeps from 60 degrees left of the view at the "
                     "first frame to 60 degrees right at the last, the ambient as before. Weiss's "
                     "method (texture-median) gets what it needs here: the shading moves over "
                     "each point of the cloth while its albedo stays.\n\n"
                  << "| clip |";
    for (const std::string& column : columns) movingSection << " " << column << " |";
    movingSection << "\n|---|";
    for (size_t i = 0; i < columns.size(); ++i) movingSection << "---|";
    movingSection << "\n" << moving.str();
    std::fputs(moving.str().c_str(), stdout);
    bench::writeSection(docs / "benchmarks.md", "shading-moving", movingSection.str());
    std::printf("wrote %s\n", (docs / "benchmarks.md").c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "weft-bench-shading: %s\n", e.what());
    return 1;
  }
  return 0;
}
