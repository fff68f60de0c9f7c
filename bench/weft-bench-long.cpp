// weft-bench-long: long 1080p clips through every job as a user runs them, each job a fresh
// weft-cli process: the import of an H.264 video and of its mask and normal sequences, the fit
// (preparation, DIS flow, the default solver), the render to H.264 and the export of the matte
// pass. For each clip length: every job's wall time and peak memory, and the disk the clip, the
// fit's caches and the outputs take; so whether time grows linearly with the frames and memory
// stays flat can be read off one table.
//
// usage: weft-bench-long [--frames N,N,...] [--work DIR] [--docs DIR] [--commit HASH] [--keep]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "BenchReport.h"
#include "CommandTable.h"
#include "clip/Clip.h"
#include "common/Error.h"
#include "common/Parallel.h"
#include "common/Process.h"
#include "io/Image.h"
#include "io/ImageIO.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {

constexpr int kWidth = 1920, kHeight = 1080;
constexpr double kPi = 3.14159265358979323846;

// A garment (an ellipse of about 40% of the frame) that sways across the frame and turns a
// little, with a striped print and folds that travel with the cloth, lit from the upper left,
// in front of a still, textured wall: frame t's colour, mask and normals.
struct GeneratedFrame {
  Image colour, mask, normals;
};
GeneratedFrame generateFrame(int t) {
  GeneratedFrame f{Image::make(kWidth, kHeight, 3), Image::make(kWidth, kHeight, 1),
                   Image::make(kWidth, kHeight, 3)};
  const double phase = 2 * kPi * t / 96.0;
  const double cx = 0.5 * kWidth + 0.12 * kWidth * std::sin(phase), cy = 0.52 * kHeight,
               turn = 0.08 * std::sin(0.7 * phase);
  const double c = std::cos(turn), s = std::sin(turn);
  parallelFor(kHeight, [&](int y) {
    for (int x = 0; x < kWidth; ++x) {
      // Cloth coordinates: the pixel in the garment's own turning frame.
      const double dx = x - cx, dy = y - cy;
      const double u = c * dx + s * dy, v = -s * dx + c * dy;
      const double ex = u / (0.28 * kWidth), ey = v / (0.45 * kHeight);
      const double wall = 0.35 + 0.1 * std::sin(x / 37.0) * std::sin(y / 53.0);
      if (ex * ex + ey * ey > 1) {
        for (int k = 0; k < 3; ++k) f.colour.at(x, y, k) = static_cast<float>(wall);
        continue;
      }
      f.mask.at(x, y) = 1;
      const double fold = std::sin(u / 28.0 + 0.3 * std::sin(v / 90.0));
      double nx = ex + 0.25 * fold, ny = -ey, nz = std::sqrt(std::max(0.05, 1 - ex * ex - ey * ey));
      const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
      nx /= len, ny /= len, nz /= len;
      f.normals.at(x, y, 0) = static_cast<float>(nx);
      f.normals.at(x, y, 1) = static_cast<float>(ny);
      f.normals.at(x, y, 2) = static_cast<float>(nz);
      const double light = std::max(0.1, 0.8 * (-0.4 * nx + 0.4 * ny + 0.82 * nz) + 0.2);
      const double print = std::fmod(std::abs(u + 0.3 * v), 60.0) < 30 ? 0.8 : 0.3;
      for (int k = 0; k < 3; ++k)
        f.colour.at(x, y, k) = static_cast<float>(light * print * (0.7 + 0.15 * k));
    }
  });
  return f;
}

// What a user brings: the video, and the masks and normals as image sequences.
void writeSource(const fs::path& source, int frames) {
  fs::create_directories(source / "frames");
  for (int t = 0; t < frames; ++t) {
    const GeneratedFrame f = generateFrame(t);
    writeImage(source / "frames" / frameFileName(t, ".png"), f.colour, PixelType::UInt8);
    writeImage(source / "masks" / frameFileName(t, ".png"), f.mask, PixelType::UInt8);
    writeImage(source / "normals" / frameFileName(t, ".exr"), f.normals, PixelType::Half);
  }
  const ProgramRun encode =
      runProgram({"ffmpeg", "-y", "-loglevel", "error", "-framerate", "24", "-start_number", "0",
                  "-i", (source / "frames/%06d.png").string(), "-c:v", "libx264", "-crf", "12",
                  "-pix_fmt", "yuv420p", (source / "video.mp4").string()},
                 true);
  if (encode.status != 0) throw Error("ffmpeg could not encode the source video: " + encode.output);
  fs::remove_all(source / "frames");
}

