#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <type_traits>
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

//! A JSON number as T, refused with weft::Error where T cannot hold it: nlohmann converts with a
//! plain cast, which wraps an integer too large for T and is undefined for a float out of range
//! (a hand-edited "batch": 1e30 would become any number at all).
template <typename T>
T numberAs(const nlohmann::json& j) {
  static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
  if (!j.is_number())
    throw Error("must be a number, not " + std::string(j.type_name()) + " " + j.dump());
  using Limits = std::numeric_limits<T>;
  const auto refuse = [&]() {
    if constexpr (std::is_integral_v<T>)
      return Error("must be a whole number from " + std::to_string(Limits::lowest()) + " to " +
                   std::to_string(Limits::max()) + ", not " + j.dump());
    else
      return Error("is out of range: " + j.dump());
  };
  if constexpr (std::is_integral_v<T>) {
    if (j.is_number_float()) {
      const double v = j.get<double>();
      // Limits::max() + 1 is a power of two, so exact as a double where max() may not be.
      const double below = static_cast<double>(Limits::lowest()),
                   above = 2.0 * static_cast<double>(Limits::max() / 2 + 1);
      if (!(v == std::floor(v) && v >= below && v < above)) throw refuse();
      return static_cast<T>(v);
    }
    if (j.is_number_unsigned()) {
      const auto v = j.get<std::uint64_t>();
      if (v > static_cast<std::uint64_t>(Limits::max())) throw refuse();
      return static_cast<T>(v);
    }
    const auto v = j.get<std::int64_t>();
    if (v < 0 && !std::is_signed_v<T>) throw refuse();
    if constexpr (std::is_signed_v<T>)
      if (v < static_cast<std::int64_t>(Limits::lowest()) ||
          v > static_cast<std::int64_t>(Limits::max()))
        throw refuse();
    return static_cast<T>(v);
  } else {
    const double v = j.get<double>();
    if (!(std::abs(v) <= static_cast<double>(Limits::max()))) throw refuse();
    return static_cast<T>(v);
  }
}

//! Reads `value` from JSON as get_to does, but every number in it (also inside an optional, a
//! vector or an array) through numberAs.
template <typename T>
void readJsonValue(const nlohmann::json& j, T& value);

namespace detail {
template <typename T>
struct IsOptional : std::false_type {};
template <typename T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <typename T>
struct IsVector : std::false_type {};
template <typename T, typename A>
struct IsVector<std::vector<T, A>> : std::true_type {};
template <typename T>
struct IsArray : std::false_type {};
template <typename T, size_t N>
struct IsArray<std::array<T, N>> : std::true_type {};
}  // namespace detail

template <typename T>
void readJsonValue(const nlohmann::json& j, T& value) {
  if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
    value = numberAs<T>(j);
  } else if constexpr (detail::IsOptional<T>::value) {
    if (j.is_null()) {
      value.reset();
    } else {
      typename T::value_type inner{};
      readJsonValue(j, inner);
      value = std::move(inner);
    }
  } else if constexpr (detail::IsVector<T>::value || detail::IsArray<T>::value) {
    if (!j.is_array()) throw Error("must be a list, not " + std::string(j.type_name()));
    T read{};
    if constexpr (detail::IsVector<T>::value) {
      read.resize(j.size());
    } else if (j.size() != read.size()) {
      throw Error("must be a list of " + std::to_string(read.size()) + ", not of " +
                  std::to_string(j.size()));
    }
    for (size_t i = 0; i < j.size(); ++i) readJsonValue(j[i], read[i]);
    value = std::move(read);
  } else {
    j.get_to(value);
  }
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
      readJsonValue(j.at(key), value);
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
