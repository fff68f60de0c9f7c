// A clip folder of two 8 x 8 frames with one fuzzed file in it, picked by the first byte: its
// clip.json, or frame 0's mask, normals (EXR or PNG), DensePose, holdout or forward flow, or a fit
// result's UV map. The clip is opened, the file read through the clip, and the clip inspected as
// `weft-cli info` does.
#include <string>

#include "FuzzInput.h"
#include "clip/Clip.h"
#include "clip/ClipReport.h"
#include "clip/UvMap.h"
#include "color/ColorConfig.h"
#include "io/ImageIO.h"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace weft;
  if (size == 0) return 0;
  const fs::path clipFolder = fuzz::freshFolder() / "clip";
  fs::create_directories(clipFolder / "frames");
  Image frame = Image::make(8, 8, 3);
  for (int n = 0; n < 2; ++n) writeImage(clipFolder / "frames" / frameFileName(n, ".png"), frame);

  struct Target {
    ClipLayer layer;
    const char* extension;
  };
  static const Target targets[] = {{ClipLayer::Mask, ".png"},    {ClipLayer::Normals, ".exr"},
                                   {ClipLayer::Normals, ".png"}, {ClipLayer::DensePose, ".png"},
                                   {ClipLayer::Holdout, ".png"}, {ClipLayer::FlowForward, ".flo"}};
  const int pick = data[0] % 8;
  fs::path file;
  if (pick < 6)
    file =
        clipFolder / layerFolder(targets[pick].layer) / frameFileName(0, targets[pick].extension);
  else if (pick == 6)
    file = clipFolder / "clip.json";
  else
    file = clipFolder / "fit" / "uv" / frameFileName(0, ".exr");
  fuzz::writeBytes(file, data + 1, size - 1);

  fuzz::loadOrRefuse([&] {
    const Clip clip = Clip::open(clipFolder);
    if (pick < 6) {
      switch (targets[pick].layer) {
        case ClipLayer::Mask:
          fuzz::loadOrRefuse([&] { clip.mask(0); });
          break;
        case ClipLayer::Normals:
          fuzz::loadOrRefuse([&] { clip.normals(0); });
          break;
        case ClipLayer::DensePose:
          fuzz::loadOrRefuse([&] { clip.densePose(0); });
          break;
        case ClipLayer::Holdout:
          fuzz::loadOrRefuse([&] { clip.holdout(0); });
          break;
        default:
          fuzz::loadOrRefuse([&] { clip.forwardFlow(0); });
          break;
      }
    } else if (pick == 7) {
      fuzz::loadOrRefuse([&] { readUvMap(clipFolder / "fit" / "uv", clip, 0); });
    }
    inspectClip(clip, *ColorConfig::builtIn());
  });
  return 0;
}
