#include "common/SingleThreadedMath.h"

#include <unistd.h>

#include <cstdlib>

namespace weft {

void restartWithSingleThreadedMath(char** argv) {
  if (std::getenv("OMP_NUM_THREADS")) return;
  ::setenv("OMP_NUM_THREADS", "1", 1);
  ::execv("/proc/self/exe", argv);  // returns only on failure: then carry on as we are
}

}  // namespace weft
