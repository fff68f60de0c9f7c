#include "SyntheticCommands.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "OptionValues.h"
#include "ProgressLine.h"
#include "clip/Clip.h"
#include "color/ColorConfig.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "eval/Evaluator.h"
#include "eval/RetextureScore.h"
#include "prepare/DensePoseProxy.h"
#include "retexture/Answer.h"
#include "synth/ContactSheet.h"
#include "synth/Developable.h"
#include "synth/SynthJob.h"

namespace weft::cli {

int runSynthCommand(const Arguments& args) {
  SynthSettings settings;
  settings.preset = args.value("preset", settings.preset);
  settings.frames = args.integer("frames", settings.frames, 1, 100000);
  settings.size = args.integer("size", settings.size, 16, 16384);
  settings.seed = static_cast<unsigned>(args.number("seed", settings.seed));
  settings.texture = args.value("texture", settings.texture);
  settings.fps = args.number("fps", settings.fps);
  settings.substeps = args.integer("substeps", settings.substeps, 1, 10000);
  settings.iterations = args.integer("iterations", settings.iterations, 0, 1000000);
  settings.occluder = args.value("occluder", settings.occluder);
  settings.occluderShare = args.number("occluder-share", settings.occluderShare);
  settings.background = args.value("background", settings.background);
  settings.light = args.value("light", settings.light);
  settings.grain = args.number("grain", settings.grain);
  settings.shutterAngle = args.number("shutter", settings.shutterAngle);
  const std::string out = args.value("out", "");
  if (out.empty()) throw UsageError("synth needs --out CLIP");
  if (isDevelopablePreset(settings.preset)) {
    writeDevelopableClip(settings.preset, settings.frames, settings.size, out);
    std::printf("%s: %d frames of the developable surface %s at %dx%d, exact UV and flow\n",
                out.c_str(), settings.frames, settings.preset.c_str(), settings.size,
                settings.size);
    return 0;
  }
  // The answer's texture is laid by Weft's own filter, through the generator's shutter and grain.
  const auto colors = ColorConfig::builtIn();
  std::unique_ptr<FabricTexture> answerTexture;
  AnswerRenderer answer;
  TexturePlacement placement;
  if (const auto file = args.value("answer-texture")) {
    placement.file = std::filesystem::absolute(*file).string();
    placement.cmPerRepeat = args.number("answer-scale", placement.cmPerRepeat);
    answerTexture = std::make_unique<FabricTexture>(placement, *colors,
                                                    std::filesystem::path(out) / "gt/cache");
    answer = answerRenderer(*answerTexture);
  }
  SynthReport report;
  {
    ProgressLine line;
    report = runSynth(settings, out, line.sink(), answer);
  }
  if (answerTexture) writeAnswerPlacement(out, placement);
  std::printf("%s: %d frames of %s at %dx%d, %.4f cm per pixel\n", out.c_str(), settings.frames,
              settings.preset.c_str(), settings.size, settings.size, report.cmPerPixel);
  std::printf(
      "  mean strain |sigma - 1|   %.4f\n  tilted > 25 degrees       %.1f%%\n"
      "  mean flow                 %.2f px/frame\n  occluded next frame       %.2f%%\n",
      report.meanStrain, 100 * report.tiltedFraction, report.meanFlow,
      100 * report.occludedFraction);
  if (settings.occluder != "none")
    std::printf("  %-25s %d frames, hiding %.1f%% of the garment in them\n",
                (settings.occluder + " in front").c_str(), report.occluderFrames,
                100 * report.occluderCover);
  if (const auto sheet = args.value("sheet")) writeContactSheet(out, *sheet);
  return 0;
}

int runBaselineCommand(const Arguments& args) {
  const Clip clip = Clip::open(requireClip(args, "baseline"));
  const std::string method = args.value("method", "proxy"), out = args.value("out", "");
  if (out.empty()) throw UsageError("baseline needs --out RESULT");
  std::vector<UvMap> maps;
  if (method == "identity") {
    maps = identityUvMaps(clip);
  } else if (method == "proxy") {
    ProxyReport report;
    maps = densePoseProxy(clip, &report);
    std::printf(
        "proxy: %zu DensePose parts, %.1f%% of the garment covered (rest inpainted), "
        "scale %.3f, %.2f%% of pixels with flipped det J\n",
        report.parts.size(), 100 * report.coveredFraction, report.scale,
        100 * report.flippedFraction);
  } else {
    throw Error("baseline method '" + method + "' is unknown (use identity or proxy)");
  }
  writeUvMaps(std::filesystem::path(out) / "uv", clip, maps);
  return 0;
}

int runEvalCommand(const Arguments& args) {
  if (args.positional().size() < 3) throw UsageError("eval needs a RESULT folder");
  const std::filesystem::path result = args.positional()[2];
  const auto gt = args.value("gt");
  const auto inputs = args.value("clip");
  if (!gt && !inputs)
    throw Error(
        "eval needs --gt CLIP (a synthetic clip with gt/) or --clip CLIP (any clip: geometric and "
        "temporal scores only)");
  const Clip clip = Clip::open(gt ? *gt : *inputs);
  const std::vector<UvMap> maps = readUvMaps(result / "uv", clip);
  const std::string name =
      args.value("name", std::filesystem::absolute(result).filename().string());
  EvalReport report;
  {
    ProgressLine line;
    report = gt ? evaluate(maps, clip, name, line.sink())
                : evaluateAgainstInputs(maps, clip, name, line.sink());
  }
  const std::string clipName = std::filesystem::absolute(clip.folder()).filename().string();
  std::cout << markdownHeader() << markdownRow(report, clipName);
  if (gt) {
    std::cout << "AP (share of pixels under 1..15 cm):";
    for (double a : report.ap) std::printf(" %.3f", a);
    std::cout << "\n";
  }
  nlohmann::json scores = report;
  if (const auto retextured = args.value("retextured")) {
    if (!gt) throw UsageError("--retextured needs --gt (the answer is the synthetic clip's)");
    const RetextureScore r = scoreRetexture(*retextured, clip, *ColorConfig::builtIn());
    std::printf(
        "re-texture against gt/answer: mean error %.4f (linear RGB), outer 2 px %.4f, SSIM "
        "%.4f, grain %.4f (the answer's %.4f)\n",
        r.error, r.rimError, r.ssim, r.grain, r.answerGrain);
    const nlohmann::json part = r;
    for (const char* key : {"retexture_error", "retexture_rim_error", "retexture_ssim",
                            "retexture_grain", "answer_grain"})
      scores[key] = part.at(key);
  }
  if (const auto json = args.value("json")) writeTextAtomically(*json, scores.dump(2) + "\n");
  if (const auto md = args.value("markdown"))
    writeTextAtomically(*md, markdownHeader() + markdownRow(report, clipName));
  if (const auto plot = args.value("plot")) {
    if (!gt) throw UsageError("--plot needs --gt (the AP curve needs ground truth)");
    writeApPlot(*plot, {report}, "AP: " + clipName);
  }
  return 0;
}

}  // namespace weft::cli
