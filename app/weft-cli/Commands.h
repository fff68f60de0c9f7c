#pragma once

#include <vector>

#include "CommandTable.h"

namespace weft {

//! weft-cli's commands, each with its options, help and run function.
const std::vector<cli::Command>& commands();

}  // namespace weft
