// A human-parsing label map (grey ids or a palette PNG) and a matte, as `weft-cli mask` and the
// mask import read them.
#include "FuzzInput.h"
#include "ingest/Masks.h"
#include "io/ImageIO.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace weft;
  const auto file = fuzz::freshFolder() / "input.png";
  fuzz::writeBytes(file, data, size);
  fuzz::loadOrRefuse([&] {
    const Image labels = readImage(file);
    maskFromLabels(labels, parsingLabelIds("lip", {"upper-clothes", "dress"}), file.string());
    maskFromImage(labels, 0.5f);
  });
  return 0;
}
