#pragma once

#include <functional>
#include <string>

namespace weft {

//! Where a long job reports: fraction done in [0, 1] and a short message. Returning false asks
//! the job to stop (reporting and cancelling are one call, as in Natron's progress hooks).
using ProgressSink = std::function<bool(double fraction, const std::string& message)>;

//! Thrown by a job whose sink asked it to stop; what it finished so far has been kept.
struct Cancelled {};

//! Calls the sink (if any) and throws Cancelled when it says stop.
void reportProgress(const ProgressSink& sink, double fraction, const std::string& message);

//! The sink of one part of a job that spans [from, to] of the whole: its fraction f reaches
//! `sink` as from + (to - from) f. Without a sink, one that never asks to stop.
ProgressSink progressPart(const ProgressSink& sink, double from, double to);

//! Estimates the remaining time of a job from the rate its fraction grows. A step of more than a
//! tenth at over 20 times the rate so far is work skipped, not done (a fit resumed from its
//! checkpoint): the rate is measured again from there.
class EtaClock {
 public:
  EtaClock();
  //! Seconds since construction.
  double elapsed() const;
  //! Estimated seconds left, or a negative value while too little is known.
  double remaining(double fraction);
  //! The same at `seconds` after construction.
  double remainingAt(double fraction, double seconds);
  //! "1m 05s" style text for a duration in seconds ("--" when negative).
  static std::string format(double seconds);

 private:
  double start_;
  double fromSeconds_ = 0, fromFraction_ = 0;  // where the measured rate starts
  double lastSeconds_ = 0, lastFraction_ = 0;
};

}  // namespace weft