std::uintmax_t folderBytes(const fs::path& folder) {
  std::uintmax_t bytes = 0;
  std::error_code ec;
  for (const auto& entry : fs::recursive_directory_iterator(folder, ec))
    if (entry.is_regular_file(ec)) bytes += entry.file_size(ec);
  return bytes;
}

struct Job {
  std::string name;
  double seconds = 0;
  double peakGiB = 0;
};

// weft-cli beside this program, found once at the start (a rebuild while the benchmark runs
// unlinks /proc/self/exe's target).
const std::string& weftCli() {
  static const std::string path =
      (fs::canonical("/proc/self/exe").parent_path() / "weft-cli").string();
  return path;
}

Job runJob(const std::string& name, std::vector<std::string> args) {
  args.insert(args.begin(), weftCli());
  std::fprintf(stderr, "  %s ...", name.c_str());
  const auto start = std::chrono::steady_clock::now();
  const ProgramRun run = runProgram(args, true);
  Job job{name, bench::secondsSince(start), run.peakMemoryKiB / (1024.0 * 1024.0)};
  if (run.status != 0)
    throw Error("weft-cli " + args[1] + " failed (exit " + std::to_string(run.status) +
                "): " + run.output.substr(run.output.size() > 2000 ? run.output.size() - 2000 : 0));
  std::fprintf(stderr, " %.1f s, %.2f GiB\n", job.seconds, job.peakGiB);
  return job;
}

struct Length {
  int frames = 0;
  std::vector<Job> jobs;
  double clipGB = 0, cacheGB = 0, resultGB = 0, outputGB = 0;
};

Length runLength(const fs::path& work, int frames, const fs::path& texture) {
  const fs::path base = work / std::to_string(frames);
  fs::remove_all(base);
  std::fprintf(stderr, "%d frames: writing the source video and sequences\n", frames);
  writeSource(base / "source", frames);
  const std::string clip = (base / "clip").string(), result = (base / "result").string();
  Length l;
  l.frames = frames;
  l.jobs.push_back(
      runJob("import", {"import", (base / "source/video.mp4").string(), "--out", clip}));
  l.jobs.push_back(runJob(
      "masks", {"import", (base / "source/masks").string(), "--out", clip, "--as", "masks"}));
  l.jobs.push_back(runJob(
      "normals", {"import", (base / "source/normals").string(), "--out", clip, "--as", "normals"}));
  // The clip holds what the jobs read from here on; the video stays, as footage does (the clip
  // takes its sound from it).
  fs::remove_all(base / "source/masks"), fs::remove_all(base / "source/normals");
  l.jobs.push_back(runJob("fit", {"fit", clip, "--out", result}));
  l.jobs.push_back(runJob("render", {"render", clip, "--uv", result, "--texture", texture.string(),
                                     "--out", (base / "render.mp4").string()}));
  l.jobs.push_back(runJob("export", {"export", clip, "--uv", result, "--texture", texture.string(),
                                     "--passes", "matte", "--out", (base / "passes").string()}));
  const double gb = 1e-9;
  l.clipGB = gb * folderBytes(clip);
  l.cacheGB = gb * folderBytes(base / "result/cache");
  l.resultGB = gb * folderBytes(result);
  l.outputGB = gb * (folderBytes(base / "passes") + fs::file_size(base / "render.mp4"));
  return l;
}

std::vector<int> frameCounts(const std::string& list) {
  std::vector<int> counts;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) {
    char* end = nullptr;
    const long n = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || n < 2 || n > 100000)
      throw Error("--frames " + list + ": not a list of frame counts from 2 to 100000");
    counts.push_back(static_cast<int>(n));
  }
  return counts;
}

}  // namespace

