#include "clip/ClipSettings.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "common/AtomicFile.h"
#include "common/Error.h"

using nlohmann::json;

namespace weft {

namespace {
constexpr int kFormatVersion = 1;

// Reads an optional key, naming it when its value has the wrong type.
template <typename T>
T field(const json& j, const char* key, const T& fallback) {
  if (!j.contains(key)) return fallback;
  try {
    return j.at(key).get<T>();
  } catch (const json::exception&) {
    throw Error(std::string(key) + " has the wrong type (" + j.at(key).dump() + ")");
  }
}

bool axisValue(const json& j, const char* key, const char* positive, const char* negative,
               bool fallback) {
  if (!j.contains(key)) return fallback;
  const std::string value = field<std::string>(j, key, "");
  if (value == positive) return true;
  if (value == negative) return false;
  throw Error(std::string("normals.") + key + " must be \"" + positive + "\" or \"" + negative +
              "\", not \"" + value + "\"");
}
}  // namespace

void to_json(json& j, const ClipSettings& s) {
  j = json{{"version", kFormatVersion},
           {"fps", s.fps},
           {"color_space", s.colorSpace},
           {"normals",
            {{"x", s.normals.xRight ? "right" : "left"},
             {"y", s.normals.yUp ? "up" : "down"},
             {"z", s.normals.zTowardsCamera ? "towards-camera" : "away-from-camera"}}}};
  if (!s.sourceVideo.empty()) j["source_video"] = s.sourceVideo;
  if (s.cmPerPixel) j["cm_per_pixel"] = *s.cmPerPixel;
  if (!s.audioFrom.empty())
    j["audio"] = {{"file", s.audioFrom}, {"start_seconds", s.audioStartSeconds}};
}

void from_json(const json& j, ClipSettings& s) {
  if (!j.is_object()) throw Error("expected a JSON object");
  // A misspelt key would otherwise leave its setting at the default without a word.
  for (const auto& item : j.items()) {
    static const char* known[] = {"version",      "fps",   "color_space", "normals",
                                  "source_video", "audio", "cm_per_pixel"};
    if (std::find(std::begin(known), std::end(known), item.key()) == std::end(known))
      throw Error("unknown key '" + item.key() + "'");
  }
  const ClipSettings defaults;
  const int version = field(j, "version", kFormatVersion);
  if (version > kFormatVersion)
    throw Error("version " + std::to_string(version) + " is newer than this Weft reads (" +
                std::to_string(kFormatVersion) + ")");
  s.fps = field(j, "fps", defaults.fps);
  if (!(s.fps > 0.0)) throw Error("fps must be positive");
  s.colorSpace = field(j, "color_space", defaults.colorSpace);
  if (j.contains("normals")) {
    const json& n = j.at("normals");
    s.normals.xRight = axisValue(n, "x", "right", "left", true);
    s.normals.yUp = axisValue(n, "y", "up", "down", true);
    s.normals.zTowardsCamera = axisValue(n, "z", "towards-camera", "away-from-camera", true);
  }
  s.sourceVideo = field(j, "source_video", std::string());
  s.audioFrom.clear();
  s.audioStartSeconds = 0;
  if (j.contains("audio")) {
    s.audioFrom = field(j.at("audio"), "file", std::string());
    s.audioStartSeconds = field(j.at("audio"), "start_seconds", 0.0);
  }
  s.cmPerPixel.reset();
  if (j.contains("cm_per_pixel")) {
    s.cmPerPixel = field(j, "cm_per_pixel", 0.0);
    if (!(*s.cmPerPixel > 0.0)) throw Error("cm_per_pixel must be positive");
  }
}

ClipSettings readClipSettings(const std::filesystem::path& path) {
  const std::string text = readTextFile(path);
  try {
    return json::parse(text).get<ClipSettings>();
  } catch (const json::exception& e) {
    throw Error(path.string() + ": malformed clip settings (" + e.what() + ")");
  } catch (const Error& e) {
    throw Error(path.string() + ": " + e.what());
  }
}

void writeClipSettings(const std::filesystem::path& path, const ClipSettings& settings) {
  writeTextAtomically(path, json(settings).dump(2) + "\n");
}

}  // namespace weft
