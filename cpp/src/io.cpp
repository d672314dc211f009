// Mesh files in and out (io.hpp): the public read_mesh / write_mesh. What a file must be before
// OpenMesh parses it is checked in io_checks.cpp and ply_checks.cpp; the OpenMesh glue (the soup
// importer, captured diagnostics, the OM reader's child process) is in openmesh_io.cpp.
#include "jndmesh/io.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <system_error>
#include <vector>

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/exporter/ExporterT.hh>
#include <unistd.h>

#include "io_checks.hpp"
#include "jndmesh/errors.hpp"
#include "openmesh_io.hpp"

namespace jndmesh {

namespace fs = std::filesystem;
using io::quoted;

namespace {

const std::vector<std::string> kExtensions = {".obj", ".off", ".ply", ".stl", ".om"};

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string supported_list() {
  std::string s;
  for (const auto& e : kExtensions) s += (s.empty() ? "" : ", ") + e;
  return s;
}

void check_extension(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (std::find(kExtensions.begin(), kExtensions.end(), ext) == kExtensions.end()) {
    throw IOError(quoted(path) + ": unsupported file format '" + ext + "' (supported: " + supported_list() + ")");
  }
}

// OBJ is written here rather than by OpenMesh 9, whose OBJ writer prints coordinates with 17 fixed
// decimals: 1.2345678e-12 kept 6 significant digits and 4e-19 became 0. "%.17g" keeps every double.
void write_obj(const Mesh& mesh, std::ostream& out) {
  const auto V = mesh.vertices();
  const auto& F = mesh.faces();
  out << "# " << mesh.n_vertices() << " vertices, " << mesh.n_faces() << " faces (jndmesh)\n";
  char line[128];
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", V(i, 0), V(i, 1), V(i, 2));
    out << line;
  }
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    out << "f " << F(f, 0) + 1 << ' ' << F(f, 1) + 1 << ' ' << F(f, 2) + 1 << '\n';
}

// Fan-triangulates the polygons into an (M, 3) index array (int64 so that nothing narrows before
// Mesh's range check).
Eigen::Matrix<std::int64_t, Eigen::Dynamic, 3, Eigen::RowMajor> triangulate(const std::string& path,
                                                                            const io::SoupImporter& soup,
                                                                            const ReadOptions& options) {
  std::size_t n_tri = 0;
  for (std::size_t i = 0; i < soup.polygons.size(); ++i) {
    const auto& p = soup.polygons[i];
    if (p.size() < 3)
      throw InvalidInput(quoted(path) + ": face " + std::to_string(i) + " has " + std::to_string(p.size()) +
                         " vertices (at least 3 are needed)");
    if (p.size() > 3 && !options.triangulate)
      throw InvalidInput(quoted(path) + ": face " + std::to_string(i) + " has " + std::to_string(p.size()) +
                         " vertices; only triangles are accepted (ReadOptions::triangulate is off)");
    n_tri += p.size() - 2;
  }
  Eigen::Matrix<std::int64_t, Eigen::Dynamic, 3, Eigen::RowMajor> F(static_cast<Eigen::Index>(n_tri), 3);
  Eigen::Index t = 0;
  for (const auto& p : soup.polygons)
    for (std::size_t k = 1; k + 1 < p.size(); ++k, ++t) F.row(t) << p[0], p[k], p[k + 1];
  return F;
}

// Rethrows a validation error from Mesh with the file's path in front, keeping its type.
[[noreturn]] void rethrow_with_path(const std::string& path) {
  try {
    throw;
  } catch (const IndexOutOfRange& e) {
    throw IndexOutOfRange(quoted(path) + ": " + e.what());
  } catch (const InvalidInput& e) {
    throw InvalidInput(quoted(path) + ": " + e.what());
  }
}
}  // namespace

std::vector<std::string> supported_extensions() { return kExtensions; }

