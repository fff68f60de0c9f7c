#pragma once

namespace weft {

//! Makes the math libraries (LibTorch's OpenMP, OpenBLAS) run on one thread each, which trains
//! about twice as fast on two cores as their defaults (measured in uvfit/Trainer.cpp). They read
//! OMP_NUM_THREADS when they load, before main, so when it is unset this sets it and re-executes
//! the program; call it first thing in main. A count the user set is left alone.
void restartWithSingleThreadedMath(char** argv);

}  // namespace weft
