// Thread control. jndmesh parallelizes with OpenMP when built with JNDMESH_USE_OPENMP; every
// parallel loop writes each output element from exactly one iteration and reduces in a fixed order,
// so results are bit-identical whatever the number of threads.
#pragma once

namespace jndmesh {

/// Number of threads jndmesh's parallel loops use: the value given to set_num_threads(), or else
/// OpenMP's default (OMP_NUM_THREADS or the core count). Always 1 when built without OpenMP.
int num_threads();

/// Sets the thread count for all of jndmesh's parallel loops, from any calling thread (unlike
/// omp_set_num_threads, which is per calling thread). n = 0 restores OpenMP's default.
/// Throws InvalidInput for n < 0. Without OpenMP the value is accepted and ignored.
void set_num_threads(int n);

/// True when the library was built with OpenMP.
bool has_openmp();

}  // namespace jndmesh
