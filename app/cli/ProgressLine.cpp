#include "ProgressLine.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>

namespace weft::cli {

namespace {
std::atomic<bool> gInterrupted{false};
void onInterrupt(int) {
  gInterrupted = true;
}
}  // namespace

ProgressLine::ProgressLine() : terminal_(::isatty(STDERR_FILENO) != 0) {
  gInterrupted = false;
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
}

ProgressLine::~ProgressLine() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (terminal_) std::fputc('\n', stderr);
}

bool ProgressLine::interrupted() {
  return gInterrupted;
}

ProgressSink ProgressLine::sink() {
  return [this](double fraction, const std::string& message) {
    const double now = clock_.elapsed();
    const bool finished = fraction >= 1.0;
    if (finished || now - lastPrint_ >= (terminal_ ? 0.2 : 10.0)) {
      lastPrint_ = now;
      std::fprintf(stderr,
                   terminal_ ? "\r\033[K%5.1f%%  %s  elapsed %s  eta %s"
                             : "%5.1f%%  %s  elapsed %s  eta %s\n",
                   100.0 * fraction, message.c_str(), EtaClock::format(now).c_str(),
                   EtaClock::format(finished ? 0.0 : clock_.remaining(fraction)).c_str());
      std::fflush(stderr);
    }
    return !gInterrupted;
  };
}

}  // namespace weft::cli
