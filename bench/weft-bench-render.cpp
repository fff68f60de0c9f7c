// weft-bench-render: times the CPU re-texturing of 1080p frames (read, texture lookup with the
// pixel footprint, re-shading, composite: the GUI's CPU preview) on a generated clip whose
// garment covers about 40% of each frame; then renders the clip with `weft-cli render`'s job to
// an H.264 video and reports its time per frame and the process's peak memory; writes both into
// docs/benchmarks.md.
//
// usage: weft-bench-render [--docs DIR] [--commit HASH] [--frames N] [--clip-frames N]
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "BenchReport.h"
#include "CommandTable.h"
#include "clip/Clip.h"
#include "clip/ClipSettings.h"
#include "color/ColorConfig.h"
#include "common/Error.h"
#include "common/LargeBuffers.h"
#include "io/ImageIO.h"
#include "prepare/Shading.h"
#include "retexture/ClipFrame.h"
#include "retexture/FabricTexture.h"
#include "retexture/RenderJob.h"
#include "retexture/Retexture.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {
double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double peakMemoryGiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / (1024.0 * 1024.0);  // ru_maxrss is in KiB
}
}  // namespace

int main(int argc, char** argv) {
  reuseLargeBuffers();  // as weft-cli does
  const weft::cli::Arguments args = weft::cli::parseOrExit(
      argc, argv,
      {"weft-bench-render",
       {"weft-bench-render [OPTIONS]"},
       "The re-texture's speed at 1080p: one frame, and a clip through to a video.",
       {{"docs", "DIR", "where benchmarks.md is (default docs)"},
        {"frames", "N", "frames timed one by one (default 8)"},
        {"clip-frames", "N", "frames of the clip rendered to a video (default 48)"},
        {"commit", "ID", "the commit the table is for"}},
       nullptr});
  const fs::path docs = args.value("docs", "docs");
  const std::string commit = args.value("commit", "unknown");
  const int frames = static_cast<int>(args.number("frames", 8)),
            clipFrames = static_cast<int>(args.number("clip-frames", 48));
  try {
    const int w = 1920, h = 1080;
    const fs::path work = fs::temp_directory_path() / "weft-bench-render";
    fs::create_directories(work);
    // A 1024 px stripe-and-check texture, and a frame with an elliptical garment whose UV map is
    // a gently bent copy of the pixel grid (so the footprints vary).
    Image texture = Image::make(1024, 1024, 3);
    for (int y = 0; y < 1024; ++y)
      for (int x = 0; x < 1024; ++x)
        for (int c = 0; c < 3; ++c)
          texture.at(x, y, c) = ((x / 32 + y / 32) % 2 ? 0.8f : 0.2f) * (0.6f + 0.4f * c / 2);
    writeImage(work / "texture.png", texture, PixelType::UInt8);
    Image frame = Image::make(w, h, 3, 0.3f), mask = Image::make(w, h, 1),
          normals = Image::make(w, h, 3);
    UvMap uv = Image::make(w, h, 4);
    size_t garment = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double ex = (x - 0.5 * w) / (0.3 * w), ey = (y - 0.5 * h) / (0.45 * h);
        if (ex * ex + ey * ey > 1) continue;
        ++garment;
        mask.at(x, y) = 1;
        uv.at(x, y, 0) = static_cast<float>(x + 20 * std::sin(y / 90.0));
        uv.at(x, y, 1) = static_cast<float>(y + 15 * std::sin(x / 70.0));
        uv.at(x, y, 3) = 1;
        // An ellipsoid's normals, rippled like folds.
        const double nx = ex + 0.2 * std::sin(x / 25.0), ny = -ey,
                     nz = std::sqrt(std::max(0.05, 1 - ex * ex - ey * ey));
        const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
        normals.at(x, y, 0) = static_cast<float>(nx / len);
        normals.at(x, y, 1) = static_cast<float>(ny / len);
        normals.at(x, y, 2) = static_cast<float>(nz / len);
        for (int c = 0; c < 3; ++c)
          frame.at(x, y, c) = 0.5f + 0.3f * static_cast<float>(std::sin(x / 40.0));
      }
    const auto colors = ColorConfig::builtIn();
    TexturePlacement placement;
    placement.file = (work / "texture.png").string();
    placement.cmPerRepeat = 30;
    // The clip of such frames on disk, as a fit leaves it: PNG frames and masks, half-float
    // normals and float UV EXRs.
    const fs::path clipFolder = work / "clip", uvFolder = work / "result/uv";
    fs::remove_all(clipFolder), fs::remove_all(uvFolder);
    fs::create_directories(uvFolder);
    ClipSettings clipSettings;
    clipSettings.fps = 24;
    writeClipSettings(clipFolder / "clip.json", clipSettings);
    Image display = frame;
    colors->convert(display, colors->linearSpace(), color_role::kImages);
    for (int t = 0; t < clipFrames; ++t) {
      writeImage(clipFolder / "frames" / frameFileName(t, ".png"), display, PixelType::UInt8);
      writeImage(clipFolder / "masks" / frameFileName(t, ".png"), mask, PixelType::UInt8);
      writeImage(clipFolder / "normals" / frameFileName(t, ".exr"), normals, PixelType::Half);
      writeImageCropped(uvFolder / frameFileName(t, ".exr"), uv,
                        PixelType::Float);  // as the fit does
    }
    const Clip clip = Clip::open(clipFolder);
    RenderSettings render;
    render.texture = placement;
    fs::remove_all(work / "cache");
    auto start = std::chrono::steady_clock::now();
    const FabricTexture fabric(placement, *colors, work / "cache");
    const double prepare = secondsSince(start);
    const auto shading = clipShading(clip, *colors, uvFolder, render, nullptr);
    const auto grain = renderGrain(clip, render);
    // Frames as the GUI's CPU preview makes them (read, then renderFrame in buffers kept from
    // frame to frame), and, timed apart, the stages renderFrame is made of. The first two frames
    // fault in the memory that the frames after them reuse: they are not in the mean, and the
    // first is timed alone.
    constexpr int kWarmUp = 2;
    double firstSeconds = 0, readSeconds = 0, edgeSeconds = 0, shadingSeconds = 0,
           lookupSeconds = 0, frameSeconds = 0;
    RenderBuffers buffers, stages;
    ClipFrame in;
    for (int k = -kWarmUp; k < frames; ++k) {
      const auto frameStart = start = std::chrono::steady_clock::now();
      in = ClipFrame(clip, *colors, uvFolder, (k + kWarmUp) % clipFrames, true,
                     shading->needsNormals(), false, std::move(in));
      const double read = secondsSince(start);
      start = std::chrono::steady_clock::now();
      buffers.output = renderFrame(clip, *colors, in, *shading, fabric, render, grain, buffers);
      if (k == -kWarmUp) firstSeconds = secondsSince(frameStart);
      if (k < 0) continue;
      frameSeconds += secondsSince(start);
      readSeconds += read;

      start = std::chrono::steady_clock::now();
      stages.inside = insideDistance(in.mask, in.uv, std::move(stages.inside));
      stages.edge = garmentEdge(in.linear, in.stored, stages.inside, std::move(stages.edge));
      stages.weight = compositeWeight(stages.inside, nullptr, render.featherPixels, &stages.edge,
                                      std::move(stages.weight));
      edgeSeconds += secondsSince(start);
      start = std::chrono::steady_clock::now();
      const Image frameShading = shading->shading(in.shadingFrame());
      shadingSeconds += secondsSince(start);
      start = std::chrono::steady_clock::now();
      stages.cloth = newCloth(in.linear, frameShading, in.uv, stages.weight, fabric,
                              clothCmPerPixel(clip), std::move(stages.cloth));
      lookupSeconds += secondsSince(start);
    }
    // The whole clip through the render job to H.264, streamed.
    const double memoryBefore = peakMemoryGiB();
    render.output = (work / "render.mp4").string();
    start = std::chrono::steady_clock::now();
    runRender(clip, *colors, uvFolder, render, work / "cache", nullptr);
    const double clipSeconds = secondsSince(start);
    const double memoryAfter = peakMemoryGiB();

    std::ostringstream section;
    char row[400], clipRow[400];
    const double perFrame = (readSeconds + frameSeconds) / frames;
    std::snprintf(
        row, sizeof row,
        "| %dx%d | %.1f%% | %.2f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.1f |\n", w, h,
        100.0 * garment / (w * h), prepare, firstSeconds, readSeconds / frames,
        edgeSeconds / frames, shadingSeconds / frames, lookupSeconds / frames,
        frameSeconds / frames, perFrame, 1 / perFrame);
    std::snprintf(clipRow, sizeof clipRow, "| %d | %.1f | %.3f | %.1f | %.2f | %.2f |\n",
                  clipFrames, clipSeconds, clipSeconds / clipFrames, clipFrames / clipSeconds,
                  memoryBefore, memoryAfter);
    section << "## Re-texturing 1080p frames on the CPU\n\n"
            << "Written by `weft-bench-render` (`scripts/benchmark.sh render`) at commit `"
            << commit << "` on " << bench::machineDescription() << ", all cores, mean of " << frames
            << " frames after the first two. A generated 1080p clip (PNG frames and masks, "
               "half-float normals, float "
               "UV EXRs) whose garment is an ellipse with a bent UV map and rippled normals, a "
               "1024 px texture (MIP-mapping it, once per texture, is the first column), shading "
               "from the normals, the default render settings. *first frame*: read and render of "
               "the first frame, which faults in the memory that the next ones reuse (the "
               "render's frame-sized buffers are kept from frame to frame, as the GUI's preview "
               "and the render job keep them; the second frame still faults some in); *read*: the "
               "frame's files (ClipFrame); *render*: "
               "renderFrame, all that the GUI's CPU preview does to a frame read; the three "
               "columns before it are stages of it, timed apart; *frame*: read + render.\n\n"
            << "| frame | garment | make texture s | first frame s | read s | edge + weight s | "
               "shading s | lookup s | render s | frame s | fps |\n"
            << "|---|---|---|---|---|---|---|---|---|---|---|\n"
            << row
            << "\nThe render job over the whole clip to an H.264 video through ffmpeg "
               "(`weft-cli render`'s job: the shading's pass over a few frames, then each frame "
               "read once, the next one while it is re-textured and the one before encoded): "
               "three frames in memory at a time, so memory does not grow with the clip. Peak "
               "memory is the process's "
               "resident peak before "
               "the render (the benchmark's own frames) and after it.\n\n"
            << "| frames | wall s | s per frame | fps | peak GiB before | peak GiB after "
               "|\n|---|---|---|---|---|---|\n"
            << clipRow;
    std::fputs(row, stdout);
    std::fputs(clipRow, stdout);
    bench::writeSection(docs / "benchmarks.md", "render", section.str());
    std::printf("wrote %s\n", (docs / "benchmarks.md").c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "weft-bench-render: %s\n", e.what());
    return 1;
  }
  return 0;
}
