#include "SynthClip.h"

#include "synth/SynthJob.h"

namespace weft::test {

void makeSynthClip(const std::filesystem::path& where, const std::string& preset, int frames,
                   int size, unsigned seed) {
  SynthSettings s;
  s.preset = preset;
  s.frames = frames;
  s.size = size;
  s.seed = seed;
  runSynth(s, where, nullptr);
}

}  // namespace weft::test
