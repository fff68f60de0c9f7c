#include "retexture/Answer.h"

#include <nlohmann/json.hpp>

#include "clip/Clip.h"
#include "common/AtomicFile.h"
#include "common/Error.h"
#include "retexture/Retexture.h"

namespace fs = std::filesystem;

namespace weft {

Image answerFrame(const FabricTexture& texture, const Image& linear, const Image& uv,
                  const Image& shading, const Image& seen, double cmPerPixel) {
  // The whole garment, to its edge: the truth has no feather.
  Image weight = seen;
  for (size_t p = 0; p < weight.pixels.size(); ++p)
    weight.pixels[p] = seen.pixels[p] >= 0.5f && uv.pixels[4 * p + 3] > 0.5f ? 1.0f : 0.0f;
  return retexturedGarment(linear, shading, uv, weight, texture, cmPerPixel);
}

std::function<Image(const Image&, const Image&, const Image&, const Image&, double)> answerRenderer(
    const FabricTexture& texture) {
  return [&texture](const Image& linear, const Image& uv, const Image& shading, const Image& seen,
                    double cmPerPixel) {
    return answerFrame(texture, linear, uv, shading, seen, cmPerPixel);
  };
}

void writeAnswerPlacement(const fs::path& clipFolder, const TexturePlacement& placement) {
  fs::create_directories(clipFolder / "gt/answer");
  writeTextAtomically(clipFolder / "gt/answer/answer.json",
                      nlohmann::json{{"texture", placement}}.dump(2) + "\n");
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
