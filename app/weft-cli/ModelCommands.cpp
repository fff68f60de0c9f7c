#include "ModelCommands.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "OptionValues.h"
#include "ProgressLine.h"
#include "clip/Clip.h"
#include "common/Error.h"
#include "ingest/Estimate.h"
#include "ingest/Import.h"
#include "ingest/ModelLibrary.h"
#include "ingest/Normals.h"
#include "project/Project.h"

namespace fs = std::filesystem;

namespace weft::cli {

namespace {

// A clip folder, or a project whose clip's layers go into its assets.
Clip clipOrProject(const Arguments& args, const char* command) {
  const fs::path target = requireClip(args, command);
  const std::optional<Project> project = projectArgument(target);
  return project ? openProjectClip(*project) : Clip::open(target);
}

int estimate(const Clip& clip, const EstimateSettings& settings) {
  EstimateReport report;
  {
    ProgressLine line;
    report = runEstimate(clip, settings, line.sink());
  }
  for (const std::string& w : report.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  std::cout << "wrote";
  for (const std::string& layer : report.layers) std::cout << " " << layer << "/";
  std::cout << " of " << clip.frameCount() << " frames\n";
  return 0;
}

}  // namespace

int runNormalsCommand(const Arguments& args) {
  const Clip clip = clipOrProject(args, "normals");
  if (args.flag("flat")) {
    writeFlatNormals(clip);
    return 0;
  }
  EstimateSettings s;
  s.normals = args.value("model", "");
  if (s.normals.empty())
    throw UsageError("normals needs --model MODEL (an installed model or a model file) or --flat");
  s.device = args.value("device", s.device);
  return estimate(clip, s);
}

int runEstimateCommand(const Arguments& args) {
  const Clip clip = clipOrProject(args, "estimate");
  EstimateSettings s;
  s.normals = args.value("normals", "");
  s.parsing = args.value("parsing", "");
  s.matte = args.value("matte", "");
  if (const auto labels = args.value("garment")) s.garment = splitList(*labels);
  if (const auto labels = args.value("holdout")) s.holdout = splitList(*labels);
  s.cleanup.fillHoles = args.flag("fill-holes");
  s.cleanup.largestOnly = args.flag("largest");
  s.device = args.value("device", s.device);
  return estimate(clip, s);
}

int runModelsCommand(const Arguments& args) {
  const std::string verb = args.positional().size() > 2 ? args.positional()[2] : "";
  if (verb == "list") {
    std::cout << "known models (fetch the file yourself, then `weft-cli models add FILE --as "
                 "NAME`):\n";
    for (const KnownModel& k : knownModels())
      std::cout << "  " << k.name << ": " << k.title << "\n      " << nameOf(k.recipe.output)
                << ", licence: " << k.licence << "\n      file " << k.file << " (" << k.size
                << ") from " << k.source
                << "\n      sha256: " << (k.sha256.empty() ? "none published" : k.sha256) << "\n";
    std::vector<std::string> problems;
    const auto installed = installedModels(&problems);
    std::cout << "installed in " << modelFolder().string() << ":"
              << (installed.empty() ? " none" : "") << "\n";
    for (const InstalledModel& m : installed)
      std::cout << "  " << m.name << ": " << nameOf(m.recipe.output) << ", "
                << m.recipe.inputSize[0] << "x" << m.recipe.inputSize[1] << ", "
                << m.file.filename().string() << "\n";
    for (const std::string& p : problems) std::fprintf(stderr, "warning: %s\n", p.c_str());
    return 0;
  }
  if (verb == "add") {
    if (args.positional().size() < 4) throw UsageError("models add needs a model FILE");
    const auto name = args.value("as");
    if (!name) throw UsageError("models add needs --as NAME");
    const fs::path file = args.positional()[3];
    const ModelCheck check = addModel(file, *name, args.value("recipe", ""));
    std::cout << file.string() << ": sha256 " << check.sha256 << " (" << check.verdict
              << ")\nopened and ran on a blank frame; installed as " << *name << " in "
              << modelFolder().string() << "\n";
    return 0;
  }
  throw UsageError("models needs list or add (weft-cli help models)");
}

}  // namespace weft::cli
