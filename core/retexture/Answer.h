#pragma once

#include <filesystem>

#include "common/Progress.h"
#include "retexture/FabricTexture.h"

namespace weft {

class Clip;
class ColorConfig;

//! The end-to-end truth of a synthetic clip (docs/synthetic.md, "The re-texture's answer"): each
//! frame re-textured with `placement` through the clip's true UV maps (gt/uv) and true shading
//! (gt/shading, grey or RGB), the same texture filter as Weft's render and no feather; the frame
//! itself where there is no garment or an occluder hides it (gt/holdout). Written to gt/answer/ in
//! the frames' own encoding, with the placement in gt/answer/answer.json. Throws weft::Error
//! naming what is missing for a clip without that truth.
void writeRetextureAnswer(const Clip& clip, const ColorConfig& colors,
                          const TexturePlacement& placement,
                          const std::filesystem::path& cacheFolder, const ProgressSink& progress);

//! The placement gt/answer/answer.json holds.
TexturePlacement answerPlacement(const Clip& clip);

}  // namespace weft
