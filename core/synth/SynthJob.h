#pragma once

#include <filesystem>

#include "common/Progress.h"
#include "synth/SynthSettings.h"

namespace weft {

//! Simulates the preset's garment and writes a complete clip folder with ground truth to `out`
//! (docs/synthetic.md lists the files). Deterministic for the same settings. Throws weft::Error on
//! bad settings and Cancelled when the sink asks to stop.
SynthReport runSynth(const SynthSettings& settings, const std::filesystem::path& out,
                     const ProgressSink& progress);

}  // namespace weft
