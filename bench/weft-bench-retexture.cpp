// weft-bench-retexture: the re-textured frame against the end-to-end truth. Three tables: for
// each preset under grain and motion blur, the options that match them (plateMatchSection); the
// full re-texture's error split between the map and the shading (shareSection); and for each
// benchmark preset under coloured and mixed light (and white, to see what colour costs there), it
// makes the synthetic clip with its answer (weft-cli synth --light L --answer-texture checks.png),
// renders it through the true UV maps with each shading colour (grey, plate, and garment given the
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
#include "eval/Evaluator.h"
#include "eval/RetextureScore.h"
#include "io/ImageIO.h"
#include "retexture/Answer.h"
#include "retexture/RenderJob.h"
#include "synth/SynthJob.h"
#include "uvfit/FitJob.h"
#include "uvfit/FitSettings.h"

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

// Makes the synthetic clip `s` at `folder` with its answer laid with `answer`, and its true UV
// maps as a result at FOLDER/true (renders through them score the rest of the re-texture alone).
Clip clipWithAnswer(const SynthSettings& s, const TexturePlacement& answer, const fs::path& folder,
                    const ColorConfig& colors) {
  fs::remove_all(folder);
  const FabricTexture answerTexture(answer, colors, folder / "gt/cache");
  runSynth(s, folder, nullptr, answerRenderer(answerTexture));
  writeAnswerPlacement(folder, answer);
  fs::create_directories(folder / "true");
  fs::copy(folder / "gt/uv", folder / "true/uv", fs::copy_options::recursive);
  return Clip::open(folder);
}

