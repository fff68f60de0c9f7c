#pragma once

// What the fuzz targets share. Weft's loaders read files, so each input is written to a file
// first; and a loader may refuse an input only with weft::Error (a message naming the file):
// anything else that leaves it, and any sanitizer report, is a finding.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "common/Error.h"

namespace weft::fuzz {

//! A folder of this process's own, emptied on every call (the inputs' files go there).
std::filesystem::path freshFolder();

//! Writes bytes to `path`, making its folder.
void writeBytes(const std::filesystem::path& path, const uint8_t* data, size_t size);

//! Runs a load; weft::Error is the loader refusing the input, which is what should happen.
template <typename Load>
void loadOrRefuse(Load&& load) {
  try {
    load();
  } catch (const weft::Error&) {
  }
}

}  // namespace weft::fuzz
