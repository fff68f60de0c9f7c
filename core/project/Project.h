#pragma once

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "clip/Clip.h"
#include "retexture/RenderJob.h"
#include "uvfit/FitSettings.h"

namespace weft {

//! A Weft project (NAME.weft): the clip it works on and the settings of every job, the same value
//! structs core's jobs take, in one versioned JSON file, plus its asset folder (NAME.assets): the
//! masks, normals, DensePose and holdouts made for the clip and the fit result (checkpoint, UV
//! maps). The clip folder keeps only the footage. In memory the paths are absolute; in the file
//! they are relative to the project file's folder, so a project folder can be moved or archived
//! whole.
struct Project {
  static constexpr int kVersion = 2;

  std::string clip;    //!< the clip folder
  std::string assets;  //!< the asset folder ("": the clip folder holds the layers)
  std::string result;  //!< the fit result folder ("": ASSETS/fit, or CLIP/results/fit)
  FitSettings fit;
  RenderSettings render;  //!< texture placement, shading, output

  bool operator==(const Project& o) const;
};

void to_json(nlohmann::json& j, const Project& p);
void from_json(const nlohmann::json& j, Project& p);

//! Reads a project; migrates older versions (version 0: the texture at the top level) and throws
//! weft::Error naming the file and what is wrong (not JSON, truncated, a newer version, a missing
//! clip folder) without touching anything on disk. A missing texture is not fatal: the project
//! opens without it and `warnings` (when given) says so.
Project readProject(const std::filesystem::path& file,
                    std::vector<std::string>* warnings = nullptr);
//! Writes the project atomically (temporary file, fsync, rename): a crash leaves the old version.
void writeProject(const std::filesystem::path& file, const Project& project);

//! Saves the project as `file` with an asset folder of its own beside it (NAME.assets): unless it
//! has one there already, the current layers (the asset folder's or the clip's, normals converted
//! to Weft's convention) and the fit result are copied into a new folder first, which is renamed
//! into place complete (an asset folder's and a fit result's files are shared with the original,
//! hard links on the same disk: copySharingFiles); the JSON is written last, so a crash at any
//! moment leaves the old project whole. An asset folder that only the overwritten project used is
//! removed afterwards. Returns the project as saved.
Project saveProjectAs(const std::filesystem::path& file, const Project& project);

//! The fit result folder: `result`, else ASSETS/fit, else CLIP/results/fit.
std::filesystem::path resultFolder(const Project& project);
//! The project's clip, its layers read from the asset folder.
Clip openProjectClip(const Project& project);

}  // namespace weft