// The grain and motion-blur table: each preset under coloured light, with the camera's grain
// (0.02) and a 270-degree shutter at 12 fps, made twice: with a flat answer (where only the grain
// tells the render from it) and with the checks (where the blur shows). Rendered through the true
// UV maps with the garment's colour, each option off and on.
std::string plateMatchSection(const fs::path& work, int frames, int size,
                              const std::string& commit) {
  const auto colors = ColorConfig::builtIn();
  const fs::path flatFile = work / "flat.png";
  fs::create_directories(work);
  Image flat = Image::make(16, 16, 3);
  for (size_t p = 0; p < 16 * 16; ++p)
    flat.pixels[3 * p] = 0.62f, flat.pixels[3 * p + 1] = 0.5f, flat.pixels[3 * p + 2] = 0.38f;
  writeImage(flatFile, flat, PixelType::UInt8);
  std::ostringstream table;
  double grainOff = 0, grainOn = 0, answerGrain = 0, blurOff = 0, blurOn = 0, bothOff = 0,
         bothOn = 0;
  int n = 0;
  for (const bench::Preset& preset : bench::presets()) {
    std::map<std::string, RetextureScore> scores;
    for (const std::string answerName : {"flat", "checks"}) {
      const fs::path clipFolder = work / (std::string(preset.name) + "-plate-" + answerName);
      SynthSettings s = bench::synthSettings(preset, frames, size);
      s.fps = 12;
      s.light = "coloured";
      s.grain = 0.02;
      s.shutterAngle = 270;
      TexturePlacement answer;
      answer.file = answerName == "flat"
                        ? fs::absolute(flatFile).string()
                        : fs::absolute(fs::path(WEFT_TEXTURE_SHELF) / "checks.png").string();
      answer.cmPerRepeat = 20;
      const Clip clip = clipWithAnswer(s, answer, clipFolder, *colors);
      auto render = [&](bool grain, double shutter) {
        RenderSettings settings;
        settings.texture = answer;
        settings.shadingColor = ShadingColor::Garment;
        settings.garmentColor = trueGarmentColor(clip);
        settings.grain = grain;
        settings.shutterAngle = shutter;
        const std::string name =
            answerName + (grain ? "-grain" : "") + (shutter > 0 ? "-blur" : "");
        const fs::path out = clipFolder / ("render-" + name);
        settings.output = (out / "f.####.png").string();
        runRender(clip, *colors, clipFolder / "true/uv", settings, clipFolder / "gt/cache",
                  nullptr);
        scores[name] = scoreRetexture(out, clip, *colors);
      };
      render(false, 0);
      if (answerName == "flat") {
        render(true, 0);
      } else {
        render(false, 270);
        render(true, 270);
      }
    }
    const RetextureScore &flatOff = scores["flat"], &flatOn = scores["flat-grain"],
                         &sharp = scores["checks"], &blurred = scores["checks-blur"],
                         &both = scores["checks-grain-blur"];
    grainOff += std::abs(flatOff.grain - flatOff.answerGrain);
    grainOn += std::abs(flatOn.grain - flatOn.answerGrain);
    answerGrain += flatOn.answerGrain;
    blurOff += sharp.error, blurOn += blurred.error, bothOff += sharp.error, bothOn += both.error;
    ++n;
    char row[500];
    std::snprintf(row, sizeof row,
                  "| %s | %.4f | %.4f | %.4f | %.4f / %.4f | %.4f | %.4f (%+.0f%%) | %.3f / %.3f "
                  "| %.4f (%+.0f%%) |\n",
                  preset.name, flatOn.answerGrain, flatOff.grain, flatOn.grain, flatOff.error,
                  flatOn.error, sharp.error, blurred.error,
                  100 * (blurred.error - sharp.error) / sharp.error, sharp.ssim, blurred.ssim,
                  both.error, 100 * (both.error - sharp.error) / sharp.error);
    table << row;
    std::fputs(row, stdout);
  }
  char summary[600];
  std::snprintf(summary, sizeof summary,
                "- Mean over the presets: the grain's distance to the answer's (%.4f) %.4f "
                "without grain, %.4f with it (%+.0f%%); the error with the printed answer %.4f "
                "without blur, %.4f with it (%+.0f%%), %.4f with grain and blur (%+.0f%%).\n",
                answerGrain / n, grainOff / n, grainOn / n, 100 * (grainOn - grainOff) / grainOff,
                blurOff / n, blurOn / n, 100 * (blurOn - blurOff) / blurOff, bothOn / n,
                100 * (bothOn - bothOff) / bothOff);
  std::fputs(summary, stdout);
  std::ostringstream section;
  section
      << "## Grain and motion blur against the answer\n\n"
      << "Written by `weft-bench-retexture` (`scripts/benchmark.sh retexture`) at commit `"
      << commit << "` on " << bench::machineDescription() << ". Each preset (" << frames
      << " frames, " << size
      << " px, 12 fps) is made under coloured light with the camera's grain (`weft-cli synth "
         "--grain 0.02`) and a 270-degree shutter (`--shutter 270`: each frame the mean of five "
         "instants of the simulation over three quarters of the frame interval), its answer "
         "through the same shutter and grain: once with a flat answer texture, where only grain "
         "tells a render from it, and once with the shelf's checks.png (20 cm per repeat), "
         "where the blur shows. Weft renders through the true UV maps with the garment's true "
         "colour (as the table above), each option off and on. Grain: what `weft-cli eval "
         "--retextured` measures on the garment (3 px inside its edge, mean of the channels, "
         "stored values); grain on is the default (`--no-grain` off), as much as the plate "
         "measures. Per-pixel error cannot fall with grain, whose noise is another draw than the "
         "answer's: it rises, as the flat columns show, and the grain's level is what matches. "
         "Blur: `--shutter 270` along the true maps' own motion. Error: mean |difference| in "
         "linear RGB over the garment; SSIM of the display-encoded luma.\n\n"
      << "| preset | answer's grain | grain off | grain on | flat error off / on | checks "
         "error, no blur | with blur | SSIM no blur / blur | grain and blur |\n"
      << "|---|---|---|---|---|---|---|---|---|\n"
      << table.str() << "\n"
      << summary;
  return section.str();
}

