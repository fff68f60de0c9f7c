// weft-bench-retexture: the re-textured frame against the end-to-end truth. For each benchmark
// preset under coloured and mixed light (and white, to see what colour costs there), it makes the
// synthetic clip with its answer (weft-cli synth --light L --answer-texture checks.png), renders
// it through the true UV maps with each shading colour (grey, plate, and garment given the
// garment's true mean colour, as a user would pick it), scores each render against the answer
// (weft-cli eval --retextured) and writes the table into docs/benchmarks.md.
//
// usage: weft-bench-retexture [--docs DIR] [--work DIR] [--frames N] [--size PX] [--commit HASH]
#include <cstdio>
#include <filesystem>
#include <map>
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
#include "eval/RetextureScore.h"
#include "io/ImageIO.h"
#include "retexture/Answer.h"
#include "retexture/RenderJob.h"
#include "synth/SynthJob.h"

namespace fs = std::filesystem;
using namespace weft;

namespace {
// The garment's mean albedo over the clip, linear: what a user who knows the cloth would pick.
std::array<double, 3> trueGarmentColor(const Clip& clip) {
  std::array<double, 3> sum{};
  double n = 0;
  for (int t = 0; t < clip.frameCount(); ++t) {
    const Image albedo = readImage(clip.folder() / "gt/albedo" / (frameFileName(t, "") + ".exr"));
    const Image mask = clip.mask(t);
    for (int y = 0; y < mask.height; ++y)
      for (int x = 0; x < mask.width; ++x)
        if (mask.at(x, y) >= 0.5f) {
          for (int c = 0; c < 3; ++c) sum[c] += albedo.at(x, y, c);
          ++n;
        }
  }
  for (double& v : sum) v /= n;
  return sum;
}
}  // namespace

