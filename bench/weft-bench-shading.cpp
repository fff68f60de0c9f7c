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

struct Score {
  double error = 0, seconds = 0;
};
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
      const fs::path path = work / "clips" / preset.name;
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
        const std::vector<Image> given = column == "normals, noisy" ? noisy(normals, preset.seed)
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
    std::printf("wrote %s\n", (docs / "benchmarks.md").c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "weft-bench-shading: %s\n", e.what());
    return 1;
  }
  return 0;
}
