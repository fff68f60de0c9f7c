#pragma once

#include <filesystem>
#include <vector>

#include "common/Progress.h"
#include "io/Image.h"

namespace weft {

class Clip;
struct PreparedClip;

//! How `weft-cli mask --holdout-from-motion RESULT` tells a hand from the cloth it passes over.
struct MotionHoldoutSettings {
  double thresholdPx = 3.0;  //!< a flow vector may miss the fitted map by this much (working px)
};

//! Frame t's pixels on the working grid that something moving in front of the cloth covers:
//! garment pixels whose flow, both to the next frame and from the previous one (the one there is at
//! the clip's ends), misses the garment's fitted motion by more than the threshold. The fitted
//! map (the prepared clip's proxy, set from a fit's maps by startFromMaps) follows the cloth, where
//! DIS follows whatever moves; specks are removed and small gaps closed.
Image motionHoldout(const PreparedClip& fitted, int t, const MotionHoldoutSettings& settings);

//! Each frame's `found` (motionHoldout) refined by colour: the garment pixels within 32 px of what
//! was found whose colour is 3x likelier that of what was found over the clip than that of the
//! cloth away from it, in regions that touch what was found. DIS
//! bends the flow of the cloth beside a hand and misses parts of the hand itself; the hand's
//! colour tells them apart.
std::vector<Image> colourRefined(const PreparedClip& fitted, const std::vector<Image>& found);

//! Writes holdout/ for every frame of the clip from a fit result of it (RESULT/uv, its settings and
//! its flow cache): motionHoldout refined by colourRefined, at full resolution, joined to the
//! holdout a frame already has, so that nothing painted is lost. Fit again with it: the held-out
//! pixels then leave the losses. Throws weft::Error naming the result when it is not a fit of this
//! clip.
void runHoldoutFromMotion(const Clip& clip, const std::filesystem::path& result,
                          const MotionHoldoutSettings& settings, const ProgressSink& progress);

}  // namespace weft
