#include "BenchReport.h"

#include <fstream>
#include <sstream>
#include <thread>

#include "common/AtomicFile.h"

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
