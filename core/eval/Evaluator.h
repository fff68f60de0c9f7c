#pragma once

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "clip/UvMap.h"
#include "common/Progress.h"

namespace weft {

class Clip;

//! The scores of one frame (NaN where a score does not apply to the frame).
struct FrameScores {
  double uvErrorCm = 0;       //!< with the clip's alignment
  double uvErrorFrameCm = 0;  //!< with this frame's own alignment
  double photometric = 0;     //!< frame 0 warped here through the UV maps, mean |RGB| 0-255, over
                              //!< the pixels whose cloth frame 0 showed (by the ground truth)
  double geometric = 0;       //!< L_geo against the clip's normals
  double temporalPx = 0;      //!< mean |g_t(x) - g_t+1(x + flow)| in UV pixels
};

//! How a UV result scores against a synthetic clip's ground truth, the way the paper's Table 1
//! does (docs/method.md, "How the paper measures"); see docs/benchmarks.md for the definitions.
struct EvalReport {
  std::string method;
  int frames = 0;
  double cmPerPixel = 0;
  size_t pixels = 0;     //!< garment pixels scored, over all frames
  double uvErrorCm = 0;  //!< mean UV error, one similarity alignment per panel for the clip
  double uvErrorStdCm = 0;
  double uvErrorFrameCm = 0;  //!< mean over frames of the error with per-frame alignments
  //! The scored pixels whose normal (the clip's) points away from the camera, where the garment
  //! shows its back and one continuous map cannot follow it: their share, and the UV error
  //! (clip-aligned) over them and over the rest (NaN where there are none).
  double facingAwayShare = 0;
  double uvErrorFacingAwayCm = 0;
  double uvErrorFacingCm = 0;
  std::vector<double> ap;  //!< share of pixels with UV error below 1, 2, ... 15 cm
  double photometric = 0;  //!< mean over frames 1..n-1
  double geometric = 0;    //!< mean over frames
  double temporalPx = 0;   //!< mean over frames 0..n-2 (NaN for one frame)
  std::vector<FrameScores> perFrame;
};

void to_json(nlohmann::json& j, const EvalReport& r);

//! `prediction` (one map per frame) placed as the truth's: each map's UV under the clip's
//! per-panel similarity to gt/uv (the alignment the UV error is measured after; pixels the truth
//! does not cover take the first panel's), so that a texture laid through it lands where the
//! truth lays it (the re-texture's answer). Throws weft::Error naming what is missing.
std::vector<UvMap> alignedToTruth(const std::vector<UvMap>& prediction, const Clip& truth);

//! Scores `prediction` (one map per frame of the clip) against the clip's gt/ folder: gt/uv for
//! the UV error, gt/flow and gt/occlusion for the temporal error, normals/ for the geometric
//! error, frames/ for the photometric error. Throws weft::Error naming what is missing.
EvalReport evaluate(const std::vector<UvMap>& prediction, const Clip& truth,
                    const std::string& method, const ProgressSink& progress);

//! What can be scored without ground truth (real clips): the geometric error against the clip's
//! normals and the temporal error along optical flow (the clip's flow/ where it has it, else DIS
//! with a forward-backward check for occlusion), per frame and as means; UV, AP and photometric
//! scores are NaN.
EvalReport evaluateAgainstInputs(const std::vector<UvMap>& prediction, const Clip& clip,
                                 const std::string& method, const ProgressSink& progress);

//! The header and separator lines of the markdown table that markdownRow fills.
std::string markdownHeader();
//! One row of the benchmark table.
std::string markdownRow(const EvalReport& report, const std::string& clipName);

//! Draws the AP curves of several reports into one PNG (x: threshold in cm, y: share of pixels).
void writeApPlot(const std::filesystem::path& png, const std::vector<EvalReport>& reports,
                 const std::string& title);

}  // namespace weft
