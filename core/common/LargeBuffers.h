#pragma once

namespace weft {

//! Makes the C allocator keep and reuse the large buffers that frames need (a 1080p float UV map is
//! 33 MB). By default glibc maps every buffer above 32 MB freshly and unmaps it when freed, so each
//! frame paid for page faults and zero-filling again: the 1080p render ran 1.45 s per frame
//! instead of 0.82 (docs/benchmarks.md). All threads share one heap, so that a buffer one
//! thread frees serves the next frame's read on another (reading a 1080p frame's files side by
//! side took 143 ms with a heap per thread, 115 with one). Call once at the start of a program.
void reuseLargeBuffers();

//! Hands the pages of freed buffers back to the system, after a job has let go of much memory
//! at once (a fit's preparation, once its solver holds its own copy): reuseLargeBuffers keeps
//! them otherwise.
void returnFreedMemory();

}  // namespace weft
