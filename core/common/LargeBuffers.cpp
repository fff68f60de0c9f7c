#include "common/LargeBuffers.h"

#include <malloc.h>

namespace weft {

void reuseLargeBuffers() {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);  // buffers below this come from the heap and are reused
  mallopt(M_TRIM_THRESHOLD, 1 << 30);    // and freed memory is kept until this much is idle
}

void returnFreedMemory() {
  malloc_trim(0);
}

}  // namespace weft
