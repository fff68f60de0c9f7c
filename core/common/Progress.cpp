#include "common/Progress.h"

#include <chrono>
#include <cmath>
#include <cstdio>

namespace weft {

namespace {
double nowSeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}
}  // namespace

void reportProgress(const ProgressSink& sink, double fraction, const std::string& message) {
  if (sink && !sink(fraction, message)) throw Cancelled{};
}

ProgressSink progressPart(const ProgressSink& sink, double from, double to) {
  return [sink, from, to](double f, const std::string& message) {
    return !sink || sink(from + (to - from) * f, message);
  };
}

EtaClock::EtaClock() : start_(nowSeconds()) {}

double EtaClock::elapsed() const {
  return nowSeconds() - start_;
}

double EtaClock::remaining(double fraction) {
  return remainingAt(fraction, elapsed());
}

double EtaClock::remainingAt(double fraction, double seconds) {
  const double step = fraction - lastFraction_, before = lastFraction_ - fromFraction_;
  const bool skipped =
      step > 0.1 && before > 0.01 &&
      step * (lastSeconds_ - fromSeconds_) > 20 * before * (seconds - lastSeconds_);
  if (skipped) fromSeconds_ = seconds, fromFraction_ = fraction;
  lastSeconds_ = seconds, lastFraction_ = fraction;
  const double done = fraction - fromFraction_;
  if (done <= 0.01) return -1.0;
  return (seconds - fromSeconds_) * (1.0 - fraction) / done;
}

std::string EtaClock::format(double seconds) {
  if (seconds < 0 || !std::isfinite(seconds)) return "--";
  const long s = std::lround(seconds);
  char text[32];
  if (s >= 3600)
    std::snprintf(text, sizeof text, "%ldh %02ldm", s / 3600, (s / 60) % 60);
  else if (s >= 60)
    std::snprintf(text, sizeof text, "%ldm %02lds", s / 60, s % 60);
  else
    std::snprintf(text, sizeof text, "%lds", s);
  return text;
}

}  // namespace weft
