#include "BenchReport.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "clip/Clip.h"
#include "common/AtomicFile.h"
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

double lateFall(const std::vector<double>& losses) {
  const int n = static_cast<int>(losses.size());
  if (n < 2) return NAN;
  const int window = std::max(1, n / 50), mark = std::max(window, static_cast<int>(0.9 * n));
  auto mean = [&](int end) {
    double sum = 0;
    for (int k = end - window; k < end; ++k) sum += losses[k];
    return sum / window;
  };
  const double last = mean(n);
  return (mean(mark) - last) / last;
}

ScoredFit fitAndScore(const Clip& clip, const FitSettings& settings,
                      const std::filesystem::path& result) {
  std::filesystem::remove_all(result);
  const auto start = std::chrono::steady_clock::now();
  runFit(clip, settings, result, false, nullptr);
  ScoredFit s;
  s.seconds = secondsSince(start);
  s.steps = static_cast<int>(lossTrace(result).size());
  s.report = evaluate(readUvMaps(result / "uv", clip), clip, "fit", nullptr);
  return s;
}

}  // namespace weft::bench
