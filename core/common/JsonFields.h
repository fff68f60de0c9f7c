#pragma once

#include <nlohmann/json.hpp>

namespace weft {

// The settings structs list their fields once, as `Fields{}(settings, visit)` calling
// visit("json_key", member) for each; these two turn that list into JSON and back, so that keys,
// comparison and presets cannot drift apart. Keys missing from the JSON keep their defaults.

template <typename S, typename Fields>
void fieldsToJson(nlohmann::json& j, const S& s, Fields fields) {
  j = nlohmann::json::object();
  fields(s, [&](const char* key, const auto& value) { j[key] = value; });
}

template <typename S, typename Fields>
void fieldsFromJson(const nlohmann::json& j, S& s, Fields fields) {
  fields(s, [&](const char* key, auto& value) {
    if (j.contains(key)) j.at(key).get_to(value);
  });
}

}  // namespace weft
