#pragma once

#include <filesystem>

namespace weft::test {

//! Saves a TorchScript normal estimator that returns its input's colours as normals stored in
//! [0, 1], at half the input size, and its MODEL.json (input 32x24, mean and std 0.5, unit range).
void writeTinyNormalModel(const std::filesystem::path& model);

}  // namespace weft::test
