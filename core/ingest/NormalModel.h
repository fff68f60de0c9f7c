#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "common/Progress.h"
#include "ingest/Normals.h"

namespace weft {

class Clip;

//! How to run a user's normal estimator: the JSON next to the model (MODEL.json beside MODEL.pt).
//! The model takes a (1, 3, height, width) float RGB tensor, display-encoded values in [0, 1]
//! minus `mean`, divided by `std`, and returns (1, 3, h, w) normals stored as `output` says.
struct NormalModelConfig {
  int width = 512;  //!< the input size the model expects
  int height = 512;
  std::array<float, 3> mean{0, 0, 0};
  std::array<float, 3> std{1, 1, 1};
  NormalEncoding output;  //!< range ("unit" or "signed") and axis flips of what the model returns
};

//! Reads MODEL.json (missing keys keep their defaults); throws weft::Error naming the file.
NormalModelConfig readNormalModelConfig(const std::filesystem::path& model);

//! Runs the TorchScript model at `model` over every frame of the clip (on `device`) and writes
//! normals/ in Weft's convention, checked like imported normals; returns the warnings. Throws
//! weft::Error naming the model when it will not load or returns the wrong shape.
std::vector<std::string> runNormalModel(const Clip& clip, const std::filesystem::path& model,
                                        const std::string& device, const ProgressSink& progress);

}  // namespace weft
