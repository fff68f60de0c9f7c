#include "common/Parallel.h"

#include <algorithm>
#include <cstdint>
#include <exception>
#include <opencv2/core/utility.hpp>
#include <vector>

namespace weft {

void parallelFor(int count, const std::function<void(int)>& work,
                 const std::function<void(int done)>& between) {
  // Two items per thread between reports: enough to keep the threads busy, few enough that
  // progress moves and a Cancel is heard within a couple of items' time.
  const int chunk = std::max(1, 2 * cv::getNumThreads());
  for (int first = 0; first < count; first += chunk) {
    const int last = std::min(count, first + chunk);
    std::vector<std::exception_ptr> errors(last - first);
    cv::parallel_for_(cv::Range(first, last), [&](const cv::Range& range) {
      for (int i = range.start; i < range.end; ++i) try {
          work(i);
        } catch (...) {
          errors[i - first] = std::current_exception();
        }
    });
    for (const std::exception_ptr& e : errors)
      if (e) std::rethrow_exception(e);
    if (between) between(last);
  }
}

void parallelRows(int rows, const std::function<void(int first, int last)>& work) {
  const int bands = std::min(rows, 8 * cv::getNumThreads());
  if (bands <= 1) {
    if (rows > 0) work(0, rows);
    return;
  }
  // All bands in one call, for the threads to share out as they finish (the garment's rows
  // differ in their work); no reports between them.
  std::vector<std::exception_ptr> errors(bands);
  cv::parallel_for_(
      cv::Range(0, bands),
      [&](const cv::Range& range) {
        for (int b = range.start; b < range.end; ++b) try {
            const int first = int(int64_t(rows) * b / bands),
                      last = int(int64_t(rows) * (b + 1) / bands);
            if (last > first) work(first, last);
          } catch (...) {
            errors[b] = std::current_exception();
          }
      },
      bands);
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

std::vector<size_t> countsBeforeRows(int rows, const std::function<size_t(int y)>& count) {
  std::vector<size_t> before(size_t(std::max(rows, 0)) + 1, 0);
  parallelRows(rows, [&](int first, int last) {
    for (int y = first; y < last; ++y) before[size_t(y) + 1] = count(y);
  });
  for (int y = 0; y < rows; ++y) before[size_t(y) + 1] += before[size_t(y)];
  return before;
}

}  // namespace weft
