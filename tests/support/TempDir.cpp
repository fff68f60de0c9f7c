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

}  // namespace weft::test
