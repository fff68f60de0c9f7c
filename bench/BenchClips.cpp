#include "BenchClips.h"

#include <cmath>
#include <random>

#include "io/ImageIO.h"
#include "synth/SynthJob.h"

namespace fs = std::filesystem;

namespace weft::bench {

const std::vector<Preset>& presets() {
  static const std::vector<Preset> list{
      {"sheet", 101}, {"skirt", 102}, {"dress", 103}, {"tshirt", 104}};
  return list;
}

SynthSettings synthSettings(const Preset& preset, int frames, int size) {
  SynthSettings s;
  s.preset = preset.name;
  s.seed = preset.seed;
  s.frames = frames;
  s.size = size;
  return s;
}

void writeNoisyCopy(const fs::path& from, const fs::path& to, unsigned seed) {
  fs::remove_all(to);
  fs::copy(from, to, fs::copy_options::recursive);
  std::mt19937 random(seed);
  std::normal_distribution<float> noise(0.0f, static_cast<float>(kNormalNoise));
  for (const auto& entry : fs::directory_iterator(to / "normals")) {
    Image n = readImage(entry.path());
    for (size_t p = 0; p + 2 < n.pixels.size(); p += n.channels) {
      float* v = &n.pixels[p];
      const float len0 = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      if (len0 < 1e-6f) continue;
      for (int c = 0; c < 3; ++c) v[c] = v[c] / len0 + noise(random);
      const float len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      for (int c = 0; c < 3; ++c) v[c] /= len;
    }
    writeImage(entry.path(), n, n.storedType);
  }
}

void makeClips(const fs::path& folder, int frames) {
  for (const Preset& p : presets()) {
    const fs::path path = folder / p.name;
    if (fs::exists(path / "clip.json")) continue;
    runSynth(synthSettings(p, frames, 256), path, nullptr);
  }
  if (!fs::exists(folder / "dress-noisy/clip.json"))
    writeNoisyCopy(folder / "dress", folder / "dress-noisy", 17);
}

}  // namespace weft::bench
