#include "fuzz_targets.hpp"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <jndmesh/jndmesh.hpp>

namespace jndmesh_fuzz {

void read_mesh_bytes(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return;
  // OM is not fuzzed in-process: OpenMesh's OM reader is not memory-safe on malformed files, so jndmesh
  // runs it in a child process (io.cpp), whose sanitizer reports a fuzzer would count as its own.
  // The replay (ordinary build) still feeds OM inputs through the child: first byte 4.
  static const char* kExt[] = {".ply", ".obj", ".off", ".stl", ".om"};
#ifdef JNDMESH_FUZZING
  if (data[0] % 5 == 4) return;
#endif
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("jndmesh_fuzz_" + std::to_string(::getpid()) + kExt[data[0] % 5])).string();
  {
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  try {
    const jndmesh::Mesh m = jndmesh::read_mesh(path);
    (void)m.statistics();
  } catch (const jndmesh::Error&) {
  }
  std::remove(path.c_str());
}

void mesh_from_bytes(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return;
  const int nv = data[0] % 32, nf = data[1] % 48;
  const std::size_t need = 2 + 12 * static_cast<std::size_t>(nv) + 12 * static_cast<std::size_t>(nf);
  if (size < need) return;
  Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor> V(nv, 3);
  Eigen::Matrix<std::int32_t, Eigen::Dynamic, 3, Eigen::RowMajor> F(nf, 3);
  if (nv > 0) std::memcpy(V.data(), data + 2, 12 * static_cast<std::size_t>(nv));  // (empty matrices hold no pointer)
  if (nf > 0) std::memcpy(F.data(), data + 2 + 12 * static_cast<std::size_t>(nv), 12 * static_cast<std::size_t>(nf));
  try {
    const jndmesh::Mesh m(V, F);
    const jndmesh::Scene scene;
    (void)jndmesh::analyze(m, scene);
    jndmesh::JndOptions o;
    (void)jndmesh::jnd(m, scene, nullptr, o);
    (void)jndmesh::roughness(m);
  } catch (const jndmesh::Error&) {
  }
}

}  // namespace jndmesh_fuzz
