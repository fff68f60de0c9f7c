// weft-cli: the headless face of Weft, for batch work and render farms. Links weft_core only.
#include "Commands.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>

#include "FarmCommands.h"
#include "ModelCommands.h"
#include "OptionValues.h"
#include "ProgressLine.h"
#include "SyntheticCommands.h"
#include "clip/Clip.h"
#include "clip/ClipReport.h"
#include "clip/LayerOverlay.h"
#include "color/ColorConfig.h"
#include "common/BuildInfo.h"
#include "common/ComputeDevice.h"
#include "common/Error.h"
#include "common/JsonFields.h"
#include "common/LargeBuffers.h"
#include "common/SingleThreadedMath.h"
#include "ingest/Import.h"
#include "ingest/MaskJob.h"
#include "project/Project.h"
#include "retexture/ExportJob.h"
#include "retexture/RenderJob.h"
#include "uvfit/FitJob.h"
#include "uvfit/MotionHoldout.h"

namespace weft {

namespace {

constexpr int kMaxFrames = 10000000;  // frame indices and steps of an import

using cli::frameRange;
using cli::maskCleanup;
using cli::projectArgument;
using cli::rectangle;
using cli::renderOptions;
using cli::requireClip;
using cli::runEstimateCommand;
using cli::runFarmCommand;
using cli::runModelsCommand;
using cli::runNormalsCommand;
using cli::UsageError;

int runInfo(const cli::Arguments& args) {
  const Clip clip = Clip::open(requireClip(args, "info"));
  const auto colors = ColorConfig::load(args.value("ocio", ""));
  const ClipReport report = inspectClip(clip, *colors);
  std::cout << clip.folder().string() << "\n" << report.text();
  return report.ok() ? 0 : 1;
}

int runImportCommand(const cli::Arguments& args) {
  if (args.positional().size() < 3)
    throw UsageError("import needs a SOURCE (a video, an image, a folder or a #### pattern)");
  const auto out = args.value("out");
  if (!out) throw UsageError("import needs --out CLIP");
  ImportSettings s;
  if (const auto as = args.value("as")) s.layer = parseEnum<ImportLayer>(*as);
  s.start = args.integer("start", s.start, 0, kMaxFrames);
  s.end = args.integer("end", s.end, -1, kMaxFrames);
  s.step = args.integer("step", s.step, 1, kMaxFrames);
  s.maxSize = args.integer("max-size", s.maxSize, 0, 65536);
  s.crop = rectangle(args, "crop");
  s.fps = args.number("fps", s.fps);
  s.colorSpace = args.value("color-space", s.colorSpace);
  const auto colors = ColorConfig::load(args.value("ocio", ""));
  colors->requireColorSpace(
      s.colorSpace, args.value("color-space") ? "--color-space" : "the default --color-space");
  if (const auto labels = args.value("labels")) s.labels = splitList(*labels);
  s.labelSet = args.value("label-set", s.labelSet);
  s.screen = args.value("screen", s.screen);
  s.threshold = static_cast<float>(args.number("threshold", s.threshold));
  s.cleanup = maskCleanup(args);
  s.normals.range = args.value("range", s.normals.range);
  s.normals.flipX = args.flag("flip-x");
  s.normals.flipY = args.flag("flip-y");
  s.normals.flipZ = args.flag("flip-z");
  ImportReport report;
  {
    cli::ProgressLine line;
    report = runImport(args.positional()[2], *out, s, *colors, line.sink());
  }
  std::printf("%d frames of %dx%d into %s/%s\n", report.frames, report.width, report.height,
              out->c_str(), nameOf(s.layer));
  for (const std::string& w : report.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  return 0;
}

int runMaskCommand(const cli::Arguments& args) {
  const Clip clip = Clip::open(requireClip(args, "mask"));
  if (const auto result = args.value("holdout-from-motion")) {
    MotionHoldoutSettings motion;
    motion.thresholdPx = args.number("motion-threshold", motion.thresholdPx);
    cli::ProgressLine line;
    runHoldoutFromMotion(clip, *result, motion, line.sink());
    return 0;
  }
  MaskSettings s;
  if (const auto parts = args.value("parts")) s.parts = splitList(*parts);
  if (const auto parts = args.value("exclude-parts")) s.excludeParts = splitList(*parts);
  s.screen = args.value("screen", s.screen);
  s.grabCut = rectangle(args, "grabcut");
  s.intersect = args.flag("intersect");
  s.cleanup = maskCleanup(args);
  s.propagation = args.value("propagation", s.propagation);
  if (const auto keys = args.value("propagate"))
    for (const std::string& k : splitList(*keys)) {
      try {
        s.propagateFrom.push_back(std::stoi(k));
      } catch (const std::exception&) {
        throw UsageError("--propagate needs frame indices such as 0,24, not '" + *keys + "'");
      }
    }
  frameRange(args, s.firstFrame, s.lastFrame);
  cli::ProgressLine line;
  runMaskEdit(clip, s, line.sink());
  return 0;
}

int runRender(const cli::Arguments& args) {
  if (args.positional().size() < 3)
    throw UsageError("render needs a CLIP folder or a PROJECT.weft");
  const std::filesystem::path target = args.positional()[2];
  const auto colors = ColorConfig::load(args.value("ocio", ""));
  // A project brings its clip, fit result and render settings; options given here override them.
  const std::optional<Project> project = projectArgument(target);
  const Clip clip = project ? openProjectClip(*project) : Clip::open(target);
  RenderSettings settings = project ? project->render : RenderSettings{};
  settings.output = args.value("out", "");
  if (settings.output.empty()) throw UsageError("render needs --out (a video or a #### pattern)");
  const auto result = args.value("uv");
  const std::filesystem::path resultPath = result    ? std::filesystem::path(*result)
                                           : project ? resultFolder(*project)
                                                     : "";
  if (resultPath.empty()) throw UsageError("render needs --uv RESULT (a fit result)");
  renderOptions(args, *colors, settings,
                project ? "project " + target.string() : "the default --texture-space");
  if (settings.texture.file.empty()) throw UsageError("render needs --texture IMAGE");
  settings.featherPixels = args.number("feather", settings.featherPixels);
  settings.edge = args.value("edge", settings.edge);
  settings.codec = args.value("codec", settings.codec);
  if (args.flag("no-audio")) settings.keepAudio = false;
  cli::ProgressLine line;
  runRender(clip, *colors, resultPath / "uv", settings, resultPath / "cache", line.sink());
  return 0;
}

int runExport(const cli::Arguments& args) {
  const Clip clip = Clip::open(requireClip(args, "export"));
  const auto colors = ColorConfig::load(args.value("ocio", ""));
  const auto out = args.value("out");
  if (!out) throw UsageError("export needs --out DIR");
  const auto result = args.value("uv");
  if (!result) throw UsageError("export needs --uv RESULT (a fit result)");
  ExportSettings settings;
  renderOptions(args, *colors, settings.render);
  if (const auto passes = args.value("passes")) settings.passes = splitList(*passes);
  const bool needsTexture =
      std::count(settings.passes.begin(), settings.passes.end(), "stmap") +
          std::count(settings.passes.begin(), settings.passes.end(), "albedo") +
          std::count(settings.passes.begin(), settings.passes.end(), "matte") +
          std::count(settings.passes.begin(), settings.passes.end(), "grain") >
      0;
  if (needsTexture && settings.render.texture.file.empty())
    throw UsageError("the stmap, albedo, matte and grain passes need --texture IMAGE");
  settings.gridVideo = args.flag("grid-video");
  cli::ProgressLine line;
  runExport(clip, *colors, std::filesystem::path(*result) / "uv", settings, *out,
            std::filesystem::path(*result) / "cache", line.sink());
  return 0;
}

int runPreview(const cli::Arguments& args) {
  const Clip clip = Clip::open(requireClip(args, "preview"));
  const auto colors = ColorConfig::load(args.value("ocio", ""));
  OverlaySettings settings;
  settings.output = args.value("out", "");
  if (settings.output.empty()) throw UsageError("preview needs --out (a video or a #### pattern)");
  if (const auto layer = args.value("layer")) settings.layer = parseEnum<OverlayLayer>(*layer);
  if (const auto result = args.value("uv"))
    settings.uvFolder = (std::filesystem::path(*result) / "uv").string();
  settings.opacity = static_cast<float>(args.number("opacity", settings.opacity));
  settings.gridSpacing = static_cast<float>(args.number("grid", settings.gridSpacing));
  settings.sequenceStart = args.integer("start", settings.sequenceStart, 0, 99999999);
  frameRange(args, settings.firstFrame, settings.lastFrame);
  cli::ProgressLine line;
  runOverlay(clip, *colors, settings, line.sink());
  return 0;
}

int runFitCommand(const cli::Arguments& args) {
  // A project brings its clip (with its layers), result folder and fit settings.
  const std::filesystem::path target = requireClip(args, "fit");
  const std::optional<Project> project = projectArgument(target);
  const Clip clip = project ? openProjectClip(*project) : Clip::open(target);
  const std::string out = args.value("out", project ? resultFolder(*project).string() : "");
  if (out.empty()) throw UsageError("fit needs --out RESULT");
  FitSettings settings = project && !args.value("preset")
                             ? project->fit
                             : FitSettings::named(args.value("preset", "default"));
  // Over the preset: a partial file changes only its keys (a result's settings.json has them all).
  if (const auto file = args.value("settings")) readSettingsFile(*file, "fit settings", settings);
  settings.iterations = args.integer("iters", settings.iterations, 0, 100000000);
  settings.seed = static_cast<unsigned>(args.number("seed", settings.seed));
  settings.device = args.value("device", settings.device);
  cli::ProgressLine line;
  try {
    runFit(clip, settings, out, args.flag("resume"), line.sink());
  } catch (const Cancelled&) {
    std::fprintf(
        stderr,
        "\nweft-cli: stopped; the checkpoint is in %s/checkpoint.pt (continue with --resume)\n",
        out.c_str());
    return 130;
  }
  return 0;
}

int runColorSpaces(const cli::Arguments& args) {
  const auto colors = ColorConfig::load(args.value("ocio", ""));
  std::cout << colorNamesText(*colors) << "displays:\n";
  for (const auto& display : colors->displays()) {
    std::cout << "  " << display << ":";
    for (const auto& view : colors->views(display)) std::cout << " [" << view << "]";
    std::cout << "\n";
  }
  return 0;
}

int runVersion(const cli::Arguments&) {
  std::cout << "weft-cli " << WEFT_VERSION << "\n";
  for (const auto& line : libraryVersions()) std::cout << "  " << line << "\n";
  std::cout << "devices:";
  for (const auto& device : availableDevices()) std::cout << " " << device;
  std::cout << "\n";
  return 0;
}

// Options several commands share, written once.
const cli::Option kOcio{"ocio", "FILE",
                        "OpenColorIO config (default: $OCIO, else Weft's built-in config)"};
const cli::Option kFrames{"frames", "A-B",
                          "frame indices to write (default all), so a farm can split a shot"};
const cli::Option kStart{"start", "N", "number of the first file of a sequence (default 1001)"};
const std::vector<cli::Option> kPlacement{
    {"texture", "IMAGE", "the new fabric (any image OpenImageIO reads)"},
    {"texture-space", "NAME",
     "the texture's colour space: a space, role or alias of the OCIO config (default "
     "color_picking, the config's role for 8-bit sRGB images)"},
    {"scale", "CM", "cm of cloth per repeat of the texture (default 20)"},
    {"rotate", "DEG", "turn the pattern"},
    {"offset", "U,V", "shift the pattern, in repeats"},
    {"wrap", "MODE",
     "periodic (a tiling fabric), clamp (a stretched edge) or decal (one copy with its alpha)"},
    {"shading", "METHOD",
     "auto, normals, texture-median, blurred-luminance, bilateral or constant (default auto: "
     "normals where the clip has them)"},
    {"shading-color", "MODE",
     "grey (the light taken as white), plate (the light's colour from the whole frame) or "
     "garment (from the garment against --garment-color) (default grey)"},
    {"garment-color", "R,G,B",
     "the old garment's own colour, linear, that the light's colour is measured against "
     "(implies --shading-color garment)"},
    {"no-grain", "",
     "add no grain to the new cloth (by default it gets as much as the plate's grain measures, "
     "none on a clean plate)"},
    {"shutter", "DEG",
     "motion-blur the new cloth along the garment's motion for a shutter open DEG degrees "
     "(180 is film's; default 0, none)"}};
const std::vector<cli::Option> kCleanup{{"fill-holes", "", "clean-up: fill holes in the masks"},
                                        {"largest", "", "clean-up: keep the largest region only"},
                                        {"grow", "N", "clean-up: grow the masks by N pixels"},
                                        {"shrink", "N", "clean-up: shrink the masks by N pixels"},
                                        {"feather", "PX", "clean-up: soften the masks' edge"}};

// `options` with `shared` in place of the entry named "*".
std::vector<cli::Option> with(std::vector<cli::Option> options,
                              const std::vector<cli::Option>& shared) {
  const auto at = std::find_if(options.begin(), options.end(),
                               [](const cli::Option& o) { return std::string(o.name) == "*"; });
  options.insert(options.erase(at), shared.begin(), shared.end());
  return options;
}

}  // namespace

const std::vector<cli::Command>& commands() {
  static const std::vector<cli::Command> table{
      {"info",
       {"info CLIP"},
       "Frames, size, fps, which inputs are present, what is missing or inconsistent (exit status "
       "1 when there are problems).",
       {kOcio},
       runInfo},
      {"import",
       {"import SOURCE --out CLIP"},
       "A video (anything FFmpeg reads), an image, a folder of images or a #### sequence into a "
       "clip folder (frames/, clip.json), or with --as one layer of an existing clip, cropped and "
       "resized to its frames.",
       with({{"out", "CLIP", "the clip folder to write"},
             {"as", "LAYER",
              "what SOURCE holds: frames, masks, normals, densepose or holdout (default frames)"},
             {"start", "N", "first source frame (default 0)"},
             {"end", "N", "last source frame (default the last)"},
             {"step", "N", "take every Nth source frame (default 1)"},
             {"crop", "X,Y,W,H",
              "take this panel of each source picture (e.g. one quarter of a 2x2 grid video)"},
             {"max-size", "PX", "frames: the longer side at most this"},
             {"fps", "F", "frames: the clip's frame rate (default: the video's / step)"},
             {"color-space", "NAME",
              "frames: the clip's colour space, a space, role or alias of the OCIO config "
              "(default color_picking, the config's role for 8-bit sRGB images)"},
             {"labels", "A,B",
              "masks from a human-parsing label map: these labels (e.g. dress, upper-clothes, "
              "skirt, "
              "coat)"},
             {"label-set", "SET", "the label map's set: lip or atr"},
             {"screen", "COLOUR", "masks from a screen key (a person matte): green or blue"},
             {"threshold", "T", "masks from alpha or grey: above T (default 0.5)"},
             {"*", "", ""},
             {"range", "R",
              "normals: how they are stored, auto, unit ([0,1] as n = 2c - 1) or signed"},
             {"flip-x", "", "normals: negate x"},
             {"flip-y", "",
              "normals: negate y (Weft warns, naming the frame, when a convention looks wrong)"},
             {"flip-z", "", "normals: negate z"},
             kOcio},
            kCleanup),
       runImportCommand},
      {"mask",
       {"mask CLIP"},
       "Make or clean the clip's masks/.",
       with({{"parts", "P1,P2",
              "from DensePose parts: torso, upper-arms, lower-arms, hands, upper-legs, lower-legs, "
              "feet, head"},
             {"exclude-parts", "P1,P2",
              "these DensePose parts are never garment (GrabCut's sure background; cut from any "
              "source's mask), e.g. bare arms"},
             {"screen", "COLOUR", "from a screen key of the frames: green or blue"},
             {"grabcut", "X,Y,W,H", "OpenCV GrabCut in this rectangle (from the existing mask)"},
             {"intersect", "", "keep only what the existing masks also cover"},
             {"propagate", "K1,K2",
              "carry the masks of these keyframes to the other frames along optical flow, frame "
              "by frame (the keyframes stay as they are)"},
             {"propagation", "METHOD",
              "how --propagate refines each step: snapcut (local colour and shape models along "
              "the edge; default) or grabcut (GrabCut around the carried edge)"},
             {"holdout-from-motion", "RESULT",
              "instead of masks: holdout/ where something moves unlike the garment fitted in "
              "RESULT (a hand, an arm passing in front), added to what holdout/ has; fit again "
              "with it"},
             {"motion-threshold", "PX",
              "how far a pixel's flow may miss the fitted garment's motion (working px, default "
              "3)"},
             {"*", "", ""},
             {"frames", "A-B", "which frames (default all)"}},
            kCleanup),
       runMaskCommand},
      {"normals",
       {"normals CLIP --model MODEL", "normals CLIP --flat"},
       "Run a normal estimator over the frames into normals/ (as `estimate --normals`), or write "
       "flat normals (0, 0, 1) for a clip that has none: the map then keeps to the image plane.",
       {{"model", "MODEL",
         "an installed model's name, or an ONNX or TorchScript file with its recipe MODEL.json "
         "beside it (docs/models.md)"},
        {"device", "DEVICE", "where to run it: cpu, cuda or auto (default cpu)"},
        {"flat", "", "flat normals instead of a model"}},
       runNormalsCommand},
      {"estimate",
       {"estimate CLIP|PROJECT.weft [--normals MODEL] [--parsing MODEL --garment L1,L2 "
        "--holdout L3,L4] [--matte MODEL]"},
       "Make a clip's layers with learned models, as an import would: normals/ from a normal "
       "estimator, masks/ from a human parser's garment labels (kept inside a person matte when "
       "one is given), holdout/ from the parser's labels in front of the garment. A project's "
       "layers go into its assets. Models are installed names or files (docs/models.md).",
       {{"normals", "MODEL", "a normal estimator"},
        {"parsing", "MODEL", "a human parser (LIP, ATR or its own labels)"},
        {"garment", "L1,L2", "the parser's labels that are the garment, e.g. upper-clothes,dress"},
        {"holdout", "L1,L2",
         "the parser's labels in front of the garment: label names or the groups hands, arms, "
         "legs, hair, face"},
        {"matte", "MODEL", "a person matte model"},
        {"fill-holes", "", "clean-up of the masks: fill holes"},
        {"largest", "", "clean-up of the masks: keep the largest region"},
        {"device", "DEVICE", "where to run TorchScript models: cpu, cuda or auto (default cpu)"}},
       runEstimateCommand},
      {"models",
       {"models list", "models add FILE --as NAME [--recipe RECIPE.json]"},
       "The learned models Weft knows (with licence and where the official file is published) and "
       "those installed in the model folder ($WEFT_MODELS, else ~/.local/share/weft/models). "
       "`add` checks a file you fetched (SHA-256, opens it, runs it once on a blank frame) and "
       "installs it with its recipe; Weft itself downloads nothing.",
       {{"as", "NAME", "the name to install it under (a known model's name takes its recipe)"},
        {"recipe", "RECIPE.json", "the recipe of a model Weft does not know (docs/models.md)"}},
       runModelsCommand},
      {"preview",
       {"preview CLIP --out OUT"},
       "The frames with a layer blended over them, to a video (.mp4, .mkv H.264, .mov ProRes, "
       ".avi Motion-JPEG) or an image sequence (out/frame.####.png).",
       {{"out", "OUT",
         "a video name or a sequence pattern such as out/frame.####.exr (any OIIO format; %04d "
         "works too)"},
        {"layer", "L",
         "mask, holdout, normals, facing-away (cloth showing its back, orange), uv-grid (lines "
         "of constant u, v), uv-colours (u, v as red, green), "
         "fit-quality (the fit's distortion, green to red), fold-lines (where a fold may hide "
         "cloth, magenta) or none (default mask)"},
        {"uv", "RESULT", "for the UV layers: a fit or baseline result (its uv/ and quality/)"},
        {"opacity", "A", "of the layer, 0-1 (default 0.5)"},
        {"grid", "N", "uv-grid: a line every N pixels of the map (default 10)"},
        kFrames,
        kStart,
        kOcio},
       runPreview},
      {"synth",
       {"synth --preset NAME --out CLIP"},
       "Simulate a garment and write a clip with its ground truth (docs/synthetic.md).",
       {{"preset", "NAME",
         "sheet, skirt, dress or tshirt (default dress); folds, diagonal-folds or tube: an "
         "analytic developable surface with exact UV"},
        {"out", "CLIP", "the clip folder to write"},
        {"frames", "N", "frames to simulate (default 16)"},
        {"size", "S", "frame side in pixels (default 256)"},
        {"seed", "K", "the random seed (default 1)"},
        {"texture", "PRINT",
         "the print on the cloth: stripes, checks, prints, plain or auto (default auto)"},
        {"fps", "F", "frame rate (default 24)"},
        {"substeps", "N", "simulation steps per frame (default 16)"},
        {"iterations", "N", "constraint passes per step (default 10)"},
        {"occluder", "KIND",
         "none, arm or hand: a body part that sweeps in front of the garment (default none; its "
         "true holdout goes to gt/holdout/)"},
        {"occluder-share", "S", "the share of the frames it is in view (default 0.4)"},
        {"background", "KIND",
         "plain (default) or cluttered: a patterned wall close to the garment's colour, with "
         "posters"},
        {"light", "KIND",
         "white (default), coloured (pink), mixed (a warm key and a cool fill; the true shading "
         "in gt/shading/ is RGB for these two) or moving (a white key that sweeps from left to "
         "right over the clip)"},
        {"grain", "SIGMA",
         "the camera's grain: noise of spread SIGMA in the frames' values, 0-1 (default 0)"},
        {"shutter", "DEG",
         "motion blur: the shutter open DEG degrees of the frame interval, centred on the frame "
         "(default 0, an instant)"},
        {"answer-texture", "IMAGE",
         "also write the re-texture's answer to gt/answer/: the clip re-textured with IMAGE "
         "through its true UV and shading, through the same shutter and grain"},
        {"answer-scale", "CM", "cm of cloth per repeat of the answer's texture (default 20)"},
        {"sheet", "PNG", "also write a contact sheet of the clip"}},
       cli::runSynthCommand},
      {"baseline",
       {"baseline CLIP --method METHOD --out RESULT"},
       "Write the UV maps of a method that needs no training to RESULT/uv/.",
       {{"method", "METHOD",
         "identity (the identity map) or proxy (the extrapolated-DensePose proxy; default)"},
        {"out", "RESULT", "the result folder to write"}},
       cli::runBaselineCommand},
      {"fit",
       {"fit CLIP --out RESULT", "fit PROJECT.weft"},
       "Fit the garment's UV map and write RESULT/uv/ (docs/method.md). Ctrl-C writes a "
       "checkpoint and stops; --resume continues from it. With a project, its clip and layers, "
       "its fit settings and its result folder (options given here override them).",
       {{"out", "RESULT", "the result folder to write"},
        {"preset", "NAME",
         "starting settings: default (Weft's field solver), preview, local-global (the "
         "local/global solver, which stops when converged), network (Weft's network), paper "
         "(the paper's settings) or paper-warm (the paper's, started at the proxy and run until "
         "settled)"},
        {"iters", "N", "training steps (default or 0: automatic, as settings.json then records)"},
        {"seed", "K", "the random seed"},
        {"device", "DEVICE", "where to train: cpu, cuda or auto (default cpu)"},
        {"settings", "FILE",
         "settings as JSON read over the preset (or the project's settings): its keys replace "
         "theirs, so a result's settings.json, which has every key, replaces them all; a key it "
         "does not know is refused by name"},
        {"resume", "",
         "continue from RESULT/checkpoint.pt (the number of steps and the device may change)"}},
       runFitCommand},
      {"farm",
       {"farm submit PROJECT.weft --out SEQUENCE [--chunk N]", "farm status PROJECT.weft"},
       "Send a project to a render farm's engine (Slurm): its fit as one job, its render as an "
       "array job of frame chunks that starts when the fit succeeded, each running this weft-cli "
       "on the project (a shared disk); `status` reports the jobs (exit status 0 when done, 3 "
       "while "
       "running, 1 when one failed). docs/farm.md maps the jobs onto OpenCue and Deadline.",
       {{"out", "SEQUENCE", "the render's image sequence (a #### pattern)"},
        {"chunk", "N", "frames per render task (default 10)"},
        {"engine", "ENGINE", "the farm's engine: slurm (default)"},
        {"partition", "NAME", "the engine's queue (default its own)"},
        {"no-fit", "", "render only: the project's fit result is there"}},
       runFarmCommand},
      {"render",
       {"render CLIP --uv RESULT --texture IMAGE --out OUT", "render PROJECT.weft --out OUT"},
       "Re-texture the garment: the new texture through the fitted UV map, times the frames' "
       "shading, over the frames (video or sequence). With a project, its clip, fit and settings "
       "(a farm renders a GUI project this way); options given here override the project's.",
       with(
           {{"out", "OUT", "a video name or a sequence pattern (####)"},
            {"uv", "RESULT", "the fit result"},
            {"*", "", ""},
            {"feather", "PX", "soft edge inside the garment (default 1.5)"},
            {"edge", "MODE",
             "what the soft edge blends the new cloth with: background (what lies behind the "
             "old cloth there, the default) or frame (the frame itself, its old cloth too)"},
            kFrames,
            kStart,
            {"codec", "CODEC",
             "a video's codec: auto (.mov ProRes 422 HQ, .avi Motion-JPEG, otherwise H.264), h264, "
             "prores or mjpeg"},
            {"no-audio", "", "do not copy the source video's audio track"},
            kOcio},
           kPlacement),
       runRender},
      {"export",
       {"export CLIP --uv RESULT --out DIR"},
       "Passes for compositing, one image sequence each under DIR/PASS/: a Nuke STMap of the "
       "placed texture (float EXR, origin bottom-left), the raw UV map, the new albedo, the "
       "shading, the re-textured garment as a premultiplied RGBA matte, the grain the render adds "
       "to it, the garment's motion vectors (Nuke's convention) and the UV-grid overlay.",
       with({{"out", "DIR", "the folder for the passes"},
             {"uv", "RESULT", "the fit result"},
             {"passes", "P1,P2",
              "stmap, uv, albedo, shading, matte, grain, motion, grid (default all but motion)"},
             {"grid-video", "", "the grid pass as DIR/grid/grid.mp4 instead of frames"},
             {"*", "", ""},
             kFrames,
             kStart,
             kOcio},
            kPlacement),
       runExport},
      {"eval",
       {"eval RESULT --gt CLIP", "eval RESULT --clip CLIP"},
       "Score RESULT/uv/ against a synthetic clip's ground truth, or against any clip's own "
       "inputs: geometric (the normals) and temporal (optical flow) errors.",
       {{"gt", "CLIP", "a synthetic clip with gt/"},
        {"clip", "CLIP", "any clip: geometric and temporal scores only"},
        {"json", "F",
         "also write the scores as JSON (with --gt also the share of the garment facing away "
         "from the camera, and the UV error over it and over the rest)"},
        {"markdown", "F", "also write them as a markdown table row"},
        {"plot", "PNG", "the AP curve (with --gt)"},
        {"retextured", "DIR",
         "also score the re-textured frames in DIR (weft-cli render's) against the clip's "
         "gt/answer/ (with --gt; make it with synth --answer-texture)"},
        {"name", "NAME", "the method's name in reports (default: RESULT's folder name)"}},
       cli::runEvalCommand},
      {"colorspaces",
       {"colorspaces"},
       "The names the OCIO config accepts where a colour space is asked for (its spaces with their "
       "aliases, and its roles), its displays and views.",
       {kOcio},
       runColorSpaces},
      {"version",
       {"version"},
       "Library versions and the compute devices this build can use.",
       {},
       runVersion},
  };
  return table;
}

}  // namespace weft
