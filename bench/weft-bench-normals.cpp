// weft-bench-normals: whether a built-in guess of the normals, for clips that have none, is worth
// offering: the silhouette inflation below against flat (0, 0, 1) normals, by their angular error
// against the synthetic clips' true normals and the UV error of a fit made with them instead of the
// true normals. Weft offers it only if it wins on both; it does not (docs/ingest.md). Writes the
// table into docs/benchmarks.md.
//
// usage: weft-bench-normals [--docs DIR] [--work DIR] [--iters N] [--commit HASH]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>

#include "BenchClips.h"
#include "BenchReport.h"
#include "CommandTable.h"
#include "clip/Clip.h"
#include "common/Error.h"
#include "common/LargeBuffers.h"
#include "eval/Evaluator.h"
#include "io/ImageIO.h"
#include "uvfit/FitJob.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {

// The garment's silhouette inflated into a rounded height field (each pixel raised on a circular
// profile of the garment's half-width by its distance to the mask's edge, then smoothed), and that
// surface's normals (x right, y up, z towards the camera). A relief from the luminance's local
// detail on top, as texture tools make normal maps from photographs, made the angle worse on every
// preset while tuning (the prints read as relief), so it is not here.
Image estimateNormalsFromSilhouette(const Image& mask) {
  const int w = mask.width, h = mask.height;
  cv::Mat inside(h, w, CV_8U), distance;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) inside.at<uint8_t>(y, x) = mask.at(x, y) >= 0.5f ? 255 : 0;
  cv::distanceTransform(inside, distance, cv::DIST_L2, 5);
  double radius = 0;
  cv::minMaxLoc(distance, nullptr, &radius);
  radius = std::max(radius, 1.0);
  cv::Mat height(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double d = std::min<double>(distance.at<float>(y, x), radius);
      height.at<float>(y, x) = static_cast<float>(std::sqrt(std::max(0.0, d * (2 * radius - d))));
    }
  cv::GaussianBlur(height, height, cv::Size(),
                   0.02 * std::max(w, h));  // no ridge on the medial axis
  cv::Mat gx, gy;
  cv::Sobel(height, gx, CV_32F, 1, 0, 3, 1.0 / 8);
  cv::Sobel(height, gy, CV_32F, 0, 1, 3, 1.0 / 8);
  Image n = Image::make(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!inside.at<uint8_t>(y, x)) continue;
      // The surface z = height(x, y) seen from the front: n ~ (-dz/dx, dz/dy, 1) with y up.
      const double nx = -gx.at<float>(y, x), ny = gy.at<float>(y, x),
                   len = std::sqrt(nx * nx + ny * ny + 1);
      n.at(x, y, 0) = static_cast<float>(nx / len);
      n.at(x, y, 1) = static_cast<float>(ny / len);
      n.at(x, y, 2) = static_cast<float>(1 / len);
    }
  return n;
}

// Mean angle in degrees between the visible side of the true normals and `estimate`.
double angularError(const Clip& clip, bool flat) {
  double sum = 0;
  size_t n = 0;
  for (int t = 0; t < clip.frameCount(); ++t) {
    const Image mask = clip.mask(t), truth = clip.normals(t);
    const Image estimate = flat ? Image() : estimateNormalsFromSilhouette(mask);
    for (int y = 0; y < mask.height; ++y)
      for (int x = 0; x < mask.width; ++x) {
        if (mask.at(x, y) < 0.5f) continue;
        const double side = truth.at(x, y, 2) < 0 ? -1 : 1;
        double dot = 0;
        for (int c = 0; c < 3; ++c)
          dot += side * truth.at(x, y, c) * (flat ? (c == 2 ? 1.0 : 0.0) : estimate.at(x, y, c));
        sum += std::acos(std::clamp(dot, -1.0, 1.0)), ++n;
      }
  }
  return n ? sum / n * 180 / M_PI : 0;
}

