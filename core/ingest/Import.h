#pragma once

#include <array>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "color/ColorConfig.h"
#include "common/EnumNames.h"
#include "common/Progress.h"
#include "ingest/Masks.h"
#include "ingest/Normals.h"

namespace weft {

//! What `weft-cli import` does: one plain value from the command line or the GUI to the importer.
//! What an import's source holds: the frames (they make the clip), or a layer of an existing clip.
//! The names are the layers' folders.
enum class ImportLayer { Frames, Masks, Normals, DensePose, Holdout };
inline const EnumNames<ImportLayer>& enumNames(ImportLayer) {
  static const EnumNames<ImportLayer> names{"import layer",
                                            {{ImportLayer::Frames, "frames"},
                                             {ImportLayer::Masks, "masks"},
                                             {ImportLayer::Normals, "normals"},
                                             {ImportLayer::DensePose, "densepose"},
                                             {ImportLayer::Holdout, "holdout"}}};
  return names;
}

struct ImportSettings {
  ImportLayer layer = ImportLayer::Frames;
  int start = 0;                        //!< first source frame
  int end = -1;                         //!< last source frame (-1: the last)
  int step = 1;                         //!< every step-th source frame
  int maxSize = 0;                      //!< frames: the longer side at most this (0: as they are)
  std::array<int, 4> crop{0, 0, 0, 0};  //!< x, y, width, height in source pixels (width 0: none)
  double fps = 0;  //!< frames: the clip's; 0 takes the source's (25 for images) / step
  std::string colorSpace = color_role::kImages;  //!< frames: their colour space (ClipSettings)

  // masks: labels of a human-parsing map, a screen key, or else the alpha / grey level
  std::string labelSet = "lip";
  std::vector<std::string> labels;
  std::string screen;  //!< "green" or "blue": the source is a screen key (a person matte)
  float threshold = 0.5f;
  MaskCleanup cleanup;

  NormalEncoding normals;  //!< normals: how the source stores them

  bool operator==(const ImportSettings& o) const;
};

void to_json(nlohmann::json& j, const ImportSettings& s);
void from_json(const nlohmann::json& j, ImportSettings& s);

//! What an import found.
struct ImportReport {
  int frames = 0;
  int width = 0;
  int height = 0;
  std::vector<std::string> warnings;  //!< each names the file it is about
};

//! "X,Y,W,H" (pixels, W and H positive) as a crop or a rectangle; throws weft::Error naming `what`
//! and the text otherwise. The one reading of these options for the command line and the GUI.
std::array<int, 4> parseRectangle(const std::string& text, const std::string& what);
//! "a,b,c" as its non-empty items (label names, body parts, passes).
std::vector<std::string> splitList(const std::string& text);

//! What an import would read from SOURCE (as runImport takes it): how many frames, at what rate
//! (0: images, whose rate the import chooses), and frame `index` as stored, for a preview.
struct SourcePreview {
  int frames = 0;
  double fps = 0;
  Image frame;
};
SourcePreview previewSource(const std::filesystem::path& source, int index = 0);

//! Imports SOURCE (a video file, an image, a folder of images or a #### / %04d sequence pattern)
//! into the clip folder: with layer "frames" a new clip (frames/ as PNG, 16-bit PNG or half EXR as
//! deep as the source, and clip.json with fps, colour space and the video's sound); otherwise one
//! file per frame of the existing clip in that layer's folder, cropped like the frames were and
//! resized to them (refused when the aspect ratio differs). Normals are written in Weft's
//! convention as float EXR and checked against the masks when the clip has them. Throws
//! weft::Error naming the file and the problem; never leaves a half-written layer under its name.
//! With an asset folder (a project's), layers go there instead of into the clip folder. The frames'
//! colour space must be one of `colors` (deep frames say it in their EXR header).
ImportReport runImport(const std::filesystem::path& source, const std::filesystem::path& clipFolder,
                       const ImportSettings& settings, const ColorConfig& colors,
                       const ProgressSink& progress, const std::filesystem::path& assets = {});

}  // namespace weft
