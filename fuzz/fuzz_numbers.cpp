// libFuzzer target, differential: number spellings in every text format load as written or raise.
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  jndmesh_fuzz::numbers_from_bytes(data, size);
  return 0;
}
