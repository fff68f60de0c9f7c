#include "TempDir.h"

#include <cstdlib>
#include <string>

namespace weft::test {

TempDir::TempDir() {
  std::string templ = (std::filesystem::temp_directory_path() / "weft-test-XXXXXX").string();
  path_ = ::mkdtemp(templ.data());
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::vector<std::string> leftovers(const std::filesystem::path& folder) {
  std::vector<std::string> found;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (name.front() == '.' && name != ".weft-lock") found.push_back(entry.path().string());
  }
  return found;
}

}  // namespace weft::test
