#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/AtomicFile.h"
#include "common/Error.h"

// std::optional as JSON: null when empty (nlohmann 3.11.2 has no serializer of its own for it).
namespace nlohmann {
template <typename T>
struct adl_serializer<std::optional<T>> {
  static void to_json(json& j, const std::optional<T>& value) {
    j = value ? json(*value) : json(nullptr);
  }
  static void from_json(const json& j, std::optional<T>& value) {
    if (j.is_null())
      value.reset();
    else
      value = j.get<T>();
  }
};
}  // namespace nlohmann

namespace weft {

// The settings structs list their fields once, as `Fields{}(settings, visit)` calling
// visit("json_key", member) for each; these turn that list into JSON and back, so that keys,
// comparison and presets cannot drift apart. Reading is strict: a key the list does not have is
// refused (a misspelt key would otherwise leave its setting at the default without a word), and
// a bad value's error names its key; keys missing from the JSON keep their defaults.

template <typename S, typename Fields>
void fieldsToJson(nlohmann::json& j, const S& s, Fields fields) {
  j = nlohmann::json::object();
  fields(s, [&](const char* key, const auto& value) { j[key] = value; });
}

//! nlohmann's message without its "[json.exception.type_error.302] " prefix.
inline std::string jsonMessage(const nlohmann::json::exception& e) {
  const std::string what = e.what();
  const size_t end = what.find("] ");
  return end == std::string::npos ? what : what.substr(end + 2);
}

template <typename S, typename Fields>
void fieldsFromJson(const nlohmann::json& j, S& s, Fields fields) {
  if (!j.is_object())
    throw Error("must be an object of settings, not " + std::string(j.type_name()));
  std::vector<std::string> known;
  fields(s, [&](const char* key, auto& value) {
    known.push_back(key);
    if (!j.contains(key)) return;
    try {
      j.at(key).get_to(value);
    } catch (const Error& e) {
      throw Error(std::string(key) + ": " + e.what());
    } catch (const nlohmann::json::exception& e) {
      throw Error(std::string(key) + ": " + jsonMessage(e));
    }
  });
  for (const auto& item : j.items()) {
    bool listed = false;
    for (const std::string& k : known) listed = listed || k == item.key();
    if (!listed) throw Error("unknown key '" + item.key() + "'");
  }
}

//! Reads a JSON file of settings (`what` names them in messages: "fit settings") over `s`; throws
//! weft::Error naming the file and the key for anything unreadable, unknown or of the wrong type.
template <typename S>
void readSettingsFile(const std::filesystem::path& file, const char* what, S& s) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(readTextFile(file));
  } catch (const nlohmann::json::exception& e) {
    throw Error(file.string() + ": malformed " + what + " (" + jsonMessage(e) + ")");
  }
  try {
    j.get_to(s);
  } catch (const Error& e) {
    throw Error(file.string() + ": " + what + ": " + e.what());
  } catch (const nlohmann::json::exception& e) {
    throw Error(file.string() + ": " + what + ": " + jsonMessage(e));
  }
}

}  // namespace weft