int main(int argc, char** argv) {
  const cli::Arguments args = cli::parseOrExit(
      argc, argv,
      {"weft-bench-long",
       {"weft-bench-long [OPTIONS]"},
       "Long 1080p clips through import, fit, render and export: time, memory and disk.",
       {{"frames", "N,N,...", "the clip lengths (default 150,300,600)"},
        {"work", "DIR", "where the clips are made (default /tmp/weft-bench-long)"},
        {"docs", "DIR", "where benchmarks.md is (default docs)"},
        {"commit", "ID", "the commit the table is for"},
        {"keep", "", "keep each clip and its results (by default removed once measured)"}},
       nullptr});
  try {
    const std::vector<int> counts = frameCounts(args.value("frames", "150,300,600"));
    weftCli();
    const fs::path work = args.value("work", "/tmp/weft-bench-long");
    const fs::path docs = args.value("docs", "docs");
    fs::create_directories(work);
    // A 1024 px check, the fabric every length is re-textured with.
    Image checks = Image::make(1024, 1024, 3);
    for (int y = 0; y < 1024; ++y)
      for (int x = 0; x < 1024; ++x)
        for (int k = 0; k < 3; ++k)
          checks.at(x, y, k) = ((x / 64 + y / 64) % 2 ? 0.85f : 0.15f) * (0.5f + 0.25f * k);
    const fs::path texture = work / "checks.png";
    writeImage(texture, checks, PixelType::UInt8);

    std::ostringstream rows;
    for (const int frames : counts) {
      const Length l = runLength(work, frames, texture);
      double total = 0, peak = 0;
      std::string cells;
      for (const Job& j : l.jobs) {
        char cell[64];
        std::snprintf(cell, sizeof cell, " %.1f (%.2f) |", j.seconds, j.peakGiB);
        cells += cell;
        total += j.seconds, peak = std::max(peak, j.peakGiB);
      }
      char row[600];
      std::snprintf(row, sizeof row, "| %d |%s %.0f | %.3f | %.2f | %.2f | %.2f | %.2f | %.2f |\n",
                    frames, cells.c_str(), total, total / frames, peak, l.clipGB, l.cacheGB,
                    l.resultGB, l.outputGB);
      rows << row;
      std::fputs(row, stdout);
      if (!args.flag("keep")) fs::remove_all(work / std::to_string(frames));
    }
    std::ostringstream section;
    section << "## Long 1080p clips\n\n"
            << "Written by `weft-bench-long` (`scripts/benchmark.sh long`) at commit `"
            << args.value("commit", "unknown") << "` on " << bench::machineDescription()
            << ". A generated clip of 1920x1080 frames at 24 fps (a striped garment over about "
               "40% of the frame that sways and turns, folds travelling with the cloth, a still "
               "wall behind it), brought as a user brings footage: an H.264 video (x264, crf 12), "
               "masks as a PNG sequence, normals as a half-float EXR sequence. Each job is a fresh "
               "`weft-cli` process with its defaults: `import` of the video, then of the masks and "
               "the normals (`--as`), `fit` (preparation, DIS flow and the default field solver, "
               "its automatic step count growing with the frames), `render` to H.264 with a "
               "1024 px check, `export --passes matte` (half-float EXRs). Each cell: wall seconds "
               "(the job's peak resident memory in GiB). *peak*: the largest of them. Disk, in "
               "GB: the clip folder (frames, masks, normals), the fit's caches (flow and "
               "preparation) and its whole result folder (with the maps and the checkpoint), the "
               "outputs (the video and the matte pass).\n\n"
            << "| frames | import s (GiB) | masks s (GiB) | normals s (GiB) | fit s (GiB) | "
               "render s (GiB) | export s (GiB) | total s | s per frame | peak GiB | clip GB | "
               "fit caches GB | fit result GB | outputs GB |\n"
            << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
            << rows.str();
    bench::writeSection(docs / "benchmarks.md", "long", section.str());
    std::printf("wrote %s\n", (docs / "benchmarks.md").c_str());
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "weft-bench-long: %s\n", e.what());
    return 1;
  }
}
