#pragma once

#include <string>
#include <vector>

namespace weft {

//! What a program that ran said and how it ended.
struct ProgramRun {
  bool started = false;    //!< false when it could not be run at all (not installed)
  int status = -1;         //!< its exit status (-1 when it did not exit normally)
  std::string output;      //!< what it wrote to its standard output (and error, when asked)
  long peakMemoryKiB = 0;  //!< its largest resident set, sampled every 20 ms (0: it ran shorter)
};

//! Runs `argv` (argv[0] looked up on PATH) to its end and collects what it prints, with
//! `environment` ("NAME=value" entries) added to the caller's. posix_spawn, not fork: the caller
//! may have many threads (Qt, LibTorch).
ProgramRun runProgram(const std::vector<std::string>& argv, bool withErrors = false,
                      const std::vector<std::string>& environment = {});

}  // namespace weft
