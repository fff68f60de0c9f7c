#include "FuzzInput.h"

#include <unistd.h>

#include <cstdlib>
#include <fstream>

namespace fs = std::filesystem;

namespace weft::fuzz {

fs::path freshFolder() {
  static const fs::path folder =
      fs::temp_directory_path() / ("weft-fuzz-" + std::to_string(::getpid()));
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

void writeBytes(const fs::path& path, const uint8_t* data, size_t size) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(data), std::streamsize(size));
}

}  // namespace weft::fuzz

// Images up to 256 x 256 pixels (Weft's own limit is 16k x 16k, which at four float channels
// is more than libFuzzer's 2 GiB memory limit, and each near-limit input would take seconds): the
// size check is what the fuzzer should reach, and it reads the limit from here.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ::setenv("WEFT_MAX_IMAGE_PIXELS", "65536", 0);
  return 0;
}
