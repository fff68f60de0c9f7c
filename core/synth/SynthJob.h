#pragma once

#include <filesystem>
#include <functional>

#include "common/Progress.h"
#include "io/Image.h"
#include "synth/SynthSettings.h"

namespace weft {

//! The re-texture's answer of one instant (docs/synthetic.md, "The re-texture's answer"): given
//! the frame (linear RGB), its true UV map (u, v in pixels of arc length, chart, valid), its true
//! shading (1 or 3 channels), where the garment is seen (1 channel, 0 or 1) and the cloth's
//! scale, the frame with a second texture laid in that UV under that shading (linear RGB).
using AnswerRenderer =
    std::function<Image(const Image& linear, const Image& uv, const Image& shading,
                        const Image& seen, double cmPerPixel)>;

//! Simulates the preset's garment and writes a complete clip folder with ground truth to `out`
//! (docs/synthetic.md lists the files). With `answer`, also the re-texture's answer to
//! gt/answer/, through the same shutter and grain as the frames. Deterministic for the same
//! settings. Throws weft::Error on bad settings and Cancelled when the sink asks to stop.
SynthReport runSynth(const SynthSettings& settings, const std::filesystem::path& out,
                     const ProgressSink& progress, const AnswerRenderer& answer = {});

}  // namespace weft