// A copy of the clip whose normals are flat or estimated; gt/ stays, for scoring.
fs::path withNormals(const fs::path& clip, const fs::path& to, bool flat) {
  fs::remove_all(to);
  fs::create_directories(to.parent_path());
  fs::copy(clip, to, fs::copy_options::recursive);
  const Clip c = Clip::open(to);
  for (int t = 0; t < c.frameCount(); ++t) {
    const Image mask = c.mask(t);
    Image n = flat ? Image::make(mask.width, mask.height, 3) : estimateNormalsFromSilhouette(mask);
    if (flat)
      for (size_t p = 0; p < mask.pixels.size(); ++p) n.pixels[3 * p + 2] = 1;
    writeImage(to / "normals" / frameFileName(c.frameNumber(t), ".exr"), n, PixelType::Float);
  }
  return to;
}

double fitError(const fs::path& clipFolder, const fs::path& result, int iters) {
  const Clip clip = Clip::open(clipFolder);
  FitSettings s = FitSettings::named("default");
  s.iterations = iters;
  fs::remove_all(result);
  runFit(clip, s, result, false, nullptr);
  return evaluate(readUvMaps(result / "uv", clip), clip, "fit", nullptr).uvErrorCm;
}

}  // namespace

int main(int argc, char** argv) {
  reuseLargeBuffers();  // as weft-cli does
  const weft::cli::Arguments args = weft::cli::parseOrExit(
      argc, argv,
      {"weft-bench-normals",
       {"weft-bench-normals [OPTIONS]"},
       "What a fit gives without real normals: the fallbacks against the true normals.",
       {{"docs", "DIR", "where benchmarks.md is (default docs)"},
        {"work", "DIR", "clips and results (default /tmp/weft-bench-fit)"},
        {"iters", "N", "fit steps (default 400)"},
        {"commit", "ID", "the commit the table is for"}},
       nullptr});
  const fs::path docs = args.value("docs", "docs"),
                 work = args.value("work", "/tmp/weft-bench-fit");
  const std::string commit = args.value("commit", "unknown");
  const int iters = static_cast<int>(args.number("iters", 400));
  try {
    bench::makeClips(work / "clips", 8);
    std::ostringstream table;
    double sums[4] = {0, 0, 0, 0};
    for (const bench::Preset& preset : bench::presets()) {
      const fs::path clip = work / "clips" / preset.name;
      const Clip c = Clip::open(clip);
      const double angleFlat = angularError(c, true), angleSilhouette = angularError(c, false);
      const double uvFlat = fitError(withNormals(clip, work / "normals-flat" / preset.name, true),
                                     work / "normals-flat-fit", iters);
      const double uvSilhouette =
          fitError(withNormals(clip, work / "normals-silhouette" / preset.name, false),
                   work / "normals-silhouette-fit", iters);
      char row[300];
      std::snprintf(row, sizeof row, "| %s | %.1f | %.1f | %.2f | %.2f |\n", preset.name, angleFlat,
                    angleSilhouette, uvFlat, uvSilhouette);
      table << row;
      std::fputs(row, stdout);
      sums[0] += angleFlat, sums[1] += angleSilhouette, sums[2] += uvFlat, sums[3] += uvSilhouette;
    }
    const double k = static_cast<double>(bench::presets().size());
    char mean[300];
    std::snprintf(mean, sizeof mean, "| mean | %.1f | %.1f | %.2f | %.2f |\n", sums[0] / k,
                  sums[1] / k, sums[2] / k, sums[3] / k);
    table << mean;
    std::ostringstream section;
    section
        << "## Fallback normals against flat normals\n\n"
        << "Written by `weft-bench-normals` (`scripts/benchmark.sh normals`) at commit `" << commit
        << "` on " << bench::machineDescription()
        << ", one thread. The benchmark clips (seeds 101-104, 8 frames, 256 px) "
           "with their normals replaced by flat (0, 0, 1) normals or by the silhouette inflation "
           "(not offered: see docs/ingest.md); angular error against the visible side of the true "
           "normals, and the UV error (cm, clip-aligned) of a "
        << iters
        << "-step default fit made with them (with the true normals see the \"fit\" table).\n\n"
        << "| clip | angle flat (deg) | angle silhouette (deg) | UV cm, flat | UV cm, silhouette "
           "|\n"
        << "|---|---|---|---|---|\n"
        << table.str();
    bench::writeSection(docs / "benchmarks.md", "normals", section.str());
    std::fputs(mean, stdout);
    std::printf("wrote %s\n", (docs / "benchmarks.md").c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "weft-bench-normals: %s\n", e.what());
    return 1;
  }
  return 0;
}
