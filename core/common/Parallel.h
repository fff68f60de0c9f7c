#pragma once

#include <cstddef>
#include <functional>
#include <vector>

namespace weft {

//! Calls work(i) for every i in [0, count) on OpenCV's worker threads (one per core), a few
//! items at a time, and calls between(done) on the calling thread after each few (where progress
//! is reported and a Cancel is heard; it may throw). An exception from work is rethrown here once
//! its few have run: the one of the lowest i. Work on different i must not share what it writes.
void parallelFor(int count, const std::function<void(int)>& work,
                 const std::function<void(int done)>& between = {});

//! Calls work(first, last) for bands of the rows [0, rows) that together cover each row once, on
//! OpenCV's worker threads: for per-pixel work on an image, whose rows are independent. The bands
//! are a few per thread, so that a garment in a few rows still spreads over them. Exceptions as
//! parallelFor's.
void parallelRows(int rows, const std::function<void(int first, int last)>& work);

//! How many items lie in the rows before each row y of [0, rows), counting row y's items by
//! count(y) on every core: rows + 1 values, the last the total. A gather by rows in parallel
//! writes row y's items from there on, in the order a serial scan would.
std::vector<size_t> countsBeforeRows(int rows, const std::function<size_t(int y)>& count);

}  // namespace weft
