#include "io/SequencePattern.h"

#include <regex>

namespace weft {

std::optional<SequencePattern> SequencePattern::parse(const std::string& pattern) {
  // Only the file name may hold the number field, not a folder above it.
  const size_t nameStart = pattern.find_last_of('/') + 1;
  const std::string name = pattern.substr(nameStart);
  std::smatch match;
  SequencePattern result;
  if (std::regex_search(name, match, std::regex("#+"))) {
    result.padding_ = static_cast<int>(match.length(0));
  } else if (std::regex_search(name, match, std::regex("%0?([0-9]*)d"))) {
    result.padding_ = match[1].length() ? std::stoi(match[1]) : 1;
  } else {
    return std::nullopt;
  }
  result.prefix_ = pattern.substr(0, nameStart) + match.prefix().str();
  result.suffix_ = match.suffix().str();
  return result;
}

std::filesystem::path SequencePattern::path(int frameNumber) const {
  std::string number = std::to_string(frameNumber < 0 ? -frameNumber : frameNumber);
  if (static_cast<int>(number.size()) < padding_)
    number.insert(0, static_cast<size_t>(padding_) - number.size(), '0');
  return prefix_ + (frameNumber < 0 ? "-" : "") + number + suffix_;
}

std::optional<int> SequencePattern::numberOf(const std::filesystem::path& file) const {
  const std::string name = file.string();
  if (name.size() <= prefix_.size() + suffix_.size() ||
      name.compare(0, prefix_.size(), prefix_) != 0 ||
      name.compare(name.size() - suffix_.size(), suffix_.size(), suffix_) != 0)
    return std::nullopt;
  const std::string digits =
      name.substr(prefix_.size(), name.size() - prefix_.size() - suffix_.size());
  if (digits.empty() || digits.size() > 9 ||
      digits.find_first_not_of("0123456789") != std::string::npos)
    return std::nullopt;
  return std::stoi(digits);
}

}  // namespace weft
