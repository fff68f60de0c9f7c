#pragma once

#include <filesystem>
#include <vector>

#include "synth/SynthSettings.h"

namespace weft::bench {

//! One synthetic preset of the benchmark set, with its seed (never used while tuning, which used
//! 7).
struct Preset {
  const char* name;
  unsigned seed;
};
const std::vector<Preset>& presets();
//! The generator's settings for `preset` with its seed, `frames` frames of `size` px.
SynthSettings synthSettings(const Preset& preset, int frames, int size);

//! The std of the Gaussian noise added to each normal component of the noisy-normals copies.
constexpr double kNormalNoise = 0.1;

//! Generates FOLDER/PRESET for every preset (256 px, `frames` frames) and FOLDER/dress-noisy, the
//! dress with noisy normals; clips already there are kept.
void makeClips(const std::filesystem::path& folder, int frames);

//! A copy of the clip with its normals perturbed by Gaussian noise (kNormalNoise per component,
//! then renormalised).
void writeNoisyCopy(const std::filesystem::path& from, const std::filesystem::path& to,
                    unsigned seed);

}  // namespace weft::bench
