// ffprobe's line about a video stream, which sets the decoder's colour correction.
#include <string>

#include "FuzzInput.h"
#include "io/VideoReader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string probed(reinterpret_cast<const char*>(data), size);
  for (int height : {480, 1080}) weft::decoderMatrixCorrection(probed, height);
  return 0;
}
