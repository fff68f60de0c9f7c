#pragma once

#include "common/Progress.h"

namespace weft::cli {

//! The CLI's view of a job: one self-overwriting progress line with the ETA on a terminal (plain
//! lines, a few per minute, when stderr is a log file), and Ctrl-C as a request to stop.
class ProgressLine {
 public:
  ProgressLine();
  ~ProgressLine();
  //! The sink to hand to a core job.
  ProgressSink sink();
  //! True once Ctrl-C was pressed.
  static bool interrupted();

 private:
  EtaClock clock_;
  bool terminal_;
  double lastPrint_ = -1.0;
};

}  // namespace weft::cli
