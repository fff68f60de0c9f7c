#pragma once

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "common/Progress.h"
#include "eval/Evaluator.h"

namespace weft {
class Clip;
struct FitSettings;
}  // namespace weft

namespace weft::bench {

//! "N x CPU model" of this machine, for the header of a benchmark table.
std::string machineDescription();

//! Replaces the text between "<!-- NAME:begin -->" and "<!-- NAME:end -->" in a markdown file
//! (appending the section when it is not there yet), so each benchmark owns one section.
void writeSection(const std::filesystem::path& markdown, const std::string& name,
                  const std::string& content);

//! Wall seconds since `start`.
double secondsSince(std::chrono::steady_clock::time_point start);

//! The training loss of every step of a fit, from RESULT/losses.csv.
std::vector<double> lossTrace(const std::filesystem::path& result);

//! A sink that keeps one line on stderr: "LABEL  42.0%  step 420/1000 ... eta 3m".
ProgressSink progressLine(const std::string& label);

//! A fit as `weft-cli fit` runs it, into a fresh `result` (or, with `resume`, continuing the
//! checkpoint there), scored against the clip's truth.
struct ScoredFit {
  EvalReport report;
  int steps = 0;       //!< steps or iterations it ran, with those before a resume
  double seconds = 0;  //!< wall time of this run (preparation, solve, writing the result)
};
ScoredFit fitAndScore(const Clip& clip, const FitSettings& settings,
                      const std::filesystem::path& result, const ProgressSink& progress = {},
                      bool resume = false);

//! A clip's holdout/ (one a program found) against the generator's gt/holdout/, within the
//! garment's mask: the mean intersection over union over the frames the truth holds something
//! out in (NaN when there are none), and the pixels held out in the other frames.
struct HoldoutScore {
  double iou = 0;
  long falsePixels = 0;
};
HoldoutScore scoreHoldout(const Clip& clip);

}  // namespace weft::bench
