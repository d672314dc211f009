// Memory limits (memory.hpp): a request that cannot fit raises OutOfMemory before allocating.
#include <cstdlib>
#include <fstream>
#include <string>

#include "helpers.hpp"

using namespace jndmesh;

namespace {
// Sets $JNDMESH_MEMORY_LIMIT for one scope.
struct LimitScope {
  explicit LimitScope(const char* value) { setenv("JNDMESH_MEMORY_LIMIT", value, 1); }
  ~LimitScope() { unsetenv("JNDMESH_MEMORY_LIMIT"); }
};

std::uint64_t mem_available_kb() {
  std::ifstream in("/proc/meminfo");
  std::string key, unit;
  std::uint64_t kb = 0;
  while (in >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb;
  return 0;
}
}  // namespace

TEST_CASE("available memory is positive and at most the system's", "[memory]") {
  const std::uint64_t room = available_memory();
  CHECK(room > (std::uint64_t{16} << 20));
  if (const std::uint64_t kb = mem_available_kb())
    CHECK(room <= kb * 1024 + (std::uint64_t{64} << 20));  // it may grow meanwhile
  {
    LimitScope limit("1T");
    CHECK(available_memory() <= room + (std::uint64_t{64} << 20));  // a generous limit changes nothing
  }
  {
    LimitScope limit("1M");  // below the resident set already: nothing is available
    CHECK(available_memory() == 0);
  }
}

TEST_CASE("requests over the limit raise OutOfMemory naming the request, before allocating", "[memory]") {
  const Mesh m = testing::plane_grid(40);
  {
    LimitScope limit("1K");
    try {
      (void)testing::plane_grid(40);
      FAIL("mesh built over the limit");
    } catch (const OutOfMemory& e) {
      const std::string msg = e.what();
      CHECK(msg.find("a mesh of 1681 vertices and 3200 faces") != std::string::npos);
      CHECK(msg.find("MiB") != std::string::npos);
    }
    CHECK_THROWS_AS(analyze(m, Scene{}), OutOfMemory);
    CHECK_THROWS_AS(jnd(m, Scene{}), OutOfMemory);
    RenderOptions ro;
    ro.width = ro.height = 64;
    CHECK_THROWS_AS(render(m, Scene{}, ro), OutOfMemory);
    CHECK_THROWS_AS(simplify(m, Eigen::VectorXd::Ones(static_cast<Eigen::Index>(m.n_vertices()))), OutOfMemory);
  }
  // Within the limit the same calls work (the limit counts against the resident set).
  const std::uint64_t room = available_memory();
  const std::string generous = std::to_string(room / 2 + (std::uint64_t{1} << 30));
  LimitScope limit(generous.c_str());
  CHECK(analyze(m, Scene{}).contrast.allFinite());
  CHECK(jnd(m, Scene{}).threshold.allFinite());
}

TEST_CASE("a subdivision round that cannot fit raises OutOfMemory, not the OOM killer", "[memory]") {
  const Mesh m = read_mesh(testing::sample_mesh());
  SubdivisionOptions o;
  o.max_rounds = 30;
  o.min_pixels = 0.0;  // refine forever: only the memory check stops it
  const std::string limit_value = std::to_string(300u << 20);
  LimitScope limit(limit_value.c_str());
  try {
    (void)adaptive_subdivide(m, Scene{}, o);
    FAIL("30 unbounded rounds fitted in 300 MiB");
  } catch (const OutOfMemory& e) {
    CHECK(std::string(e.what()).find("adaptive_subdivide round") != std::string::npos);
    CHECK(std::string(e.what()).find("set max_faces") != std::string::npos);
  }
}

TEST_CASE("JNDMESH_MEMORY_LIMIT must be readable", "[memory]") {
  for (const char* ok : {"100", "512M", "2G", "1.5GiB", "64kb"}) {
    LimitScope limit(ok);
    CHECK_NOTHROW(available_memory());
  }
  for (const char* bad : {"lots", "-1G", "12Q", "5 MB extra"}) {
    LimitScope limit(bad);
    INFO(bad);
    CHECK_THROWS_AS(available_memory(), InvalidInput);
  }
}
