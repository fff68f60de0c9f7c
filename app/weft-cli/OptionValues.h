#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>

#include "Arguments.h"
#include "ingest/Masks.h"
#include "project/Project.h"
#include "retexture/RenderJob.h"

// Option values that several weft-cli commands read the same way.
namespace weft::cli {

//! The CLIP folder after the command's name; throws weft::Error naming the command without one.
std::string requireClip(const Arguments& args, const char* command);
//! The project when `target` is a PROJECT.weft (its warnings printed), else none.
std::optional<Project> projectArgument(const std::filesystem::path& target);
//! --frames A-B (or A) into first and last frame indices; left alone when not given.
void frameRange(const Arguments& args, int& first, int& last);
//! A rectangle option X,Y,W,H, or all zeros when it is not given.
std::array<int, 4> rectangle(const Arguments& args, const std::string& name);
//! The mask clean-up options of import and mask.
MaskCleanup maskCleanup(const Arguments& args);
//! The options render and export share (texture placement, shading, --start, --frames), over `s`,
//! whose texture colour space must then be one of `colors`: a message says whether the name came
//! from --texture-space or from `settingsOrigin` (a project, or the default).
void renderOptions(const Arguments& args, const ColorConfig& colors, RenderSettings& s,
                   const std::string& settingsOrigin = "the default --texture-space");

}  // namespace weft::cli
