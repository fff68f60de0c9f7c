#pragma once

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "common/Error.h"

namespace weft {

// A settings enum and its spellings, listed once: declare
//   inline const EnumNames<Solver>& enumNames(Solver) { static const EnumNames<Solver> n{...};
//   return n; }
// beside the enum, and nameOf, parseEnum and JSON (through the templates below) follow from it.
template <typename E>
struct EnumNames {
  const char* what;  //!< what the value is, for messages: "solver"
  std::initializer_list<std::pair<E, const char*>> names;
};

template <typename E>
const char* nameOf(E value) {
  for (const auto& [e, name] : enumNames(E{}).names)
    if (e == value) return name;
  return "?";
}

//! The spellings of E, as "a, b or c", for messages and help texts.
template <typename E>
std::string namesOf() {
  std::string list;
  const auto& names = enumNames(E{}).names;
  size_t i = 0;
  for (const auto& entry : names) {
    if (i) list += i + 1 == names.size() ? " or " : ", ";
    list += entry.second;
    ++i;
  }
  return list;
}

//! Throws weft::Error naming the value and the spellings it may take.
template <typename E>
E parseEnum(const std::string& text) {
  for (const auto& [e, name] : enumNames(E{}).names)
    if (text == name) return e;
  throw Error(std::string(enumNames(E{}).what) + " '" + text + "' is unknown (use " + namesOf<E>() +
              ")");
}

template <typename E, typename = decltype(enumNames(E{}))>
void to_json(nlohmann::json& j, const E& value) {
  j = nameOf(value);
}

template <typename E, typename = decltype(enumNames(E{}))>
void from_json(const nlohmann::json& j, E& value) {
  if (!j.is_string())
    throw Error(std::string(enumNames(E{}).what) + " must be a name (" + namesOf<E>() + ")");
  value = parseEnum<E>(j.get<std::string>());
}

}  // namespace weft
