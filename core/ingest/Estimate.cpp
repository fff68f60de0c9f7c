#include "ingest/Estimate.h"

#include <memory>
#include <optional>

#include "clip/Clip.h"
#include "clip/ClipSettings.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "ingest/LearnedModel.h"
#include "ingest/ModelLibrary.h"
#include "ingest/Normals.h"
#include "io/ImageIO.h"

namespace fs = std::filesystem;

namespace weft {

namespace {

std::unique_ptr<LearnedModel> openModel(const std::string& nameOrFile, ModelOutput wanted,
                                        const std::string& device) {
  if (nameOrFile.empty()) return nullptr;
  const InstalledModel found = findModel(nameOrFile);
  if (found.recipe.output != wanted)
    throw Error("model '" + nameOrFile + "' makes " + nameOf(found.recipe.output) + ", not " +
                nameOf(wanted) + " (its recipe, " +
                fs::path(found.file).replace_extension(".json").string() + ", says so)");
  return std::make_unique<LearnedModel>(found.file, found.recipe, device);
}

// 1 where the label is one of `ids`, as an 8-bit mask.
Image maskOfLabels(const Image& labels, const std::vector<int>& ids) {
  Image mask = Image::make(labels.width, labels.height, 1);
  mask.storedType = PixelType::UInt8;
  for (size_t p = 0; p < mask.pixels.size(); ++p)
    for (int id : ids)
      if (int(labels.pixels[p]) == id) mask.pixels[p] = 1;
  return mask;
}

}  // namespace

EstimateReport runEstimate(const Clip& clip, const EstimateSettings& s,
                           const ProgressSink& progress) {
  if (s.normals.empty() && s.parsing.empty() && s.matte.empty())
    throw Error("estimate needs a model: normals, a human parser or a person matte");
  if (!s.parsing.empty() && s.garment.empty() && s.holdout.empty())
    throw Error(
        "a human parser needs the garment's labels or the holdout's (e.g. upper-clothes; "
        "hands, arms, hair)");
  if (s.parsing.empty() && (!s.garment.empty() || !s.holdout.empty()))
    throw Error("garment and holdout labels need a human parser (a parsing model)");
  const auto normals = openModel(s.normals, ModelOutput::Normals, s.device);
  const auto parser = openModel(s.parsing, ModelOutput::Parsing, s.device);
  const auto matte = openModel(s.matte, ModelOutput::Matte, s.device);
  std::vector<int> garmentIds, holdoutIds;
  if (parser) {
    const std::string what = "the labels of model " + s.parsing;
    const auto names = parser->recipe().labelNames();
    if (!s.garment.empty()) garmentIds = selectLabels(names, s.garment, what);
    if (!s.holdout.empty()) holdoutIds = selectLabels(names, s.holdout, what);
  }
  const bool makesMasks = !garmentIds.empty() || matte;
  std::optional<StagedFolder> normalsOut, masksOut, holdoutOut;
  EstimateReport report;
  removeStaleTemporaries(clip.layerDirectory(ClipLayer::Mask).parent_path());
  if (normals) normalsOut.emplace(clip.layerDirectory(ClipLayer::Normals));
  if (makesMasks) masksOut.emplace(clip.layerDirectory(ClipLayer::Mask));
  if (!holdoutIds.empty()) holdoutOut.emplace(clip.layerDirectory(ClipLayer::Holdout));

  const int n = clip.frameCount();
  const bool clipMasks = clip.layerCount(ClipLayer::Mask) >= n;
  for (int t = 0; t < n; ++t) {
    reportProgress(progress, double(t) / n,
                   "estimating: frame " + std::to_string(t + 1) + " of " + std::to_string(n));
    const Image frame = clip.frame(t);
    const std::string file = frameFileName(clip.frameNumber(t), ".png");
    Image mask;
    if (parser) {
      const Image labels = labelsFromScores(parser->rawOutput(frame));
      if (!garmentIds.empty()) mask = maskOfLabels(labels, garmentIds);
      if (holdoutOut)
        writeImage(holdoutOut->path() / file, maskOfLabels(labels, holdoutIds), PixelType::UInt8);
    }
    if (matte) {
      const Image person = maskFromImage(matte->rawOutput(frame), 0.5f);
      mask = mask.empty() ? person : intersectMasks(mask, person);
    }
    if (!mask.empty()) {
      if (s.cleanup.any()) mask = cleanMask(mask, s.cleanup);
      writeImage(masksOut->path() / file, mask, PixelType::UInt8);
    } else if (clipMasks) {
      mask = clip.mask(t);
    }
    if (normals) {
      const std::string name =
          normals->file().filename().string() + " on frame " + std::to_string(clip.frameNumber(t));
      const Image decoded = decodeNormals(normals->rawOutput(frame), normals->recipe().normals,
                                          mask.empty() ? nullptr : &mask, name, report.warnings);
      if (!mask.empty())
        for (const std::string& w : checkNormalConvention(decoded, mask, name))
          report.warnings.push_back(w);
      writeImage(normalsOut->path() / frameFileName(clip.frameNumber(t), ".exr"), decoded,
                 PixelType::Float, ColorLabel::data());
    }
  }
  const std::pair<std::optional<StagedFolder>*, ClipLayer> outputs[] = {
      {&normalsOut, ClipLayer::Normals},
      {&masksOut, ClipLayer::Mask},
      {&holdoutOut, ClipLayer::Holdout}};
  for (const auto& [writer, layer] : outputs)
    if (*writer) {
      (*writer)->commit();
      report.layers.push_back(layerFolder(layer));
    }
  // Written in Weft's convention: a clip that said otherwise of its normals no longer does.
  if (normals && clip.assetFolder().empty() && !(clip.settings().normals == NormalConvention{})) {
    ClipSettings settings = clip.settings();
    settings.normals = NormalConvention{};
    writeClipSettings(clip.folder() / "clip.json", settings);
  }
  reportProgress(progress, 1.0, "estimated " + std::to_string(report.layers.size()) + " layers");
  return report;
}

}  // namespace weft
