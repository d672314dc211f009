#include "jndmesh/memory.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <utility>
#include <string>

#include "jndmesh/errors.hpp"

#if defined(__linux__)
#include <sys/resource.h>
#include <unistd.h>
#endif

namespace jndmesh {

namespace {

constexpr std::uint64_t kUnknown = std::numeric_limits<std::uint64_t>::max();

// A number of bytes from a file's first token ("max" or unreadable: unknown).
std::uint64_t read_bytes(const char* path) {
  std::ifstream in(path);
  std::string token;
  if (!(in >> token) || token.empty() || !std::isdigit(static_cast<unsigned char>(token[0]))) return kUnknown;
  try {
    return std::stoull(token);
  } catch (...) {
    return kUnknown;
  }
}

std::uint64_t less(std::uint64_t limit, std::uint64_t used) { return limit == kUnknown ? kUnknown : (limit > used ? limit - used : 0); }

#if defined(__linux__)
std::uint64_t mem_available() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  std::uint64_t kb = 0;
  std::string unit;
  while (in >> key >> kb) {
    std::getline(in, unit);
    if (key == "MemAvailable:") return kb * 1024;
  }
  return kUnknown;
}

// Pages mapped (VmSize) and resident (RSS), in bytes.
void self_usage(std::uint64_t& mapped, std::uint64_t& resident) {
  std::ifstream in("/proc/self/statm");
  std::uint64_t size = 0, rss = 0;
  in >> size >> rss;
  const auto page = static_cast<std::uint64_t>(sysconf(_SC_PAGESIZE));
  mapped = size * page, resident = rss * page;
}

std::uint64_t rlimit_room(int resource, std::uint64_t mapped) {
  rlimit r{};
  if (getrlimit(resource, &r) != 0 || r.rlim_cur == RLIM_INFINITY) return kUnknown;
  return less(static_cast<std::uint64_t>(r.rlim_cur), mapped);
}
#endif

// $JNDMESH_MEMORY_LIMIT: "123", "512M", "2G", "1.5GiB", "64kb" (unset: unknown; unreadable: an error).
std::uint64_t env_limit() {
  const char* s = std::getenv("JNDMESH_MEMORY_LIMIT");
  if (!s || !*s) return kUnknown;
  char* end = nullptr;
  const double value = std::strtod(s, &end);
  std::string suffix(end);
  for (char& c : suffix) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  double scale = 0;
  for (const auto& [name, factor] : {std::pair<const char*, double>{"", 1}, {"B", 1}, {"K", 0x1p10}, {"KB", 0x1p10},
                                     {"KIB", 0x1p10}, {"M", 0x1p20}, {"MB", 0x1p20}, {"MIB", 0x1p20}, {"G", 0x1p30},
                                     {"GB", 0x1p30}, {"GIB", 0x1p30}, {"T", 0x1p40}, {"TB", 0x1p40}, {"TIB", 0x1p40}})
    if (suffix == name) scale = factor;
  if (end == s || !(value >= 0) || scale == 0)
    throw InvalidInput(std::string("JNDMESH_MEMORY_LIMIT: cannot read '") + s + "' (bytes, or a number with K, M, G or T)");
  return static_cast<std::uint64_t>(std::min(value * scale, 1.8e19));
}

std::string mib(std::uint64_t bytes) { return std::to_string((bytes + (1u << 19)) >> 20) + " MiB"; }

}  // namespace

std::uint64_t available_memory() {
  std::uint64_t room = env_limit();
#if defined(__linux__)
  std::uint64_t mapped = 0, resident = 0;
  self_usage(mapped, resident);
  if (room != kUnknown) room = less(room, resident);
  room = std::min(room, mem_available());
  std::uint64_t cg = less(read_bytes("/sys/fs/cgroup/memory.max"), read_bytes("/sys/fs/cgroup/memory.current"));
  if (cg == kUnknown) {
    const std::uint64_t v1 = read_bytes("/sys/fs/cgroup/memory/memory.limit_in_bytes");
    // cgroup v1 reports "no limit" as a huge number (close to 2^63).
    if (v1 < (std::uint64_t{1} << 60)) cg = less(v1, read_bytes("/sys/fs/cgroup/memory/memory.usage_in_bytes"));
  }
  room = std::min({room, cg, rlimit_room(RLIMIT_AS, mapped), rlimit_room(RLIMIT_DATA, mapped)});
#endif
  return room;
}

void require_memory(std::uint64_t bytes, const std::string& what) {
  const std::uint64_t room = available_memory();
  if (bytes <= room) return;
  throw OutOfMemory(what + " needs about " + mib(bytes) + ", only " + mib(room) +
                    " are available (system, cgroup, ulimit or JNDMESH_MEMORY_LIMIT); use a smaller request or free memory");
}

}  // namespace jndmesh
