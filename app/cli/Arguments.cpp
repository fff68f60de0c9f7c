#include "Arguments.h"

#include <algorithm>
#include <cmath>

#include "common/Error.h"

namespace weft::cli {

Arguments::Arguments(int argc, char** argv, const std::vector<std::string>& flags) {
  for (int i = 0; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.rfind("--", 0) != 0 || word.size() == 2) {
      positional_.push_back(word);
      continue;
    }
    std::string name = word.substr(2);
    const size_t eq = name.find('=');
    if (eq != std::string::npos) {
      options_[name.substr(0, eq)] = name.substr(eq + 1);
    } else if (std::find(flags.begin(), flags.end(), name) != flags.end()) {
      options_[name] = "";
    } else {
      if (i + 1 >= argc) throw UsageError("option --" + name + " needs a value");
      options_[name] = argv[++i];
    }
  }
}

std::optional<std::string> Arguments::value(const std::string& name) const {
  const auto it = options_.find(name);
  if (it == options_.end()) return std::nullopt;
  return it->second;
}

std::string Arguments::value(const std::string& name, const std::string& fallback) const {
  return value(name).value_or(fallback);
}

double Arguments::number(const std::string& name, double fallback) const {
  const auto text = value(name);
  if (!text) return fallback;
  try {
    size_t used = 0;
    const double result = std::stod(*text, &used);
    if (used == text->size() && std::isfinite(result)) return result;
  } catch (const std::exception&) {
  }
  throw UsageError("option --" + name + " needs a finite number, not '" + *text + "'");
}

int Arguments::integer(const std::string& name, int fallback, int min, int max) const {
  if (!value(name)) return fallback;
  const double result = number(name, fallback);
  if (result != std::floor(result) || result < min || result > max)
    throw UsageError("option --" + name + " needs a whole number from " + std::to_string(min) +
                     " to " + std::to_string(max) + ", not '" + *value(name) + "'");
  return int(result);
}

void Arguments::requireKnown(const std::vector<std::string>& known) const {
  for (const auto& [name, value] : options_) {
    if (std::find(known.begin(), known.end(), name) == known.end())
      throw UsageError("unknown option --" + name + " (see weft-cli --help)");
  }
}

}  // namespace weft::cli
