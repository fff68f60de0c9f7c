// A project file (NAME.weft), with the folders it names.
#include <string>
#include <vector>

#include "FuzzInput.h"
#include "project/Project.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace weft;
  const auto file = fuzz::freshFolder() / "shot.weft";
  fuzz::writeBytes(file, data, size);
  fuzz::loadOrRefuse([&] {
    std::vector<std::string> warnings;
    const Project project = readProject(file, &warnings);
    resultFolder(project);
  });
  return 0;
}
