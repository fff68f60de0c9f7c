// Writes a fold clip (see support/FoldClip.h): weft-make-fold-clip OUT [frames] [size]
#include <cstdio>
#include <cstdlib>

#include "FoldClip.h"
#include "common/Error.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: weft-make-fold-clip OUT [frames] [size]\n");
    return 2;
  }
  weft::test::FoldClipOptions options;
  options.frames = argc > 2 ? std::atoi(argv[2]) : 24;
  options.width = options.height = argc > 3 ? std::atoi(argv[3]) : 128;
  options.shiftPerFrame = 1;
  options.flow = false;  // keeps the bundled clip small; Weft computes flow itself
  try {
    weft::test::writeFoldClip(argv[1], options);
  } catch (const weft::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
