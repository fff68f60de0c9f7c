#include "clip/ClipSettings.h"

#include <nlohmann/json.hpp>

#include "common/AtomicFile.h"
#include "common/Error.h"
#include "common/JsonFields.h"

using nlohmann::json;

namespace weft {

namespace {
constexpr int kFormatVersion = 1;

// Reads an optional key, naming it when its value has the wrong type.
template <typename T>
T field(const json& j, const char* key, const T& fallback) {
  if (!j.contains(key)) return fallback;
  T value{};
  try {
    readJsonValue(j.at(key), value);
  } catch (const json::exception&) {
    throw Error(std::string(key) + " has the wrong type (" + j.at(key).dump() + ")");
  } catch (const Error& e) {
    throw Error(std::string(key) + ": " + e.what());
  }
  return value;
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

namespace {
struct AudioFields {
  template <typename S, typename F>
  void operator()(S& s, F&& f) const {
    f("file", s.file);
    f("start_seconds", s.startSeconds);
  }
};
struct ClipFields {
  template <typename S, typename F>
  void operator()(S& s, F&& f) const {
    f("fps", s.fps);
    f("color_space", s.colorSpace);
    f("normals", s.normals);
    f("source_video", s.sourceVideo);
    f("cm_per_pixel", s.cmPerPixel);
    f("audio", s.audio);
  }
};
}  // namespace

void to_json(json& j, const NormalConvention& s) {
  j = {{"x", s.xRight ? "right" : "left"},
       {"y", s.yUp ? "up" : "down"},
       {"z", s.zTowardsCamera ? "towards-camera" : "away-from-camera"}};
}

void from_json(const json& j, NormalConvention& s) {
  if (!j.is_object()) throw Error("must be an object such as {\"x\": \"right\", ...}");
  for (const auto& item : j.items())
    if (item.key() != "x" && item.key() != "y" && item.key() != "z")
      throw Error("unknown key '" + item.key() + "'");
  s.xRight = axisValue(j, "x", "right", "left", true);
  s.yUp = axisValue(j, "y", "up", "down", true);
  s.zTowardsCamera = axisValue(j, "z", "towards-camera", "away-from-camera", true);
}

void to_json(json& j, const ClipAudio& s) {
  fieldsToJson(j, s, AudioFields{});
}

void from_json(const json& j, ClipAudio& s) {
  fieldsFromJson(j, s, AudioFields{});
}

bool ClipSettings::operator==(const ClipSettings& o) const {
  return json(*this) == json(o);
}

void to_json(json& j, const ClipSettings& s) {
  fieldsToJson(j, s, ClipFields{});
  j["version"] = kFormatVersion;
  if (s.sourceVideo.empty()) j.erase("source_video");
  if (!s.cmPerPixel) j.erase("cm_per_pixel");
  if (s.audio.file.empty()) j.erase("audio");
}

void from_json(const json& j, ClipSettings& s) {
  if (!j.is_object()) throw Error("expected a JSON object");
  const int version = field(j, "version", kFormatVersion);
  if (version > kFormatVersion)
    throw Error("version " + std::to_string(version) + " is newer than this Weft reads (" +
                std::to_string(kFormatVersion) + ")");
  json fields = j;
  fields.erase("version");
  s = ClipSettings{};
  fieldsFromJson(fields, s, ClipFields{});
  if (!(s.fps > 0.0 && s.fps <= 1000.0))
    throw Error("fps must be above 0 and at most 1000, not " + std::to_string(s.fps));
  if (s.cmPerPixel && !(*s.cmPerPixel > 0.0 && *s.cmPerPixel < 1e6))
    throw Error("cm_per_pixel must be positive and finite");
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
