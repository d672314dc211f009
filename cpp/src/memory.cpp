#include "jndmesh/memory.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <sstream>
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

// limit - used, floored at 0; unknown when either is (an unreadable usage must not read as "full").
std::uint64_t less(std::uint64_t limit, std::uint64_t used) {
  if (limit == kUnknown || used == kUnknown) return kUnknown;
  return limit > used ? limit - used : 0;
}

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

// Pages mapped (VmSize), resident (RSS) and of data and stack (VmData, what RLIMIT_DATA counts), in bytes.
struct SelfUsage {
  std::uint64_t mapped = 0, resident = 0, data = 0;
};
SelfUsage self_usage() {
  std::ifstream in("/proc/self/statm");
  std::uint64_t size = 0, rss = 0, shared = 0, text = 0, lib = 0, data = 0;
  in >> size >> rss >> shared >> text >> lib >> data;
  const auto page = static_cast<std::uint64_t>(sysconf(_SC_PAGESIZE));
  return {size * page, rss * page, data * page};
}

// A key's value in a cgroup memory.stat file (unknown when absent).
std::uint64_t stat_value(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  std::string k;
  std::uint64_t v = 0;
  while (in >> k >> v)
    if (k == key) return v;
  return kUnknown;
}

// The room the memory cgroups of this process leave: for its own cgroup and each ancestor (found
// through /proc/self/cgroup, so limits set on a job's or service's cgroup count without a cgroup
// namespace), the limit less the usage, where the usage leaves out the inactive page cache the kernel
// reclaims before it kills (a batch reading many files would otherwise look full).
std::uint64_t cgroup_room() {
  std::ifstream in("/proc/self/cgroup");
  std::string line, v2, v1;
  while (std::getline(in, line)) {
    const auto a = line.find(':'), b = line.find(':', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string controllers = line.substr(a + 1, b - a - 1), path = line.substr(b + 1);
    if (line.compare(0, a, "0") == 0 && controllers.empty()) v2 = path;
    std::stringstream list(controllers);
    for (std::string c; std::getline(list, c, ',');)
      if (c == "memory") v1 = path;
  }
  std::uint64_t room = kUnknown;
  auto walk = [&](std::string root, std::string rel, const char* limit_file, const char* usage_file,
                  const char* inactive_key) {
    for (;;) {
      const std::string dir = root + (rel == "/" ? "" : rel);
      std::uint64_t limit = read_bytes((dir + "/" + limit_file).c_str());
      if (limit >= (std::uint64_t{1} << 60)) limit = kUnknown;  // v1 says "no limit" with a huge number
      std::uint64_t used = read_bytes((dir + "/" + usage_file).c_str());
      const std::uint64_t inactive = stat_value(dir + "/memory.stat", inactive_key);
      if (used != kUnknown && inactive != kUnknown) used -= std::min(used, inactive);
      room = std::min(room, less(limit, used));
      if (rel.empty() || rel == "/") break;
      const auto cut = rel.find_last_of('/');
      rel = cut == 0 || cut == std::string::npos ? "/" : rel.substr(0, cut);
    }
  };
  if (!v2.empty()) walk("/sys/fs/cgroup", v2, "memory.max", "memory.current", "inactive_file");
  if (!v1.empty())
    walk("/sys/fs/cgroup/memory", v1, "memory.limit_in_bytes", "memory.usage_in_bytes", "total_inactive_file");
  return room;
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
  for (const auto& [name, factor] : {std::pair<const char*, double>{"", 1},
                                     {"B", 1},
                                     {"K", 0x1p10},
                                     {"KB", 0x1p10},
                                     {"KIB", 0x1p10},
                                     {"M", 0x1p20},
                                     {"MB", 0x1p20},
                                     {"MIB", 0x1p20},
                                     {"G", 0x1p30},
                                     {"GB", 0x1p30},
                                     {"GIB", 0x1p30},
                                     {"T", 0x1p40},
                                     {"TB", 0x1p40},
                                     {"TIB", 0x1p40}})
    if (suffix == name) scale = factor;
  if (end == s || !(value >= 0) || scale == 0)
    throw InvalidInput(std::string("JNDMESH_MEMORY_LIMIT: cannot read '") + s +
                       "' (bytes, or a number with K, M, G or T)");
  return static_cast<std::uint64_t>(std::min(value * scale, 1.8e19));
}

std::string mib(std::uint64_t bytes) { return std::to_string((bytes + (1u << 19)) >> 20) + " MiB"; }

}  // namespace

std::uint64_t available_memory() {
  std::uint64_t room = env_limit();
#if defined(__linux__)
  const SelfUsage self = self_usage();
  if (room != kUnknown) room = less(room, self.resident);
  room = std::min(
      {room, mem_available(), cgroup_room(), rlimit_room(RLIMIT_AS, self.mapped), rlimit_room(RLIMIT_DATA, self.data)});
#endif
  return room;
}

void require_memory(std::uint64_t bytes, const std::string& what) {
  const std::uint64_t room = available_memory();
  if (bytes <= room) return;
  throw OutOfMemory(
      what + " needs about " + mib(bytes) + ", only " + mib(room) +
      " are available (system, cgroup, ulimit or JNDMESH_MEMORY_LIMIT); use a smaller request or free memory");
}

}  // namespace jndmesh
