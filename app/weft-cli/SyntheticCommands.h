#pragma once

#include "Arguments.h"

// weft-cli's commands of the synthetic benchmark: generate a clip with its truth, write a baseline
// that needs no training, score a result.
namespace weft::cli {

int runSynthCommand(const Arguments& args);
int runBaselineCommand(const Arguments& args);
int runEvalCommand(const Arguments& args);

}  // namespace weft::cli
