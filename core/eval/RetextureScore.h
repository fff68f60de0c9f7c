#pragma once

#include <filesystem>
#include <nlohmann/json_fwd.hpp>

namespace weft {

class Clip;
class ColorConfig;

//! How close a re-textured clip is to the synthetic clip's answer (gt/answer/, weft-cli synth
//! --answer-texture), over the garment where no occluder hides it (docs/synthetic.md).
struct RetextureScore {
  int frames = 0;
  size_t pixels = 0;    //!< garment pixels scored, over all frames
  double error = 0;     //!< mean |difference| in linear RGB
  double rimError = 0;  //!< the same over the garment's outer 2 px
  double ssim = 0;      //!< SSIM of the display-encoded luma, mean over the garment
  //! The grain measureGrain finds on the garment (over 3 px inside its edge) in the stored
  //! values, the channels' and frames' mean: of the re-texture and of the answer.
  double grain = 0, answerGrain = 0;
};

void to_json(nlohmann::json& j, const RetextureScore& s);

//! Scores the re-textured frames in `folder` (its image files in name order, one per frame of the
//! clip, in the clip's encoding: what weft-cli render writes) against the clip's answer. Throws
//! weft::Error naming what is missing or does not match.
RetextureScore scoreRetexture(const std::filesystem::path& folder, const Clip& truth,
                              const ColorConfig& colors);

}  // namespace weft
