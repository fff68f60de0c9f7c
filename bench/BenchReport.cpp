#include "BenchReport.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "clip/Clip.h"
#include "common/AtomicFile.h"
#include "io/ImageIO.h"
#include "uvfit/FitJob.h"

namespace weft::bench {

std::string machineDescription() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, model = "unknown CPU";
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  }
  return std::to_string(std::thread::hardware_concurrency()) + " x " + model;
}

void writeSection(const std::filesystem::path& markdown, const std::string& name,
                  const std::string& content) {
  std::string text;
  std::error_code ec;
  if (std::filesystem::exists(markdown, ec)) text = readTextFile(markdown);
  if (text.empty())
    text =
        "# Benchmarks\n\nEach section is written by the program it names; rerun it to refresh.\n";
  const std::string begin = "<!-- " + name + ":begin -->", end = "<!-- " + name + ":end -->";
  const std::string section = begin + "\n" + content + end;
  const size_t b = text.find(begin), e = text.find(end);
  if (b != std::string::npos && e != std::string::npos && e > b)
    text.replace(b, e + end.size() - b, section);
  else
    text += "\n" + section + "\n";
  writeTextAtomically(markdown, text);
}

}  // namespace weft::bench

namespace weft::bench {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::vector<double> lossTrace(const std::filesystem::path& result) {
  std::ifstream in(result / "losses.csv");
  std::vector<double> losses;
  std::string line;
  std::getline(in, line);  // the header
  while (std::getline(in, line)) {
    const size_t comma = line.find(',');
    if (comma != std::string::npos) losses.push_back(std::stod(line.substr(comma + 1)));
  }
  return losses;
}

ProgressSink progressLine(const std::string& label) {
  return [label](double fraction, const std::string& line) {
    std::fprintf(stderr, "\r%s %5.1f%%  %s   ", label.c_str(), 100 * fraction, line.c_str());
    return true;
  };
}

ScoredFit fitAndScore(const Clip& clip, const FitSettings& settings,
                      const std::filesystem::path& result, const ProgressSink& progress,
                      bool resume) {
  if (!resume) std::filesystem::remove_all(result);
  const auto start = std::chrono::steady_clock::now();
  runFit(clip, settings, result, resume, progress);
  if (progress) std::fprintf(stderr, "\n");
  ScoredFit s;
  s.seconds = secondsSince(start);
  s.steps = static_cast<int>(lossTrace(result).size());
  s.report = evaluate(readUvMaps(result / "uv", clip), clip, "fit", nullptr);
  return s;
}

HoldoutScore scoreHoldout(const Clip& clip) {
  HoldoutScore score;
  double iouSum = 0;
  int heldFrames = 0;
  for (int t = 0; t < clip.frameCount(); ++t) {
    const Image truth =
        readImage(clip.folder() / "gt/holdout" / frameFileName(clip.frameNumber(t), ".png"));
    const Image holdout = clip.holdout(t), mask = clip.mask(t);
    long both = 0, either = 0, onlyFound = 0, truthPixels = 0;
    for (int y = 0; y < mask.height; ++y)
      for (int x = 0; x < mask.width; ++x) {
        if (mask.at(x, y) < 0.5f) continue;
        const bool a = truth.at(x, y) >= 0.5f, b = holdout.at(x, y) >= 0.5f;
        both += a && b, either += a || b, onlyFound += b && !a, truthPixels += a;
      }
    if (truthPixels > 0)
      iouSum += double(both) / either, ++heldFrames;
    else
      score.falsePixels += onlyFound;
  }
  score.iou = heldFrames ? iouSum / heldFrames : NAN;
  return score;
}

}  // namespace weft::bench
