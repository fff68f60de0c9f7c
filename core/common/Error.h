#pragma once

#include <stdexcept>
#include <string>

namespace weft {

//! The one error type core throws: its message names the file (and frame) and what is wrong,
//! so the CLI can print it and the GUI can show it as it is.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace weft
