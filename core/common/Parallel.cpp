#include "common/Parallel.h"

#include <algorithm>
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

}  // namespace weft
