#pragma once

#include <string>
#include <vector>

namespace weft {

class Clip;
class ColorConfig;

//! What `weft-cli info` and the GUI say about a clip: what it holds, what is missing for fitting
//! and re-texturing, and what is inconsistent (each problem names the file).
struct ClipReport {
  std::vector<std::string> facts;
  std::vector<std::string> missing;
  std::vector<std::string> problems;

  bool ok() const { return problems.empty(); }
  //! The report as indented text, one finding a line.
  std::string text() const;
};

//! Reads every file of the clip once (headers for frames, whole files for layers) and reports.
ClipReport inspectClip(const Clip& clip, const ColorConfig& colors);

}  // namespace weft
