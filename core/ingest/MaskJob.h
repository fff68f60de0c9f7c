#pragma once

#include <array>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "common/Progress.h"
#include "ingest/Masks.h"

namespace weft {

class Clip;

//! What `weft-cli mask` does to a clip's masks/: make them from one source, optionally intersect
//! them with the masks already there, then clean them up.
struct MaskSettings {
  std::vector<std::string> parts;  //!< from the clip's DensePose: body parts (densePoseParts)
  //! Never garment: these DensePose parts (bare skin, say) are GrabCut's sure background and are
  //! cut from any source's mask; their outline is eroded by 2 px, since DensePose's edges are
  //! rough.
  std::vector<std::string> excludeParts;
  std::string screen;  //!< from the frames: "green" or "blue" screen key
  std::array<int, 4> grabCut{0, 0, 0,
                             0};  //!< from the frames: GrabCut in this x, y, w, h (w 0: none)
  bool intersect = false;         //!< keep only what the existing masks also cover
  //! Instead of a source: carry the masks of these keyframes to the other frames along optical
  //! flow, frame by frame; the keyframes' own masks stay exactly as they are.
  std::vector<int> propagateFrom;
  //! How each step is refined: "snapcut" (local colour and shape models along the edge,
  //! snapCutMask) or "grabcut" (GrabCut on the whole frame around the carried edge, propagateMask).
  std::string propagation = "snapcut";
  MaskCleanup cleanup;
  int firstFrame = 0;
  int lastFrame = -1;

  bool operator==(const MaskSettings& o) const;
};

void to_json(nlohmann::json& j, const MaskSettings& s);
void from_json(const nlohmann::json& j, MaskSettings& s);

//! Rewrites masks/ of frames firstFrame..lastFrame (each file atomically). GrabCut refines the
//! frame's existing mask when there is one; with `intersect` it starts from the rectangle alone and
//! the existing mask (a person matte, say) then cuts its result. Throws weft::Error when the clip
//! lacks what is asked.
void runMaskEdit(const Clip& clip, const MaskSettings& settings, const ProgressSink& progress);

//! `mask` (of the frame `from`) carried to the frame `to` along DIS flow (every pixel of `to`
//! takes the mask where the flow says it was), then refined by GrabCut on `to` around that edge.
Image propagateMask(const Image& mask, const Image& from, const Image& to);

}  // namespace weft
