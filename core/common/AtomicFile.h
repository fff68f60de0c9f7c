#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace weft {

//! Writes `target` without ever leaving a half-written file behind: `write` fills a temporary file
//! in the same folder (its name keeps the extension, so format-by-extension writers work), which is
//! flushed to disk and renamed over the target only when `write` returned normally.
void writeAtomically(const std::filesystem::path& target,
                     const std::function<void(const std::filesystem::path& temporary)>& write);

//! Writes a text file atomically.
void writeTextAtomically(const std::filesystem::path& target, const std::string& text);

//! Reads a whole text file; throws weft::Error naming the file when it cannot.
std::string readTextFile(const std::filesystem::path& path);

}  // namespace weft