// The full re-texture's error split between its parts: each preset under coloured light fitted
// with the default settings, rendered through the fitted maps and through the true ones with the
// same shading (the garment's colour); what the true maps take away is the map's share, the rest
// the shading's (and the edge's).
std::string shareSection(const fs::path& work, int frames, int size, const std::string& commit) {
  const auto colors = ColorConfig::builtIn();
  std::ostringstream table;
  std::map<double, std::pair<double, double>> sums;  // by cm per repeat: fitted, true
  int n = 0;
  for (const bench::Preset& preset : bench::presets()) {
    const fs::path base = work / (std::string(preset.name) + "-share");
    double uvErrorCm = 0;
    for (const double cmPerRepeat : {20.0, 80.0}) {
      // The same clip (the generator is deterministic) with the answer at each scale.
      const fs::path clipFolder = cmPerRepeat == 20.0 ? base : fs::path(base.string() + "-80");
      TexturePlacement answer;
      answer.file = fs::absolute(fs::path(WEFT_TEXTURE_SHELF) / "checks.png").string();
      answer.cmPerRepeat = cmPerRepeat;
      SynthSettings s = bench::synthSettings(preset, frames, size);
      s.light = "coloured";
      const Clip clip = clipWithAnswer(s, answer, clipFolder, *colors);
      if (clipFolder == base) {
        runFit(clip, FitSettings{}, base / "fit", false, nullptr);
        const std::vector<UvMap> fitted = readUvMaps(base / "fit/uv", clip);
        uvErrorCm = evaluate(fitted, clip, "fit", nullptr).uvErrorCm;
        // The fit's UV frame is its own: placed as the truth's (as a user places the texture),
        // the texture lands where the answer has it.
        writeUvMaps(base / "aligned/uv", clip, alignedToTruth(fitted, clip));
      }
      auto render = [&](const fs::path& result, const std::string& name) {
        RenderSettings settings;
        settings.texture = answer;
        settings.shadingColor = ShadingColor::Garment;
        settings.garmentColor = trueGarmentColor(clip);
        const fs::path out = clipFolder / ("render-" + name);
        settings.output = (out / "f.####.png").string();
        runRender(clip, *colors, result / "uv", settings, clipFolder / "gt/cache", nullptr);
        return scoreRetexture(out, clip, *colors);
      };
      const RetextureScore fitted = render(base / "aligned", "fitted"),
                           truth = render(clipFolder / "true", "true");
      const double mapShare = (fitted.error - truth.error) / fitted.error;
      sums[cmPerRepeat].first += fitted.error, sums[cmPerRepeat].second += truth.error;
      char row[300];
      std::snprintf(row, sizeof row,
                    "| %s | %.2f | %.0f | %.4f | %.4f | %.0f%% | %.0f%% | %.3f / %.3f |\n",
                    preset.name, uvErrorCm, cmPerRepeat, fitted.error, truth.error, 100 * mapShare,
                    100 * (1 - mapShare), fitted.ssim, truth.ssim);
      table << row;
      std::fputs(row, stdout);
    }
    ++n;
  }
  std::ostringstream summary;
  for (const auto& [cmPerRepeat, sum] : sums) {
    char line[300];
    std::snprintf(line, sizeof line,
                  "- %.0f cm per repeat, mean over the presets: %.4f through the fitted maps, "
                  "%.4f through the true ones: the map's share %.0f%%, the shading's and the "
                  "edge's %.0f%%.\n",
                  cmPerRepeat, sum.first / n, sum.second / n,
                  100 * (sum.first - sum.second) / sum.first, 100 * sum.second / sum.first);
    summary << line;
  }
  std::fputs(summary.str().c_str(), stdout);
  std::ostringstream section;
  section << "## The re-texture's error by part\n\n"
          << "Written by `weft-bench-retexture` (`scripts/benchmark.sh retexture`) at commit `"
          << commit << "` on " << bench::machineDescription() << ". Each preset (" << frames
          << " frames, " << size
          << " px) under coloured light is fitted with the default settings (`weft-cli fit`; "
             "its UV error, clip-aligned, in the second column), its maps placed as the true "
             "ones (one similarity per panel over the clip, the alignment the UV error is "
             "measured after; a user places the texture by eye instead), and rendered with the "
             "garment's true colour twice against the answer made with checks.png at 20 and at "
             "80 cm per repeat: through the fitted maps and through the true ones. What the true "
             "maps take away from the error is the map's share; what is left through them is the "
             "shading's and the edge's. Error: mean |difference| in linear RGB over the garment "
             "against the answer; SSIM of the display-encoded luma, fitted / true maps.\n\n"
          << "| preset | UV error cm | cm per repeat | error, fitted maps | error, true maps | "
             "map's share | shading's share | SSIM |\n"
          << "|---|---|---|---|---|---|---|---|\n"
          << table.str() << "\n"
          << summary.str();
  return section.str();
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
        {"commit", "ID", "the commit the table is for"},
        {"tables", "WHICH",
         "colour, plate (grain and motion blur), share (the map's and the shading's) or all "
         "(default)"}},
       nullptr});
  const fs::path docs = args.value("docs", "docs"),
                 work = args.value("work", "/tmp/weft-bench-retexture");
  const std::string commit = args.value("commit", "unknown");
  const int frames = static_cast<int>(args.number("frames", 8));
  const int size = static_cast<int>(args.number("size", 192));
  const std::string tables = args.value("tables", "all");
  try {
    if (tables == "plate" || tables == "all")
      bench::writeSection(docs / "benchmarks.md", "retexture-plate",
                          plateMatchSection(work, frames, size, commit));
    if (tables == "share" || tables == "all")
      bench::writeSection(docs / "benchmarks.md", "retexture-share",
                          shareSection(work, frames, size, commit));
    if (tables == "plate" || tables == "share") return 0;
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
        SynthSettings s = bench::synthSettings(preset, frames, size);
        s.light = light;
        // The true UV maps as the fit's result: what is scored is the shading and the edge.
        const Clip clip = clipWithAnswer(s, answer, clipFolder, *colors);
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
          settings.grain = false;  // a clean plate: the grain's own table is below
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
