#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/Error.h"

namespace weft::cli {

//! A mistake in how a command was called (a missing argument, an option's bad value), which the
//! programs answer with exit status 2 rather than 1 (an error in the input itself).
struct UsageError : Error {
  using Error::Error;
};

//! A command line split into positional words and --options (with a value unless listed as a flag).
class Arguments {
 public:
  //! Throws UsageError when an option that takes a value has none.
  Arguments(int argc, char** argv, const std::vector<std::string>& flags);

  const std::vector<std::string>& positional() const { return positional_; }
  bool flag(const std::string& name) const { return options_.count(name) > 0; }
  std::optional<std::string> value(const std::string& name) const;
  std::string value(const std::string& name, const std::string& fallback) const;
  //! Throws weft::Error naming the option when the value is not a finite number.
  double number(const std::string& name, double fallback) const;
  //! A whole number in [min, max]; throws weft::Error naming the option and the range otherwise
  //! (1.5, 1e10 and -3 where counts are asked for are mistakes, not values to round or wrap).
  int integer(const std::string& name, int fallback, int min, int max) const;
  //! Throws weft::Error for any option not in `known`, so typos do not pass silently.
  void requireKnown(const std::vector<std::string>& known) const;

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::string> options_;
};

}  // namespace weft::cli
