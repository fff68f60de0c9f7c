#include "common/LargeBuffers.h"

#include <malloc.h>

namespace weft {

void reuseLargeBuffers() {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);  // buffers below this come from the heap and are reused
  mallopt(M_TRIM_THRESHOLD, 1 << 30);    // and freed memory is kept until this much is idle
  // One heap for all threads: a worker thread's own heap (at most 64 MB) gives a frame-sized
  // buffer back to the system when it is freed, so the next one faults its pages in again.
  mallopt(M_ARENA_MAX, 1);
}

void returnFreedMemory() {
  malloc_trim(0);
}

}  // namespace weft
