#pragma once

#include "Arguments.h"

// weft-cli's farm command: a project's fit and render submitted to a render farm's engine.
namespace weft::cli {

int runFarmCommand(const Arguments& args);

}  // namespace weft::cli
