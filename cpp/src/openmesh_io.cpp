#include "openmesh_io.hpp"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <fstream>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "io_checks.hpp"
#include "jndmesh/errors.hpp"

namespace jndmesh::io {

std::mutex& openmesh_io_mutex() {
  static std::mutex m;
  return m;
}

namespace {

void limit_address_space_now(std::uint64_t budget) {
  std::ifstream statm("/proc/self/statm");
  std::uint64_t pages = 0;
  if (!(statm >> pages)) return;
  const std::uint64_t now = pages * static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE));
  struct rlimit lim {};
  if (::getrlimit(RLIMIT_AS, &lim) != 0) return;
  const rlim_t want = static_cast<rlim_t>(now + budget);
  if (lim.rlim_cur == RLIM_INFINITY || lim.rlim_cur > want) {
    lim.rlim_cur = want;
    ::setrlimit(RLIMIT_AS, &lim);
  }
}

// Caps this process's address space at what it maps now plus `budget` bytes (the OM reader's child:
// other counts in a corrupt file than the header's can still make it allocate). Not under
// AddressSanitizer, whose shadow memory is mapped on demand.
void limit_address_space(std::uint64_t budget) {
#if defined(__SANITIZE_ADDRESS__)
  (void)budget;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  (void)budget;
#else
  limit_address_space_now(budget);
#endif
#else
  limit_address_space_now(budget);
#endif
}

}  // namespace

void read_om(const std::string& path, SoupImporter& soup, CapturedDiagnostics& diag) {
  std::uint64_t om_budget = 1ull << 30;
  // Header: "OM", mesh type, version, then the vertex, face and edge counts (uint32, little-endian).
  {
    std::ifstream in(path, std::ios::binary);
    unsigned char h[16] = {};
    in.read(reinterpret_cast<char*>(h), sizeof h);
    if (in.gcount() < 16 || h[0] != 'O' || h[1] != 'M') throw IOError(quoted(path) + ": not a valid OM file");
    std::uint32_t nv = 0, nf = 0, ne = 0;
    std::memcpy(&nv, h + 4, 4);
    std::memcpy(&nf, h + 8, 4);
    std::memcpy(&ne, h + 12, 4);
    // OpenMesh's OM reader reserves what the header declares: a patched edge count made the child
    // allocate gigabytes. A file holds at least 12 bytes per position and 4 per face and per edge (a
    // handle each); a header declaring more is corrupt.
    in.seekg(0, std::ios::end);
    const auto bytes = static_cast<std::uint64_t>(std::max<std::streamoff>(0, in.tellg()));
    if (12ull * nv > bytes || 4ull * nf > bytes || 4ull * ne > bytes)
      throw IOError(quoted(path) + ": truncated or corrupt: the OM header declares " + std::to_string(nv) +
                    " vertices, " + std::to_string(nf) + " faces and " + std::to_string(ne) + " edges, more than its " +
                    std::to_string(bytes) + " bytes can hold");
    soup.reserve(nv, 0, nf);
    om_budget = std::max<std::uint64_t>(1ull << 30, 256 * bytes);
  }
  // OpenMesh's OM reader stops the process (an assert in read_binary_vertex_chunk, found by fuzzing)
  // on some malformed files: it runs in a child process, whose death becomes an IOError here. The
  // child sends back the diagnostics, then the points and the polygons, through a pipe.
  int fds[2];
  if (::pipe(fds) != 0) throw IOError(quoted(path) + ": cannot create a pipe to read the OM file");
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]), ::close(fds[1]);
    throw IOError(quoted(path) + ": cannot start the OM reader process");
  }
  if (pid == 0) {  // child: no exceptions, no return; only _exit
    ::close(fds[0]);
    // The default actions, whatever handlers the parent installed (Python's faulthandler, a fuzzer's):
    // a crash here must only end this child.
    for (const int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGALRM}) std::signal(sig, SIG_DFL);
    ::alarm(600);                    // a reader caught in a loop ends too
    limit_address_space(om_budget);  // and one that allocates without bound fails, as bad_alloc
    auto put = [&](const void* data, std::size_t n) {
      const char* c = static_cast<const char*>(data);
      while (n > 0) {
        const ssize_t k = ::write(fds[1], c, n);
        if (k <= 0) ::_exit(3);
        c += k, n -= static_cast<std::size_t>(k);
      }
    };
    std::uint8_t ok = 0;
    PolyMesh pm;
    OpenMesh::IO::Options opt;
    try {
      ok = OpenMesh::IO::read_mesh(pm, path, opt) ? 1 : 0;
    } catch (...) {
      ok = 0;
    }
    const std::string text = diag.suffix();
    const std::uint64_t tn = text.size();
    put(&ok, 1), put(&tn, 8), put(text.data(), text.size());
    if (ok) {
      const std::uint64_t nv = pm.n_vertices(), nf = pm.n_faces();
      put(&nv, 8);
      for (const auto vh : pm.vertices()) put(pm.point(vh).data(), 3 * sizeof(double));
      put(&nf, 8);
      for (const auto fh : pm.faces()) {
        std::vector<std::int32_t> idx;
        for (const auto vh : pm.fv_range(fh)) {
          // A corrupt half-edge cycle never closes: a face cannot have more corners than vertices exist.
          if (idx.size() >= pm.n_vertices()) ::_exit(4);
          idx.push_back(vh.idx());
        }
        const std::uint32_t n = static_cast<std::uint32_t>(idx.size());
        put(&n, 4), put(idx.data(), 4 * idx.size());
      }
    }
    ::close(fds[1]);
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string bytes;
  char buf[1 << 16];
  for (ssize_t k; (k = ::read(fds[0], buf, sizeof buf)) != 0;) {
    if (k < 0) {
      if (errno == EINTR) continue;
      break;
    }
    bytes.append(buf, static_cast<std::size_t>(k));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw IOError(quoted(path) + ": malformed OM file (OpenMesh's OM reader failed on it)");
  std::size_t at = 0;
  auto get = [&](void* out, std::size_t n) {
    if (at + n > bytes.size()) throw IOError(quoted(path) + ": malformed OM file (incomplete data)");
    std::memcpy(out, bytes.data() + at, n);
    at += n;
  };
  std::uint8_t ok = 0;
  std::uint64_t tn = 0;
  get(&ok, 1), get(&tn, 8);
  if (tn > bytes.size()) throw IOError(quoted(path) + ": malformed OM file (incomplete data)");
  const std::string text = bytes.substr(at, static_cast<std::size_t>(tn));
  at += static_cast<std::size_t>(tn);
  if (!ok) throw IOError(quoted(path) + ": not a readable OM file" + text);
  std::uint64_t nv = 0, nf = 0;
  get(&nv, 8);
  if (nv > bytes.size() / 24) throw IOError(quoted(path) + ": malformed OM file (incomplete data)");
  for (std::uint64_t i = 0; i < nv; ++i) {
    OpenMesh::Vec3d p;
    get(p.data(), 3 * sizeof(double));
    soup.add_vertex(p);
  }
  get(&nf, 8);
  for (std::uint64_t f = 0; f < nf; ++f) {
    std::uint32_t n = 0;
    get(&n, 4);
    if (n > bytes.size() / 4) throw IOError(quoted(path) + ": malformed OM file (incomplete data)");
    std::vector<std::int32_t> idx(n);
    get(idx.data(), 4 * static_cast<std::size_t>(n));
    SoupImporter::VHandles h;
    for (const std::int32_t i : idx) h.push_back(OpenMesh::VertexHandle(i));
    soup.add_face(h);
  }
}

}  // namespace jndmesh::io
