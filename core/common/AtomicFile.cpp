#include "common/AtomicFile.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <sstream>

#include "common/Error.h"

namespace fs = std::filesystem;

namespace weft {

namespace {
void syncFile(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

fs::path temporaryName(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  const std::string stem = target.stem().string();
  return target.parent_path() / ("." + stem + ".tmp" + std::to_string(::getpid()) + "-" +
                                 std::to_string(counter++) + target.extension().string());
}
}  // namespace

void writeAtomically(const fs::path& target, const std::function<void(const fs::path&)>& write) {
  std::error_code ec;
  if (!target.parent_path().empty()) fs::create_directories(target.parent_path(), ec);
  const fs::path temporary = temporaryName(target);
  try {
    write(temporary);
  } catch (...) {
    fs::remove(temporary, ec);
    throw;
  }
  syncFile(temporary);
  fs::rename(temporary, target, ec);
  if (ec) {
    fs::remove(temporary, ec);
    throw Error(target.string() + ": cannot write the file (" + ec.message() + ")");
  }
  syncFile(target.parent_path().empty() ? fs::path(".") : target.parent_path());
}

void writeTextAtomically(const fs::path& target, const std::string& text) {
  writeAtomically(target, [&](const fs::path& temporary) {
    std::ofstream out(temporary, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw Error(target.string() + ": cannot write the file");
  });
}

std::string readTextFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace weft
