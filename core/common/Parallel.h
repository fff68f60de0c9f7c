#pragma once

#include <functional>

namespace weft {

//! Calls work(i) for every i in [0, count) on OpenCV's worker threads (one per core), a few
//! items at a time, and calls between(done) on the calling thread after each few (where progress
//! is reported and a Cancel is heard; it may throw). An exception from work is rethrown here once
//! its few have run: the one of the lowest i. Work on different i must not share what it writes.
void parallelFor(int count, const std::function<void(int)>& work,
                 const std::function<void(int done)>& between = {});

}  // namespace weft
