// Replays the kept fuzzer inputs (fuzz/regressions/<target>/*) through the fuzzers' functions in an
// ordinary build: every crash found once stays a test. Usage: jndmesh_fuzz_replay DIR
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "fuzz_targets.hpp"

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  int n = 0;
  for (const auto& target : {"read_mesh", "mesh", "numbers"}) {
    const auto dir = std::filesystem::path(argv[1]) / target;
    if (!std::filesystem::is_directory(dir)) continue;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      std::ifstream f(entry.path(), std::ios::binary);
      const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
      const std::string t = target;
      if (t == "read_mesh")
        jndmesh_fuzz::read_mesh_bytes(bytes.data(), bytes.size());
      else if (t == "numbers")
        jndmesh_fuzz::numbers_from_bytes(bytes.data(), bytes.size());
      else
        jndmesh_fuzz::mesh_from_bytes(bytes.data(), bytes.size());
      ++n;
    }
  }
  std::printf("replayed %d inputs\n", n);
  return n > 0 ? 0 : 1;
}
