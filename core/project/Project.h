#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "retexture/RenderJob.h"
#include "uvfit/FitSettings.h"

namespace weft {

//! A Weft project (NAME.weft): the clip it works on and the settings of every job, the same value
//! structs core's jobs take, in one versioned JSON file. In memory the paths are absolute; in the
//! file they are relative to the project file's folder, so a project folder can be moved or
//! archived whole. Its assets (the fit result) live in the clip folder's results/ unless `result`
//! names another folder.
struct Project {
  static constexpr int kVersion = 1;

  std::string clip;            //!< the clip folder
  std::string result;          //!< the fit result folder ("": CLIP/results/fit)
  FitSettings fit;
  RenderSettings render;       //!< texture placement, shading, output

  bool operator==(const Project& o) const;
};

void to_json(nlohmann::json& j, const Project& p);
void from_json(const nlohmann::json& j, Project& p);

//! Reads a project; migrates older versions (version 0: the texture at the top level) and throws
//! weft::Error naming the file and what is wrong (not JSON, truncated, a newer version, a missing
//! clip folder) without touching anything on disk. A missing texture is not fatal: the project
//! opens without it and `warnings` (when given) says so.
Project readProject(const std::filesystem::path& file, std::vector<std::string>* warnings = nullptr);
//! Writes the project atomically (temporary file, fsync, rename): a crash leaves the old version.
void writeProject(const std::filesystem::path& file, const Project& project);

//! The fit result folder: `result`, or CLIP/results/fit.
std::filesystem::path resultFolder(const Project& project);

}  // namespace weft
