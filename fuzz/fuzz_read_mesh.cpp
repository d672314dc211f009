// libFuzzer target: the mesh file readers jndmesh exposes (jndmesh::read_mesh, all formats).
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  jndmesh_fuzz::read_mesh_bytes(data, size);
  return 0;
}