Mesh read_mesh(const std::string& path, const ReadOptions& options) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw IOError(quoted(path) + ": no such file");
  if (fs::is_directory(st)) throw IOError(quoted(path) + ": is a directory, not a mesh file");
  // A device, FIFO or socket (or a link to one) has no size to check a header against, and opening or
  // reading it can block or never end (/dev/zero spun the STL reader): refused before it is opened.
  if (!fs::is_regular_file(st)) throw IOError(quoted(path) + ": not a regular file (a device, FIFO or socket)");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw IOError(quoted(path) + ": cannot open for reading (" + std::strerror(errno) + ")");
    if (probe.peek() == std::ifstream::traits_type::eof()) throw IOError(quoted(path) + ": the file is empty");
    // A UTF-8 byte-order mark: OpenMesh's text readers take it as part of the first token, and the OBJ
    // reader then skipped the first vertex line (every face index shifted, silently).
    char bom[3] = {};
    probe.read(bom, 3);
    if (probe.gcount() == 3 && bom[0] == '\xEF' && bom[1] == '\xBB' && bom[2] == '\xBF')
      throw IOError(quoted(path) +
                    ": starts with a UTF-8 byte-order mark, which the mesh readers do not skip: remove it");
  }
  check_extension(path);
  const std::string ext = lower_extension(path);
  const auto file_size = static_cast<std::uint64_t>(fs::file_size(path, ec));
  std::pair<std::size_t, std::size_t> obj_lines{0, 0};
  {
    std::ifstream in(path, std::ios::binary);
    if (ext == ".ply") io::check_ply(path, in, file_size);
    if (ext == ".off") io::check_off(path, in, file_size);
    if (ext == ".stl") io::check_stl(path, in, file_size);
    if (ext == ".obj") obj_lines = io::check_obj(path, in);
  }

  io::SoupImporter soup;
  {
    std::lock_guard<std::mutex> lock(io::openmesh_io_mutex());
    io::CapturedDiagnostics diag;
    try {
      if (ext == ".om") {
        io::read_om(path, soup, diag);
      } else {
        OpenMesh::IO::Options opt;
        if (!OpenMesh::IO::IOManager().read(path, soup, opt))
          throw IOError(quoted(path) + ": could not be parsed as " + ext.substr(1) + diag.suffix());
      }
    } catch (const Error&) {
      throw;
    } catch (const std::bad_alloc&) {
      throw IOError(quoted(path) + ": corrupt: reading it needs more memory than is available" + diag.suffix());
    } catch (const std::exception& e) {
      throw IOError(quoted(path) + ": could not be read: " + e.what() + diag.suffix());
    }
    if (soup.has_declared && (soup.n_vertices() < soup.declared_vertices || soup.n_faces() < soup.declared_faces)) {
      throw IOError(quoted(path) + ": truncated or corrupt: the header declares " +
                    std::to_string(soup.declared_vertices) + " vertices and " + std::to_string(soup.declared_faces) +
                    " faces, but " + std::to_string(soup.n_vertices()) + " and " + std::to_string(soup.n_faces()) +
                    " were read" + diag.suffix());
    }
  }
  if (ext == ".obj" && (soup.n_vertices() != obj_lines.first || soup.n_faces() != obj_lines.second)) {
    throw IOError(quoted(path) + ": the OBJ reader kept " + std::to_string(soup.n_vertices()) + " of " +
                  std::to_string(obj_lines.first) + " vertex lines and " + std::to_string(soup.n_faces()) + " of " +
                  std::to_string(obj_lines.second) + " face lines: some could not be parsed");
  }
  if (soup.n_vertices() == 0) throw InvalidInput(quoted(path) + ": the file holds no vertices (empty mesh)");
  if (soup.n_faces() == 0) throw InvalidInput(quoted(path) + ": the file holds no faces (empty mesh)");

  const auto F = triangulate(path, soup, options);
  const Eigen::Map<const RowMatrixX3d> V(soup.points.data(), static_cast<Eigen::Index>(soup.n_vertices()), 3);
  try {
    return Mesh(V, F);
  } catch (const Error&) {
    rethrow_with_path(path);
  }
}

void write_mesh(const Mesh& mesh, const std::string& path, const WriteOptions& options) {
  check_extension(path);
  const std::string ext = lower_extension(path);
  std::error_code ec;
  // Through a symbolic link to the file it names: the rename below replaced the link itself with a
  // regular file, leaving the file the user pointed at unchanged.
  const fs::path target =
      fs::is_symlink(fs::symlink_status(path, ec)) ? fs::weakly_canonical(path, ec) : fs::path(path);
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir, ec))
    throw IOError(quoted(path) + ": the folder " + quoted(dir.string()) + " does not exist");
  if (fs::is_directory(target, ec)) throw IOError(quoted(path) + ": is a directory");
  // The rename below would replace a device, FIFO or socket (or a link to one) with a regular file.
  const fs::file_status target_status = fs::status(target, ec);
  if (!ec && fs::exists(target_status) && !fs::is_regular_file(target_status))
    throw IOError(quoted(path) + ": not a regular file (a device, FIFO or socket): refusing to replace it");

  bool binary = false;
  switch (options.encoding) {
    case Encoding::Auto:
      binary = (ext == ".ply" || ext == ".stl" || ext == ".om");
      break;
    case Encoding::Binary:
      if (ext == ".obj") throw IOError(quoted(path) + ": OBJ has no binary encoding");
      binary = true;
      break;
    case Encoding::Ascii:
      if (ext == ".om") throw IOError(quoted(path) + ": OM has no ASCII encoding");
      binary = false;
      break;
  }
  OpenMesh::IO::Options opt = OpenMesh::IO::Options::Default;
  if (binary) opt += OpenMesh::IO::Options::Binary;

  // Same folder, so that the rename is atomic; a short name, so that it fits wherever `path` fits.
  static std::atomic<unsigned> counter{0};
  const fs::path tmp = dir / (".jndmesh-tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ext);
  bool ok = true;
  std::string why;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw IOError(quoted(path) + ": cannot create a file in " + quoted(dir.string()) + " (" + std::strerror(errno) +
                    ")");
    if (ext == ".obj") {
      write_obj(mesh, out);
    } else {
      std::lock_guard<std::mutex> lock(io::openmesh_io_mutex());
      io::CapturedDiagnostics diag;
      OpenMesh::IO::ExporterT<TriMesh> exporter(mesh.openmesh());
      ok = OpenMesh::IO::IOManager().write(out, ext.substr(1), exporter, opt, 17);
      if (!ok) why = " (OpenMesh's writer failed" + diag.suffix() + ")";
    }
    // OpenMesh's writers do not check the stream: a full disk shows only in its state.
    out.close();
    if (ok && out.fail()) {
      ok = false;
      why = " (" + std::string(std::strerror(errno)) + "; is the disk full?)";
    }
  }
  if (ok) {
    fs::rename(tmp, target, ec);
    if (!ec) return;
    why = " (" + ec.message() + ")";
  }
  fs::remove(tmp, ec);
  throw IOError(quoted(path) + ": could not be written" + why);
}

}  // namespace jndmesh
