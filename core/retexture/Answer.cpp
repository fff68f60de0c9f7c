#include "retexture/Answer.h"

#include <nlohmann/json.hpp>

#include "clip/Clip.h"
#include "color/ColorConfig.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "io/ImageIO.h"
#include "retexture/ClipFrame.h"
#include "retexture/RenderJob.h"
#include "retexture/Retexture.h"

namespace fs = std::filesystem;

namespace weft {

void writeRetextureAnswer(const Clip& clip, const ColorConfig& colors,
                          const TexturePlacement& placement, const fs::path& cacheFolder,
                          const ProgressSink& progress) {
  const fs::path gt = clip.folder() / "gt";
  for (const char* needed : {"uv", "shading"})
    if (!fs::is_directory(gt / needed))
      throw Error(clip.folder().string() + ": the re-texture's answer needs the true " + needed +
                  " in gt/" + needed + "/ (a clip made by weft-cli synth)");
  const FabricTexture texture(placement, colors, cacheFolder);
  const double cmPerPixel = clothCmPerPixel(clip);
  fs::create_directories(gt / "answer");
  for (int t = 0; t < clip.frameCount(); ++t) {
    reportProgress(progress, double(t) / clip.frameCount(),
                   "the re-texture's answer: frame " + std::to_string(t + 1) + " of " +
                       std::to_string(clip.frameCount()));
    const std::string name = frameFileName(clip.frameNumber(t), "");
    const ClipFrame in(clip, colors, gt / "uv", t, true, false);
    const Image shading = readImage(gt / "shading" / (name + ".exr"));
    const fs::path holdoutFile = gt / "holdout" / (name + ".png");
    const Image holdout = fs::exists(holdoutFile) ? readImage(holdoutFile) : Image();
    // The whole garment, to its edge: the truth has no feather.
    Image weight = Image::make(in.mask.width, in.mask.height, 1);
    for (int y = 0; y < weight.height; ++y)
      for (int x = 0; x < weight.width; ++x)
        weight.at(x, y) = in.mask.at(x, y) >= 0.5f && in.uv.at(x, y, 3) > 0.5f &&
                                  (holdout.empty() || holdout.at(x, y) < 0.5f)
                              ? 1.0f
                              : 0.0f;
    Image out = retexturedGarment(in.linear, shading, in.uv, weight, texture, cmPerPixel);
    colors.convert(out, colors.linearSpace(), clip.settings().colorSpace);
    for (int y = 0; y < out.height; ++y)
      for (int x = 0; x < out.width; ++x)
        if (weight.at(x, y) <= 0)
          for (int c = 0; c < out.channels; ++c) out.at(x, y, c) = in.stored.at(x, y, c);
    out.storedType = in.stored.storedType;
    writeImage(gt / "answer" / (name + ".png"), out);
  }
  writeTextAtomically(gt / "answer/answer.json",
                      nlohmann::json{{"texture", placement}}.dump(2) + "\n");
  reportProgress(progress, 1.0, "wrote " + (gt / "answer").string());
}

TexturePlacement answerPlacement(const Clip& clip) {
  const fs::path file = clip.folder() / "gt/answer/answer.json";
  if (!fs::exists(file))
    throw Error(clip.folder().string() +
                ": no re-texture answer (make the clip with weft-cli synth --answer-texture)");
  try {
    return nlohmann::json::parse(readTextFile(file)).at("texture").get<TexturePlacement>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(file.string() + ": " + e.what());
  }
}

}  // namespace weft
