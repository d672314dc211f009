#include "jndmesh/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <string>

#include "jndmesh/errors.hpp"

#ifdef JNDMESH_WITH_OPENMP
#include <omp.h>
#endif

namespace jndmesh {

namespace {
// The one process-wide setting of the library: 0 means "OpenMP's default".
std::atomic<int> requested_threads{0};
}  // namespace

int num_threads() {
#ifdef JNDMESH_WITH_OPENMP
  const int n = requested_threads.load(std::memory_order_relaxed);
  return n > 0 ? n : omp_get_max_threads();
#else
  return 1;
#endif
}

void set_num_threads(int n) {
  if (n < 0) throw InvalidInput("set_num_threads: the thread count must be >= 0, got " + std::to_string(n));
#ifdef JNDMESH_WITH_OPENMP
  // Far more threads than cores only costs memory; a huge count makes the OpenMP runtime abort.
  const int cap = 64 * std::max(1, omp_get_num_procs());
  if (n > cap)
    throw InvalidInput("set_num_threads: " + std::to_string(n) + " threads is more than " + std::to_string(cap) +
                       " (64 per core)");
#endif
  requested_threads.store(n, std::memory_order_relaxed);
}

bool has_openmp() {
#ifdef JNDMESH_WITH_OPENMP
  return true;
#else
  return false;
#endif
}

}  // namespace jndmesh
