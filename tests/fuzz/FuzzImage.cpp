// An image file (PNG, EXR or TIFF, by WEFT_FUZZ_EXTENSION) through the reader every frame, mask,
// normal map and texture goes through.
#include "FuzzInput.h"
#include "io/ImageIO.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace weft;
  const auto file = fuzz::freshFolder() / ("input" WEFT_FUZZ_EXTENSION);
  fuzz::writeBytes(file, data, size);
  fuzz::loadOrRefuse([&] { readImageInfo(file); });
  fuzz::loadOrRefuse([&] { readImage(file); });
  fuzz::loadOrRefuse([&] { readColorLabel(file); });
  return 0;
}
