#pragma once

#include <filesystem>
#include <functional>

#include "io/Image.h"
#include "retexture/FabricTexture.h"

namespace weft {

class Clip;

//! One instant of a synthetic clip's end-to-end truth (docs/synthetic.md, "The re-texture's
//! answer"), what weft-cli synth --answer-texture hands the generator: the frame `linear` with
//! `texture` laid in the true UV map `uv` (pixels of arc length, validity in its 4th channel)
//! under the true `shading` (grey or RGB) wherever the garment is `seen`, with the same texture
//! filter as Weft's render and no feather. Linear RGB.
Image answerFrame(const FabricTexture& texture, const Image& linear, const Image& uv,
                  const Image& shading, const Image& seen, double cmPerPixel);

//! answerFrame with `texture` (which must outlive it), as the generator's AnswerRenderer takes it.
std::function<Image(const Image&, const Image&, const Image&, const Image&, double)> answerRenderer(
    const FabricTexture& texture);

//! Writes the answer's placement to CLIP/gt/answer/answer.json, atomically.
void writeAnswerPlacement(const std::filesystem::path& clipFolder,
                          const TexturePlacement& placement);

//! The placement gt/answer/answer.json holds.
TexturePlacement answerPlacement(const Clip& clip);

}  // namespace weft
