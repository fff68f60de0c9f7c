#pragma once

#include <string>
#include <vector>

namespace weft {

//! Versions of the libraries core is built on, one "name version" line each (weft-cli version).
std::vector<std::string> libraryVersions();

}  // namespace weft
