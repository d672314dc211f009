// Memory limits (issue #8): a request that cannot fit raises OutOfMemory before it allocates, rather
// than being killed by the kernel's out-of-memory killer (Linux overcommits: a large allocation
// succeeds and the process dies later, when the pages are touched).
//
// What is available is the smallest of: the system's MemAvailable (/proc/meminfo); for the process's
// memory cgroup and each of its ancestors (from /proc/self/cgroup), the limit less the usage without
// the inactive page cache (v2 memory.max, memory.current, inactive_file; v1 memory.limit_in_bytes,
// memory.usage_in_bytes, total_inactive_file); RLIMIT_AS less the address space mapped, RLIMIT_DATA
// less the data segment (VmData); and
// $JNDMESH_MEMORY_LIMIT (bytes, or with a K, M, G or T suffix) less the resident set. Where none of
// them can be read (not Linux) nothing is checked.
//
// The per-element costs below are measured peaks (benchmarks/bench_memory.py, igea_134345
// subdivided to 1.07 M faces), rounded up; they bound the large buffers, not every small one.
#pragma once

#include <cstdint>
#include <string>

namespace jndmesh {

/// Bytes this process can still allocate, by the rules above (UINT64_MAX where nothing is known).
std::uint64_t available_memory();

/// Throws OutOfMemory ("<what> needs about X MiB, only Y MiB are available (...)") when `bytes`
/// exceed available_memory().
void require_memory(std::uint64_t bytes, const std::string& what);

/// Estimated peak bytes of the main operations (see the header comment).
namespace memory_cost {
/// Mesh construction: OpenMesh's half-edge mesh, normals, areas, the CSR neighbourhoods (measured 95 B/face).
inline std::uint64_t mesh(std::uint64_t vertices, std::uint64_t faces) { return 64 * vertices + 96 * faces; }
/// analyze(): FaceAnalysis and its temporaries (measured 144 B/face).
inline std::uint64_t analysis(std::uint64_t faces) { return 160 * faces; }
/// jnd(): the fixed light's analysis and its per-face threshold bounds, the per-vertex results and each
/// thread's scratch (face and vertex slots, the regularity's centroids and marks).
inline std::uint64_t jnd(std::uint64_t vertices, std::uint64_t faces, std::uint64_t threads) {
  return analysis(faces) + 8 * faces + 48 * vertices + threads * (40 * faces + 16 * vertices);
}
/// A light set of `lights` directions: the sampler's angles once, and per thread each light's state and
/// that of every face of the largest two-ring under it (the fast search's units and anchors, ~250 B).
inline std::uint64_t light_set(std::uint64_t lights, std::uint64_t ring_faces, std::uint64_t threads) {
  return 40 * lights + threads * lights * (120 + 260 * ring_faces);
}
/// render(): shading, face, barycentrics and depth per pixel (measured 28 B/pixel with the Python copies).
inline std::uint64_t render(std::uint64_t pixels) { return 32 * pixels; }
/// One adaptive_subdivide round producing `faces` faces (measured 250 B per output face).
inline std::uint64_t subdivision(std::uint64_t faces) { return 260 * faces; }
}  // namespace memory_cost

}  // namespace jndmesh
