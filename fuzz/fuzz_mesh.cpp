// libFuzzer target: mesh construction from arbitrary arrays, then analysis, JND and roughness.
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  jndmesh_fuzz::mesh_from_bytes(data, size);
  return 0;
}
