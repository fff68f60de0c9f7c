#pragma once

#include <filesystem>
#include <string>

namespace weft::test {

//! Generates a small synthetic clip (with its ground truth) at `where`, for the suites that share
//! one clip across their tests.
void makeSynthClip(const std::filesystem::path& where, const std::string& preset, int frames,
                   int size, unsigned seed);

}  // namespace weft::test
