#pragma once

#include <filesystem>

namespace weft {

//! Writes a contact sheet of a synthetic clip: for four frames across the clip, a row with the
//! frame, its normals as colours, its ground-truth UV as colours, and a UV grid (lines every
//! `gridCm` centimetres) over the frame. For looking at the data, not for measuring it.
void writeContactSheet(const std::filesystem::path& clip, const std::filesystem::path& png,
                       float gridCm = 5.0f);

}  // namespace weft
