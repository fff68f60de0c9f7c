// A DensePose IUV image (either channel layout).
#include "FuzzInput.h"
#include "io/DensePose.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace weft;
  const auto file = fuzz::freshFolder() / "input.png";
  fuzz::writeBytes(file, data, size);
  fuzz::loadOrRefuse([&] { readDensePose(file); });
  return 0;
}