int main(int argc, char** argv) {
  reuseLargeBuffers();
  const cli::Arguments args = cli::parseOrExit(
      argc, argv,
      {"weft-bench-retexture",
       {"weft-bench-retexture [OPTIONS]"},
       "The re-textured frame against the synthetic clips' answer, by shading colour.",
       {{"docs", "DIR", "where benchmarks.md is (default docs)"},
        {"work", "DIR", "clips and renders (default /tmp/weft-bench-retexture)"},
        {"frames", "N", "frames per clip (default 8)"},
        {"size", "PX", "frame side (default 192)"},
        {"commit", "ID", "the commit the table is for"}},
       nullptr});
  const fs::path docs = args.value("docs", "docs"),
                 work = args.value("work", "/tmp/weft-bench-retexture");
  const std::string commit = args.value("commit", "unknown");
  const int frames = static_cast<int>(args.number("frames", 8));
  const int size = static_cast<int>(args.number("size", 192));
  try {
    const auto colors = ColorConfig::builtIn();
    TexturePlacement answer;
    answer.file = fs::absolute(fs::path(WEFT_TEXTURE_SHELF) / "checks.png").string();
    answer.cmPerRepeat = 20;
    std::ostringstream table;
    struct Total {
      double grey = 0, plate = 0, garment = 0, rimBefore = 0, rimAfter = 0, rimGarment = 0;
      int n = 0;
    };
    std::map<std::string, Total> totals;
    for (const char* light : {"coloured", "mixed", "white"})
      for (const bench::Preset& preset : bench::presets()) {
        const fs::path clipFolder = work / (std::string(preset.name) + "-" + light);
        SynthSettings s;
        s.preset = preset.name;
        s.seed = preset.seed;
        s.frames = frames;
        s.size = size;
        s.light = light;
        fs::remove_all(clipFolder);
        runSynth(s, clipFolder, nullptr);
        const Clip clip = Clip::open(clipFolder);
        writeRetextureAnswer(clip, *colors, answer, clipFolder / "gt/cache", nullptr);
        // The true UV maps as the fit's result: what is scored is the shading and the edge.
        fs::create_directories(clipFolder / "true");
        fs::copy(clipFolder / "gt/uv", clipFolder / "true/uv", fs::copy_options::recursive);
        std::map<std::string, RetextureScore> scores;
        auto render = [&](ShadingColor color, const std::string& edge) {
          RenderSettings settings;
          settings.texture = answer;
          settings.shadingColor = color;
          settings.garmentColor = trueGarmentColor(clip);
          settings.edge = edge;
          const std::string name = std::string(nameOf(color)) + "-" + edge;
          const fs::path out = clipFolder / ("render-" + name);
          settings.output = (out / "f.####.png").string();
          runRender(clip, *colors, clipFolder / "true/uv", settings, clipFolder / "gt/cache",
                    nullptr);
          scores[name] = scoreRetexture(out, clip, *colors);
        };
        render(ShadingColor::Grey, "frame");  // Weft before coloured light and the edge
        for (ShadingColor color : {ShadingColor::Grey, ShadingColor::Plate, ShadingColor::Garment})
          render(color, "background");
        const RetextureScore &before = scores["grey-frame"], &grey = scores["grey-background"],
                             &plate = scores["plate-background"],
                             &garment = scores["garment-background"];
        const double g = before.error, p = plate.error, k = garment.error;
        Total& total = totals[light];
        total.grey += g, total.plate += p, total.garment += k, ++total.n;
        total.rimBefore += before.rimError, total.rimAfter += grey.rimError;
        total.rimGarment += garment.rimError;
        char row[500];
        std::snprintf(row, sizeof row,
                      "| %s | %s | %.4f | %.4f | %.4f (%+.0f%%) | %.4f (%+.0f%%) | %.4f | %.4f "
                      "(%+.0f%%) | %.4f | %.3f / %.3f |\n",
                      preset.name, light, g, grey.error, p, 100 * (p - g) / g, k, 100 * (k - g) / g,
                      before.rimError, grey.rimError,
                      100 * (grey.rimError - before.rimError) / before.rimError, garment.rimError,
                      before.ssim, garment.ssim);
        table << row;
        std::fputs(row, stdout);
      }
    std::ostringstream summary;
    for (const char* light : {"coloured", "mixed", "white"}) {
      const Total& t = totals[light];
      char line[300];
      std::snprintf(line, sizeof line,
                    "- %s light, mean over the presets: error before %.4f, plate %.4f (%+.0f%%), "
                    "garment %.4f (%+.0f%%); rim before %.4f, with the edge %.4f (%+.0f%%), "
                    "with the edge and the garment's colour %.4f (%+.0f%%)\n",
                    light, t.grey / t.n, t.plate / t.n, 100 * (t.plate - t.grey) / t.grey,
                    t.garment / t.n, 100 * (t.garment - t.grey) / t.grey, t.rimBefore / t.n,
                    t.rimAfter / t.n, 100 * (t.rimAfter - t.rimBefore) / t.rimBefore,
                    t.rimGarment / t.n, 100 * (t.rimGarment - t.rimBefore) / t.rimBefore);
      summary << line;
    }
    std::ostringstream section;
    section << "## The re-textured frame against the answer\n\n"
            << "Written by `weft-bench-retexture` (`scripts/benchmark.sh retexture`) at commit `"
            << commit << "` on " << bench::machineDescription() << ". Each preset (seeds as "
            << "the fit benchmark's, " << frames << " frames, " << size
            << " px) is made under each light with its answer: the clip re-textured with the "
               "shelf's checks.png (20 cm per repeat) through its true UV and true shading, no "
               "feather (`weft-cli synth --light L --answer-texture`). Weft renders it through the "
               "true UV maps with the default shading (normals) and feather (1.5 px), so what "
               "differs is the shading's colour and the edge. *before*: grey shading, the feather "
               "blending with the frame (`--edge frame`, Weft before this table); the other "
               "columns blend with what lies behind the old cloth (`--edge background`, the "
               "default) and take the light's colour from the plate or from the garment's "
               "colour. `garment` is given the garment's true mean colour, as a user who knows "
               "the cloth would pick it. Error: mean |difference| in linear RGB over the garment "
               "(`weft-cli eval --retextured`); rim: the same over its outer 2 px; SSIM of the "
               "display-encoded luma, before / garment.\n\n"
            << "| preset | light | before | grey | plate | garment | rim before | rim grey | "
               "rim garment | SSIM |\n"
            << "|---|---|---|---|---|---|---|---|---|---|\n"
            << table.str() << "\n"
            << summary.str();
    bench::writeSection(docs / "benchmarks.md", "retexture", section.str());
    std::fputs(summary.str().c_str(), stdout);
  } catch (const Error& e) {
    std::fprintf(stderr, "weft-bench-retexture: %s\n", e.what());
    return 1;
  }
  return 0;
}
