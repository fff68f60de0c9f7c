// A Middlebury .flo file, as the flow cache and a clip's own flow/ hold them.
#include "FuzzInput.h"
#include "io/FlowIO.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace weft;
  const auto file = fuzz::freshFolder() / "input.flo";
  fuzz::writeBytes(file, data, size);
  fuzz::loadOrRefuse([&] { readFlow(file); });
  return 0;
}
