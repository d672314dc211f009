#include "jndmesh/io.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cmath>
#include <limits>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <system_error>
#include <vector>

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/exporter/ExporterT.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <csignal>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "jndmesh/errors.hpp"

namespace jndmesh {

namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kExtensions = {".obj", ".off", ".ply", ".stl", ".om"};

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string quoted(const std::string& path) { return "'" + path + "'"; }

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

// OpenMesh's reader and writer modules are process-wide singletons with per-call state, and its
// diagnostic streams are global: every call into them goes through this lock.
std::mutex& openmesh_io_mutex() {
  static std::mutex m;
  return m;
}

// While alive, redirects OpenMesh's diagnostic streams (omerr, omlog, omout) from the console into a
// string, so that what a reader complains about ends up in the exception message instead of stderr.
class CapturedDiagnostics {
 public:
  CapturedDiagnostics() {
    err_cerr_ = omerr().disconnect(std::cerr);
    log_clog_ = omlog().disconnect(std::clog);
    out_cout_ = omout().disconnect(std::cout);
    omerr().connect(buffer_);
    omlog().connect(sink_);
    omout().connect(sink_);
  }
  ~CapturedDiagnostics() {
    omerr().flush();
    omerr().disconnect(buffer_);
    omlog().disconnect(sink_);
    omout().disconnect(sink_);
    if (err_cerr_) omerr().connect(std::cerr);
    if (log_clog_) omlog().connect(std::clog);
    if (out_cout_) omout().connect(std::cout);
  }
  CapturedDiagnostics(const CapturedDiagnostics&) = delete;
  CapturedDiagnostics& operator=(const CapturedDiagnostics&) = delete;

  /// " (OpenMesh: ...)" with the captured error text, or "" when there was none.
  std::string suffix() {
    omerr().flush();
    std::string text = buffer_.str();
    std::replace(text.begin(), text.end(), '\n', ' ');
    while (!text.empty() && text.back() == ' ') text.pop_back();
    return text.empty() ? "" : " (OpenMesh: " + text + ")";
  }

 private:
  std::ostringstream buffer_;
  std::ostringstream sink_;
  bool err_cerr_ = false, log_clog_ = false, out_cout_ = false;
};

// Collects what a reader finds, verbatim: positions in double precision and polygons as vertex index
// lists (indices unchecked, since Mesh validates them). Every other attribute is ignored.
class SoupImporter : public OpenMesh::IO::BaseImporter {
 public:
  using VH = OpenMesh::VertexHandle;
  using HH = OpenMesh::HalfedgeHandle;
  using FH = OpenMesh::FaceHandle;
  using EH = OpenMesh::EdgeHandle;

  std::vector<double> points;  // x, y, z per vertex
  std::vector<std::vector<int>> polygons;
  unsigned declared_vertices = 0, declared_faces = 0;
  bool has_declared = false;

  VH add_vertex(const OpenMesh::Vec3f& p) override { return push(p[0], p[1], p[2]); }
  VH add_vertex(const OpenMesh::Vec3d& p) override { return push(p[0], p[1], p[2]); }
  VH add_vertex() override { return push(0.0, 0.0, 0.0); }
  FH add_face(const VHandles& idx) override {
    std::vector<int> poly;
    poly.reserve(idx.size());
    for (const auto& vh : idx) poly.push_back(vh.idx());
    polygons.push_back(std::move(poly));
    return FH(static_cast<int>(polygons.size()) - 1);
  }
  void reserve(unsigned nv, unsigned /*ne*/, unsigned nf) override {
    declared_vertices = nv;
    declared_faces = nf;
    has_declared = true;
  }
  size_t n_vertices() const override { return points.size() / 3; }
  size_t n_faces() const override { return polygons.size(); }
  size_t n_edges() const override { return 0; }

  // Topology-level and attribute callbacks: not used by a soup.
  HH add_edge(VH, VH) override { return HH(); }
  FH add_face(HH) override { return FH(); }
  void add_face_texcoords(FH, VH, const std::vector<OpenMesh::Vec2f>&) override {}
  void add_face_texcoords(FH, VH, const std::vector<OpenMesh::Vec3f>&) override {}
  void set_face_texindex(FH, int) override {}
  void set_point(VH vh, const OpenMesh::Vec3f& p) override {
    if (vh.idx() >= 0 && static_cast<size_t>(vh.idx()) < n_vertices())
      for (int k = 0; k < 3; ++k) points[3 * static_cast<size_t>(vh.idx()) + static_cast<size_t>(k)] = p[k];
  }
  void set_halfedge(VH, HH) override {}
  void set_normal(VH, const OpenMesh::Vec3f&) override {}
  void set_normal(VH, const OpenMesh::Vec3d&) override {}
  void set_color(VH, const OpenMesh::Vec3uc&) override {}
  void set_color(VH, const OpenMesh::Vec4uc&) override {}
  void set_color(VH, const OpenMesh::Vec3f&) override {}
  void set_color(VH, const OpenMesh::Vec4f&) override {}
  void set_texcoord(VH, const OpenMesh::Vec2f&) override {}
  void set_status(VH, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_next(HH, HH) override {}
  void set_face(HH, FH) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(HH, const OpenMesh::Vec2f&) override {}
  void set_texcoord(VH, const OpenMesh::Vec3f&) override {}
  void set_texcoord(HH, const OpenMesh::Vec3f&) override {}
  void set_status(HH, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_color(EH, const OpenMesh::Vec3uc&) override {}
  void set_color(EH, const OpenMesh::Vec4uc&) override {}
  void set_color(EH, const OpenMesh::Vec3f&) override {}
  void set_color(EH, const OpenMesh::Vec4f&) override {}
  void set_status(EH, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_normal(FH, const OpenMesh::Vec3f&) override {}
  void set_normal(FH, const OpenMesh::Vec3d&) override {}
  void set_color(FH, const OpenMesh::Vec3uc&) override {}
  void set_color(FH, const OpenMesh::Vec4uc&) override {}
  void set_color(FH, const OpenMesh::Vec3f&) override {}
  void set_color(FH, const OpenMesh::Vec4f&) override {}
  void set_status(FH, const OpenMesh::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}

 private:
  VH push(double x, double y, double z) {
    points.push_back(x);
    points.push_back(y);
    points.push_back(z);
    return VH(static_cast<int>(points.size() / 3) - 1);
  }
};

// ---- header checks ------------------------------------------------------------------------------
// OpenMesh's readers trust the counts in a file's header: a header cut short can make the PLY reader
// loop, printing to stderr, and a header claiming billions of elements makes it allocate them. So the
// headers of PLY, OFF and binary STL files are checked here first, and the counts they declare must
// fit in the file (each element takes at least a few bytes).

std::uint64_t ply_type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

bool is_signed_ply_type(const std::string& t) {
  return t == "char" || t == "int8" || t == "short" || t == "int16" || t == "int" || t == "int32";
}

// A PLY property as the binary body stores it: a scalar of `size` bytes, or (item_size > 0) a list whose
// count takes `size` bytes and whose entries take item_size each.
struct PlyProperty {
  std::string name, type, item_type;  // item_type empty for a scalar
  std::uint64_t size = 0, item_size = 0;
  bool signed_count = false;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

// What OpenMesh's PLY reader reads correctly, found by trying every type in every role: anything else
// was read as something else without an error (a vertex without z got z = 0; binary integer
// coordinates or float indices became zeros, with "unsupported conversion" on stderr; a duplicate
// property or element, or a list on the vertex element, shifted every later value). Refused here.
void check_ply_layout(const std::string& path, const std::vector<PlyElement>& layout, bool binary) {
  auto fail = [&](const std::string& why) {
    throw IOError(quoted(path) + ": a PLY layout the reader does not support: " + why);
  };
  const PlyElement* vertex = nullptr;
  const PlyElement* face = nullptr;
  for (std::size_t e = 0; e < layout.size(); ++e) {
    const PlyElement& el = layout[e];
    for (std::size_t k = 0; k < e; ++k)
      if (layout[k].name == el.name) fail("the element '" + el.name + "' is declared twice");
    for (std::size_t i = 0; i < el.properties.size(); ++i)
      for (std::size_t k = 0; k < i; ++k)
        if (el.properties[k].name == el.properties[i].name)
          fail("the element '" + el.name + "' declares the property '" + el.properties[i].name + "' twice");
    if (el.name == "vertex") vertex = &el;
    if (el.name == "face") {
      if (!vertex) fail("the face element comes before the vertex element");
      face = &el;
    }
  }
  if (!vertex) fail("no 'vertex' element");
  if (!face) fail("no 'face' element");
  for (const char* axis : {"x", "y", "z"})
    if (std::none_of(vertex->properties.begin(), vertex->properties.end(), [&](const PlyProperty& p) { return p.name == axis; }))
      fail(std::string("the vertex element has no '") + axis + "' property");
  for (const PlyProperty& p : vertex->properties)
    if (!p.item_type.empty()) fail("the vertex element has a list property '" + p.name + "'");
  // Every list's length: OpenMesh reads uchar and int lengths only (a float length was read as an
  // integer by the body walk and as nothing by OpenMesh).
  for (const PlyElement& el : layout)
    for (const PlyProperty& p : el.properties)
      if (!p.item_type.empty() && p.type != "uchar" && p.type != "uint8" && p.type != "int")
        fail("the list '" + p.name + "' of the element '" + el.name + "' stores its length as " + p.type +
             " (it must be uchar or int)");
  // Binary properties OpenMesh maps by name but cannot convert from every type: it then skips no bytes,
  // and every later value is shifted.
  static const char* const float_names[] = {"x", "y", "z", "nx", "ny", "nz", "u", "v", "s", "t", "texture_u", "texture_v"};
  static const char* const color_names[] = {"red", "green", "blue", "alpha",
                                            "diffuse_red", "diffuse_green", "diffuse_blue", "diffuse_alpha"};
  auto named = [](const std::string& name, const auto& names) {
    return std::any_of(std::begin(names), std::end(names), [&](const char* n) { return name == n; });
  };
  for (const PlyElement* el : {vertex, face}) {
    for (const PlyProperty& p : el->properties) {
      if (!binary || !p.item_type.empty()) continue;
      const bool is_float = p.type == "float" || p.type == "float32" || p.type == "double" || p.type == "float64";
      if (el == vertex && named(p.name, float_names) && !is_float)
        fail("the vertex property '" + p.name + "' is stored as " + p.type + " (binary files must use float or double)");
      if (named(p.name, color_names) && (p.type == "double" || p.type == "float64"))
        fail("the " + el->name + " colour '" + p.name + "' is stored as double (binary files must use an integer type or float)");
    }
  }
  auto indices = std::find_if(face->properties.begin(), face->properties.end(), [](const PlyProperty& p) {
    return p.name == "vertex_indices" || p.name == "vertex_index";
  });
  if (indices == face->properties.end() || indices->item_type.empty())
    fail("the face element has no 'vertex_indices' list");
  const std::string& it = indices->item_type;
  if (binary && (it == "float" || it == "float32" || it == "double" || it == "float64"))
    fail("the face list's vertex indices are stored as " + it + " (binary indices must be integers)");
}

// Sequential reads of a file through a 1 MiB buffer, with skips that cost nothing when they land in it.
class ChunkReader {
 public:
  ChunkReader(const std::string& path, std::uint64_t start) : in_(path, std::ios::binary), pos_(start) {}
  std::uint64_t position() const { return pos_; }
  void skip(std::uint64_t n) { pos_ += n; }
  // The `n` (<= 8) bytes at the current position, or false at the end of the file.
  bool read(unsigned char* out, std::size_t n) {
    if (pos_ < begin_ || pos_ + n > begin_ + buffer_.size()) {
      buffer_.resize(std::size_t{1} << 20);
      in_.clear();
      in_.seekg(static_cast<std::streamoff>(pos_));
      in_.read(reinterpret_cast<char*>(buffer_.data()), static_cast<std::streamsize>(buffer_.size()));
      buffer_.resize(static_cast<std::size_t>(std::max<std::streamsize>(in_.gcount(), 0)));
      begin_ = pos_;
      if (n > buffer_.size()) return false;
    }
    std::memcpy(out, buffer_.data() + (pos_ - begin_), n);
    pos_ += n;
    return true;
  }

 private:
  std::ifstream in_;
  std::vector<unsigned char> buffer_;
  std::uint64_t begin_ = 0, pos_ = 0;
};

// Walks a binary PLY body record by record, reading only the list counts. OpenMesh's reader trusts each
// count: a face list claiming 5e8 entries made it allocate ~4 GB and spend 20 s before failing on a
// 300-byte file. Every list must fit in what is left of the file, and the body must end inside it.
void check_ply_binary_body(const std::string& path, const std::vector<PlyElement>& layout, std::uint64_t start,
                           std::uint64_t file_size, bool little_endian) {
  ChunkReader in(path, start);
  auto fail = [&](const std::string& why) {
    throw IOError(quoted(path) + ": truncated or corrupt: " + why);
  };
  for (const PlyElement& element : layout) {
    std::uint64_t fixed = 0;
    bool has_list = false;
    for (const PlyProperty& p : element.properties) {
      if (p.item_size) has_list = true;
      else fixed += p.size;
    }
    if (!has_list) {  // counts were checked against the file size already: no overflow here
      in.skip(element.count * fixed);
      continue;
    }
    for (std::uint64_t r = 0; r < element.count; ++r) {
      for (const PlyProperty& p : element.properties) {
        if (!p.item_size) {
          in.skip(p.size);
          continue;
        }
        const std::uint64_t at = in.position();
        unsigned char b[8] = {};
        if (at > file_size || !in.read(b, p.size))
          fail(element.name + " " + std::to_string(r) + " starts at byte " + std::to_string(at) + ", past the end of the file (" +
               std::to_string(file_size) + " bytes)");
        std::uint64_t n = 0;
        for (std::uint64_t k = 0; k < p.size; ++k) n |= std::uint64_t{b[little_endian ? k : p.size - 1 - k]} << (8 * k);
        if (p.signed_count && (n >> (8 * p.size - 1)) & 1u)
          fail(element.name + " " + std::to_string(r) + " has a list with a negative length");
        const std::uint64_t left = file_size - std::min(file_size, in.position());
        if (n > left / p.item_size)
          fail(element.name + " " + std::to_string(r) + " declares a list of " + std::to_string(n) + " entries (" +
               std::to_string(n) + " x " + std::to_string(p.item_size) + " bytes), but only " + std::to_string(left) +
               " bytes follow it");
        in.skip(n * p.item_size);
      }
    }
  }
  if (in.position() > file_size)
    fail("the header declares elements needing " + std::to_string(in.position() - start) + " bytes, but the file has " +
         std::to_string(file_size - std::min(file_size, start)) + " after its header");
}

// Text formats: OpenMesh's parsers read coordinates as float and, on a token they cannot read ("nan",
// "inf", 1e39), silently drop the line or desynchronize, which later shows as a wrong mesh or a
// misleading error. The vertex lines are checked here first: every coordinate must be a finite
// number within single precision.
// A decimal number as every OpenMesh text reader reads it: [+-] digits [. digits] [e [+-] digits]
// (either digit run may be empty, not both). strtod also reads hexadecimal ("0x1p1"), "inf" and
// "nan(...)", which the readers take as "0" and leave the rest of the token for the next value: a
// hexadecimal coordinate shifted every later number of the file (found comparing the two, spelling by
// spelling).
bool is_decimal(const std::string& t) {
  std::size_t i = 0, n = t.size();
  if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
  std::size_t digits = 0;
  for (; i < n && std::isdigit(static_cast<unsigned char>(t[i])); ++i) ++digits;
  if (i < n && t[i] == '.')
    for (++i; i < n && std::isdigit(static_cast<unsigned char>(t[i])); ++i) ++digits;
  if (digits == 0) return false;
  if (i < n && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
    std::size_t exponent = 0;
    for (; i < n && std::isdigit(static_cast<unsigned char>(t[i])); ++i) ++exponent;
    if (exponent == 0) return false;
  }
  return i == n;
}

// Why a token is not a coordinate the readers store exactly (a finite decimal number within single
// precision), or "" when it is one.
std::string coordinate_problem(const std::string& t) {
  char* end = nullptr;
  const double x = std::strtod(t.c_str(), &end);
  const bool whole = end != t.c_str() && *end == '\0';
  if (whole && (!std::isfinite(x) || std::fabs(x) > static_cast<double>(std::numeric_limits<float>::max())))
    return "a non-finite coordinate '" + t + "' (or one outside single precision)";
  if (!is_decimal(t)) return "the coordinate '" + t + "', which is not a decimal number (the reader would misread it)";
  return "";
}

void check_vertex_line(const std::string& path, const std::string& line, std::size_t line_no, std::size_t vertex,
                       std::size_t skip_tokens, std::size_t min_numbers) {
  std::istringstream ls(line);
  std::string tok;
  std::size_t numbers = 0;
  for (std::size_t t = 0; ls >> tok; ++t) {
    if (t < skip_tokens) continue;
    if (tok[0] == '#') break;
    const std::string problem = coordinate_problem(tok);
    if (!problem.empty())
      throw InvalidInput(quoted(path) + ": line " + std::to_string(line_no) + ": vertex " + std::to_string(vertex) +
                         " has " + problem);
    ++numbers;
  }
  if (numbers < min_numbers)
    throw InvalidInput(quoted(path) + ": line " + std::to_string(line_no) + ": vertex " + std::to_string(vertex) +
                       " has " + std::to_string(numbers) + " numbers (" + std::to_string(min_numbers) + " are needed)");
}

// A face line of a text OFF or PLY file: a corner count n, then n integer vertex indices in
// [0, n_vertices) (and, when `exact`, nothing else). OpenMesh's readers take a short line's missing
// indices from the next line or from garbage, which later shows as a misleading "repeats a vertex" or
// "non-manifold" error, and read an index as a 32-bit integer: -4294967293 wrapped to 3 and loaded.
void check_face_line(const std::string& path, const std::string& line, std::size_t line_no, std::size_t face, bool exact,
                     std::uint64_t n_vertices) {
  std::istringstream ls(line);
  std::vector<std::string> tok;
  for (std::string t; ls >> t && t[0] != '#';) tok.push_back(t);
  auto is_int = [](const std::string& t) {
    char* end = nullptr;
    std::strtoll(t.c_str(), &end, 10);
    return end != t.c_str() && *end == '\0';
  };
  const std::string where = quoted(path) + ": line " + std::to_string(line_no) + ": face " + std::to_string(face);
  if (tok.empty() || !is_int(tok[0])) throw IOError(where + " does not start with its corner count (corrupt file)");
  const long long n = std::strtoll(tok[0].c_str(), nullptr, 10);
  if (n < 1 || static_cast<std::size_t>(n) > tok.size() - 1)
    throw IOError(where + " declares " + tok[0] + " corners but gives " + std::to_string(tok.size() - 1) +
                  " (truncated or corrupt file)");
  for (long long k = 1; k <= n; ++k) {
    const std::string& t = tok[static_cast<std::size_t>(k)];
    if (!is_int(t)) throw InvalidInput(where + " has the vertex index '" + t + "', not an integer");
    errno = 0;
    const long long index = std::strtoll(t.c_str(), nullptr, 10);
    if (errno == ERANGE || index < 0 || static_cast<unsigned long long>(index) >= n_vertices)
      throw IndexOutOfRange(where + " has the vertex index " + t + ", outside 0.." +
                            std::to_string(n_vertices == 0 ? 0 : n_vertices - 1) + " (the file declares " +
                            std::to_string(n_vertices) + " vertices)");
  }
  if (exact && tok.size() - 1 > static_cast<std::size_t>(n))
    throw IOError(where + " has " + std::to_string(tok.size() - 1 - static_cast<std::size_t>(n)) +
                  " values after its " + tok[0] + " corners (corrupt file)");
}

// 1-based number of the line that starts at byte `pos` of the file.
std::size_t line_number_at(const std::string& path, std::streamoff pos) {
  std::ifstream in(path, std::ios::binary);
  std::size_t n = 1;
  for (std::streamoff i = 0; i < pos && in; ++i)
    if (in.get() == '\n') ++n;
  return n;
}

// OBJ: vertex lines are checked as above; face lines must not repeat a vertex (OpenMesh's OBJ reader
// drops such faces, shifting the numbers of all later faces). Returns the number of vertex and face
// lines, which the reader's output must match.
std::pair<std::size_t, std::size_t> check_obj(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t line_no = 0, nv = 0, nf = 0;
  std::vector<long long> corners;
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    // A statement the reader would skip silently although it looks like a vertex or a face ("v0 0 0").
    const std::string keyword = line.substr(first, line.find_first_of(" \t\r", first) - first);
    if ((keyword[0] == 'v' || keyword[0] == 'f') && keyword != "v" && keyword != "vt" && keyword != "vn" &&
        keyword != "vp" && keyword != "f")
      throw InvalidInput(quoted(path) + ": line " + std::to_string(line_no) + ": '" + keyword +
                         "' is not an OBJ statement (a vertex or face needs a space after v or f)");
    if (line.compare(first, 2, "v ") == 0 || line.compare(first, 2, "v\t") == 0) {
      check_vertex_line(path, line, line_no, nv++, 1, 3);
    } else if (line.compare(first, 2, "f ") == 0 || line.compare(first, 2, "f\t") == 0) {
      std::istringstream ls(line.substr(first + 2));
      std::string tok;
      corners.clear();
      while (ls >> tok && tok[0] != '#') {
        char* end = nullptr;
        long long k = std::strtoll(tok.c_str(), &end, 10);  // "7/3/2" -> 7
        if (end == tok.c_str() || (*end != '\0' && *end != '/'))
          throw InvalidInput(quoted(path) + ": line " + std::to_string(line_no) + ": face " + std::to_string(nf) +
                             " has the vertex reference '" + tok + "', not an integer");
        if (k < 0) k += static_cast<long long>(nv) + 1;          // relative index
        // The reader keeps an index in 32 bits: a larger one wraps to a valid vertex.
        if (k < 1 || k > std::numeric_limits<std::int32_t>::max())
          throw IndexOutOfRange(quoted(path) + ": line " + std::to_string(line_no) + ": face " + std::to_string(nf) +
                                " has the vertex reference '" + tok + "', which names no vertex");
        corners.push_back(k - 1);
      }
      for (std::size_t i = 0; i < corners.size(); ++i)
        for (std::size_t j = i + 1; j < corners.size(); ++j)
          if (corners[i] == corners[j]) {
            std::string list;
            for (const long long c : corners) list += (list.empty() ? "" : ", ") + std::to_string(c);
            throw InvalidInput(quoted(path) + ": line " + std::to_string(line_no) + ": face " + std::to_string(nf) +
                               " (" + list + ") repeats a vertex (a degenerate face)");
          }
      ++nf;
    }
  }
  return {nv, nf};
}

// Walks a text PLY body, one record per line, every element and property: OpenMesh's reader reads
// token by token whatever the lines, so a short line took its missing values from the next one (a face
// line "3 0 1" followed by nothing read a face twice), a non-number read as 0, and an index as a 32-bit
// integer. Coordinates must be finite decimals within single precision, every float a decimal, every
// integer an integer, face indices within the vertex count, and nothing may follow the last property.
void check_ply_ascii_body(const std::string& path, const std::vector<PlyElement>& layout, std::istream& in,
                          std::size_t line_no) {
  std::uint64_t n_vertices = 0;
  for (const PlyElement& el : layout)
    if (el.name == "vertex") n_vertices = el.count;
  auto is_integer = [](const std::string& t) {
    std::size_t i = (!t.empty() && (t[0] == '+' || t[0] == '-')) ? 1 : 0;
    return i < t.size() && t.find_first_not_of("0123456789", i) == std::string::npos;
  };
  auto is_float_type = [](const std::string& type) {
    return type == "float" || type == "float32" || type == "double" || type == "float64";
  };
  std::string line;
  for (const PlyElement& el : layout) {
    for (std::uint64_t r = 0; r < el.count; ++r, ++line_no) {
      if (!std::getline(in, line))
        throw IOError(quoted(path) + ": truncated: " + el.name + " " + std::to_string(r) + " is missing");
      std::istringstream ls(line);
      std::vector<std::string> tok;
      for (std::string t; ls >> t;) tok.push_back(t);
      const std::string where = quoted(path) + ": line " + std::to_string(line_no) + ": " + el.name + " " + std::to_string(r);
      std::size_t next = 0;
      auto value = [&](const std::string& type, const std::string& name) -> const std::string& {
        if (next >= tok.size())
          throw IOError(where + " ends before its property '" + name + "' (truncated or corrupt file)");
        const std::string& t = tok[next++];
        const bool coordinate = el.name == "vertex" && (name == "x" || name == "y" || name == "z");
        if (coordinate && !coordinate_problem(t).empty()) throw InvalidInput(where + " has " + coordinate_problem(t));
        if (is_float_type(type) ? !is_decimal(t) : !is_integer(t))
          throw InvalidInput(where + " has the " + type + " property '" + name + "' = '" + t + "', not " +
                             (is_float_type(type) ? "a decimal number" : "an integer"));
        return t;
      };
      for (const PlyProperty& p : el.properties) {
        if (p.item_type.empty()) {
          value(p.type, p.name);
          continue;
        }
        const std::string& count = value(p.type, p.name + " (its length)");
        errno = 0;
        const long long n = std::strtoll(count.c_str(), nullptr, 10);
        if (errno == ERANGE || n < 0 || static_cast<unsigned long long>(n) > tok.size() - next)
          throw IOError(where + " declares " + count + " values in its list '" + p.name + "' but gives " +
                        std::to_string(tok.size() - next) + " (truncated or corrupt file)");
        const bool indices = el.name == "face" && (p.name == "vertex_indices" || p.name == "vertex_index");
        for (long long k = 0; k < n; ++k) {
          const std::string& t = value(p.item_type, p.name);
          if (!indices) continue;
          errno = 0;
          const long long index = std::strtoll(t.c_str(), nullptr, 10);
          if (errno == ERANGE || index < 0 || static_cast<unsigned long long>(index) >= n_vertices)
            throw IndexOutOfRange(where + " has the vertex index " + t + ", outside 0.." +
                                  std::to_string(n_vertices == 0 ? 0 : n_vertices - 1) + " (the file declares " +
                                  std::to_string(n_vertices) + " vertices)");
        }
      }
      if (next < tok.size())
        throw IOError(where + " has " + std::to_string(tok.size() - next) + " values after its last property (corrupt file)");
    }
  }
}

void check_ply_header(const std::string& path, std::uint64_t file_size) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  auto fail = [&](const std::string& why) { throw IOError(quoted(path) + ": not a valid PLY file: " + why); };
  if (!std::getline(in, line) || (line != "ply" && line != "ply\r")) fail("it does not start with 'ply'");
  bool binary = false, have_format = false;
  std::uint64_t min_bytes = 0, min_record = 0, count = 0;
  std::string first_element, second_element;
  std::uint64_t first_count = 0, second_count = 0;
  int elements = 0, second_properties = 0;
  bool second_is_list = false;
  bool little_endian = true;
  std::vector<PlyElement> layout;  // what a binary body is walked by
  auto close_element = [&]() {
    // Lower bound of an element's size: binary, its fixed-size properties plus the count of each
    // list; ASCII, two characters ("0 ") per scalar.
    // Saturating: "element vertex 2^62" times 12 bytes wrapped to 0 and passed the size check.
    const std::uint64_t record = std::max<std::uint64_t>(min_record, 1), most = std::numeric_limits<std::uint64_t>::max();
    const std::uint64_t bytes = count > (most - min_bytes) / record ? most - min_bytes : count * record;
    min_bytes += bytes;
    min_record = 0;
    count = 0;
  };
  for (int n = 1;; ++n) {
    if (!std::getline(in, line)) fail("the header ends before 'end_header' (truncated file)");
    if (n > 100000) fail("the header has more than 100000 lines");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "end_header") break;
    if (key == "comment" || key == "obj_info" || key.empty()) continue;
    if (key == "format") {
      std::string f, version, extra;
      ls >> f >> version >> extra;
      // OpenMesh's PLY reader runs out of memory on a bad format line (found by fuzzing): exactly
      // "format <kind> 1.0".
      if (version != "1.0" || !extra.empty()) fail("bad format line '" + line + "' (expected version 1.0)");
      if (f == "ascii")
        binary = false;
      else if (f == "binary_little_endian" || f == "binary_big_endian")
        binary = true, little_endian = (f == "binary_little_endian");
      else
        fail("unknown format '" + f + "'");
      have_format = true;
    } else if (key == "element") {
      close_element();
      std::string name, c;
      ls >> name >> c;
      if (name.empty() || c.empty() || c.find_first_not_of("0123456789") != std::string::npos || c.size() > 19)
        fail("bad element line '" + line + "'");
      count = std::stoull(c);
      layout.push_back(PlyElement{name, count, {}});
      ++elements;
      if (elements == 1) first_element = name, first_count = count;
      if (elements == 2) second_element = name, second_count = count;
    } else if (key == "property") {
      // OpenMesh's PLY reader crashes on a property that belongs to no element (found by fuzzing).
      if (elements == 0) fail("a property line before any element line: '" + line + "'");
      std::string t, a, b;
      ls >> t >> a >> b;
      if (elements == 2) ++second_properties, second_is_list = (t == "list");
      if (t == "list") {
        std::string list_name;
        ls >> list_name;
        if (ply_type_size(a) == 0 || ply_type_size(b) == 0 || list_name.empty()) fail("bad property line '" + line + "'");
        min_record += binary ? ply_type_size(a) : 2;
        layout.back().properties.push_back(
            PlyProperty{list_name, a, b, ply_type_size(a), ply_type_size(b), is_signed_ply_type(a)});
      } else {
        if (ply_type_size(t) == 0 || a.empty()) fail("bad property line '" + line + "'");
        min_record += binary ? ply_type_size(t) : 2;
        layout.back().properties.push_back(PlyProperty{a, t, "", ply_type_size(t), 0, false});
      }
    } else {
      fail("unknown header keyword '" + key + "'");
    }
  }
  if (!have_format) fail("the header has no 'format' line");
  close_element();
  const auto header_end = static_cast<std::uint64_t>(in.tellg());
  if (min_bytes > file_size - std::min(file_size, header_end)) {
    throw IOError(quoted(path) + ": truncated or corrupt: the header declares elements needing at least " +
                  std::to_string(min_bytes) + " bytes, but the file has " +
                  std::to_string(file_size - std::min(file_size, header_end)) + " after its header");
  }
  check_ply_layout(path, layout, binary);
  if (binary) check_ply_binary_body(path, layout, header_end, file_size, little_endian);
  if (!binary) check_ply_ascii_body(path, layout, in, line_number_at(path, static_cast<std::streamoff>(header_end)));
}

void check_off_header(const std::string& path, std::uint64_t file_size) {
  std::ifstream in(path, std::ios::binary);
  std::string word;
  in >> word;
  // The keyword is [ST][C][N][4][n]OFF, printable: OpenMesh's reader reads a keyword with other bytes in
  // it differently from this check (found by fuzzing: it then reserved billions of elements).
  const bool printable = std::all_of(word.begin(), word.end(), [](char ch) { return ch > ' ' && ch < 127; });
  if (!printable || word.size() < 3 || word.compare(word.size() - 3, 3, "OFF") != 0 || word.size() > 8)
    throw IOError(quoted(path) + ": not a valid OFF file: no 'OFF' keyword");
  std::string rest;
  std::getline(in, rest);
  const bool binary = rest.find("BINARY") != std::string::npos;
  std::int64_t nv = -1, nf = -1;
  // A line with nothing but white space or a comment.
  auto blank = [](const std::string& l) {
    const auto first = l.find_first_not_of(" \t\r");
    return first == std::string::npos || l[first] == '#';
  };
  if (binary) {
    // Binary OFF: three 32-bit counts after the keyword line. OpenMesh writes them little-endian,
    // the format's definition says big-endian.
    unsigned char c[8] = {};
    if (!in.read(reinterpret_cast<char*>(c), 8)) throw IOError(quoted(path) + ": truncated OFF file: no counts");
    const std::uint32_t le_v = c[0] | c[1] << 8 | c[2] << 16 | static_cast<std::uint32_t>(c[3]) << 24;
    const std::uint32_t le_f = c[4] | c[5] << 8 | c[6] << 16 | static_cast<std::uint32_t>(c[7]) << 24;
    const std::uint32_t be_v = c[3] | c[2] << 8 | c[1] << 16 | static_cast<std::uint32_t>(c[0]) << 24;
    const std::uint32_t be_f = c[7] | c[6] << 8 | c[5] << 16 | static_cast<std::uint32_t>(c[4]) << 24;
    // The reading that needs fewer bytes is the plausible one (wrong byte order gives huge counts).
    const bool le = 12ull * le_v + 16ull * le_f <= 12ull * be_v + 16ull * be_f;
    nv = le ? le_v : be_v;
    nf = le ? le_f : be_f;
  } else {
    // "V F [E]" and nothing else but a comment: OpenMesh's reader parses other text on these lines in
    // its own way, and once read a 20-digit face size out of one (found by fuzzing: out of memory).
    auto counts_from = [&](const std::string& text) {
      std::istringstream ls(text);
      std::int64_t e = 0;
      // All three counts: without the edge count the reader takes it from the next line and every
      // later number shifts by one.
      if (!(ls >> nv >> nf >> e)) return false;
      std::string tail;
      ls >> tail;
      return tail.empty() || tail[0] == '#';
    };
    if (!blank(rest)) {
      // The reader finds no vertex in "OFF 3 1 0" (counts on the keyword's line).
      throw IOError(quoted(path) + ": not a valid OFF file: text after the OFF keyword on its line (the counts "
                    "'V F E' must be on a line of their own)");
    } else {
      // Counts on their own line, after optional comments.
      std::string line;
      while (std::getline(in, line)) {
        if (blank(line)) continue;
        if (!counts_from(line)) throw IOError(quoted(path) + ": not a valid OFF file: bad vertex and face counts '" + line + "' (expected three integers 'V F E')");
        break;
      }
    }
  }
  if (nv < 0 || nf < 0) throw IOError(quoted(path) + ": not a valid OFF file: no vertex and face counts");
  const auto counts_end = in.tellg();
  // Lower bounds per element: ASCII "x y z\n" takes 6 bytes and "3 a b c\n" 8; binary 12 and 16.
  const double need = static_cast<double>(nv) * (binary ? 12 : 6) + static_cast<double>(nf) * (binary ? 16 : 8);
  if (need > static_cast<double>(file_size)) {
    throw IOError(quoted(path) + ": truncated or corrupt: the header declares " + std::to_string(nv) + " vertices and " +
                  std::to_string(nf) + " faces, more than the file's " + std::to_string(file_size) + " bytes can hold");
  }
  // A vertex line holds x y z, then a normal (N prefix: 3 numbers) and texture coordinates (ST: 2) before
  // any colour: a NOFF line without its normal desynchronized the reader, which then reported an index
  // read from uninitialised memory.
  const std::string prefix = word.substr(0, word.size() - 3);
  const std::size_t vertex_numbers = 3 + (prefix.find('N') != std::string::npos ? 3 : 0) +
                                     (prefix.find("ST") != std::string::npos ? 2 : 0);
  if (!binary) {
    in.seekg(counts_end);
    std::size_t line_no = line_number_at(path, counts_end);  // counts_end: the start of the line after the counts
    std::string line;
    for (std::int64_t v = 0; v < nv; ++line_no) {
      if (!std::getline(in, line)) throw IOError(quoted(path) + ": truncated: vertex " + std::to_string(v) + " is missing");
      if (blank(line)) continue;
      check_vertex_line(path, line, line_no, static_cast<std::size_t>(v), 0, vertex_numbers);
      ++v;
    }
    // Face lines may carry a colour after their indices (COFF), so extra values are allowed.
    for (std::int64_t f = 0; f < nf; ++line_no) {
      if (!std::getline(in, line)) throw IOError(quoted(path) + ": truncated: face " + std::to_string(f) + " is missing");
      if (blank(line)) continue;
      check_face_line(path, line, line_no, static_cast<std::size_t>(f), false, static_cast<std::uint64_t>(nv));
      ++f;
    }
  }
}

// OpenMesh's STL reader welds corners whose coordinates differ by at most FLT_MIN each, and drops a
// facet two of whose corners weld: (0, 0, 0) and (1e-38, 0, 0) made a facet vanish silently.
bool same_stl_corner(const float* a, const float* b) {
  for (int k = 0; k < 3; ++k)
    if (!(std::fabs(a[k] - b[k]) <= std::numeric_limits<float>::min())) return false;
  return true;
}

void check_stl(const std::string& path, std::uint64_t file_size) {
  std::ifstream in(path, std::ios::binary);
  char head[80] = {};
  in.read(head, sizeof head);
  const std::string start(head, static_cast<std::size_t>(in.gcount()));
  // ASCII STL starts with "solid" (some binary files do too; they are told apart by their size).
  std::uint32_t n = 0;
  char count_bytes[4] = {};
  const bool has_count = static_cast<bool>(in.read(count_bytes, 4));
  if (has_count) std::memcpy(&n, count_bytes, 4);  // little-endian, as the format prescribes
  const bool binary_size_matches = has_count && file_size == 84 + 50ull * n;
  if (start.rfind("solid", 0) == 0 && !binary_size_matches) {
    // A text STL has "facet" (or, when empty, "endsolid") soon after its first line; a binary file
    // whose 80-byte comment happens to start with "solid" does not.
    in.clear();
    in.seekg(0);
    std::string head_text(1024, '\0');
    in.read(&head_text[0], 1024);
    head_text.resize(static_cast<std::size_t>(in.gcount()));
    if (head_text.find("facet") != std::string::npos || head_text.find("endsolid") != std::string::npos) {
      // Text STL: every "vertex x y z" must hold finite single-precision numbers (OpenMesh's reader
      // drops a facet it cannot parse).
      // Each facet must have exactly three corners, all different: the reader dropped the fourth of four,
      // and facets with two equal corners, silently. The keyword is the first token whatever white space
      // follows it ("vertex\t1 2 3" skipped the check before).
      in.clear();
      in.seekg(0);
      std::string line;
      std::size_t line_no = 0, vertex = 0, facet = 0;
      std::vector<std::array<float, 3>> corners;
      auto where = [&] { return quoted(path) + ": line " + std::to_string(line_no) + ": facet " + std::to_string(facet); };
      while (std::getline(in, line)) {
        ++line_no;
        std::istringstream ls(line);
        std::string keyword;
        if (!(ls >> keyword)) continue;
        if (keyword == "facet") {
          corners.clear();
        } else if (keyword == "vertex") {
          check_vertex_line(path, line, line_no, vertex++, 1, 3);
          std::array<float, 3> c{};
          for (float& x : c) ls >> x;
          for (const auto& o : corners)
            if (same_stl_corner(o.data(), c.data()))
              throw InvalidInput(where() + " repeats a corner (a degenerate facet, which the reader drops)");
          corners.push_back(c);
        } else if (keyword == "endfacet") {
          if (corners.size() != 3)
            throw InvalidInput(where() + " has " + std::to_string(corners.size()) + " corners (an STL facet has 3)");
          ++facet;
        }
      }
      return;
    }
  }
  if (!has_count) throw IOError(quoted(path) + ": not a valid STL file: shorter than a binary STL header");
  if (file_size < 84 + 50ull * n) {
    throw IOError(quoted(path) + ": truncated or corrupt: the binary STL header declares " + std::to_string(n) +
                  " triangles (" + std::to_string(84 + 50ull * n) + " bytes), but the file has " +
                  std::to_string(file_size) + " bytes");
  }
  // Binary facets: the reader dropped a facet with a NaN (or two equal corners) silently.
  in.clear();
  in.seekg(84);
  char rec[50];
  for (std::uint32_t f = 0; f < n && in.read(rec, 50); ++f) {
    float v[9];
    std::memcpy(v, rec + 12, sizeof v);  // little-endian floats, as the format prescribes
    for (const float x : v)
      if (!std::isfinite(x))
        throw InvalidInput(quoted(path) + ": facet " + std::to_string(f) + " has a non-finite coordinate");
    for (int a = 0; a < 3; ++a)
      for (int b = a + 1; b < 3; ++b)
        if (same_stl_corner(v + 3 * a, v + 3 * b))
          throw InvalidInput(quoted(path) + ": facet " + std::to_string(f) +
                             " repeats a corner (a degenerate facet, which the reader drops)");
  }
}

using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<OpenMeshTraits>;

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
  for (Eigen::Index f = 0; f < F.rows(); ++f) out << "f " << F(f, 0) + 1 << ' ' << F(f, 1) + 1 << ' ' << F(f, 2) + 1 << '\n';
}

// OM files store half-edge connectivity, which a soup importer cannot follow: they are read into an
// OpenMesh polygon mesh and converted.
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
    ::alarm(600);  // a reader caught in a loop ends too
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

// Fan-triangulates the polygons into an (M, 3) index array (int64 so that nothing narrows before
// Mesh's range check).
Eigen::Matrix<std::int64_t, Eigen::Dynamic, 3, Eigen::RowMajor> triangulate(const std::string& path,
                                                                          const SoupImporter& soup,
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
      throw IOError(quoted(path) + ": starts with a UTF-8 byte-order mark, which the mesh readers do not skip: remove it");
  }
  check_extension(path);
  const std::string ext = lower_extension(path);
  const auto file_size = static_cast<std::uint64_t>(fs::file_size(path, ec));
  if (ext == ".ply") check_ply_header(path, file_size);
  if (ext == ".off") check_off_header(path, file_size);
  if (ext == ".stl") check_stl(path, file_size);
  std::pair<std::size_t, std::size_t> obj_lines{0, 0};
  if (ext == ".obj") obj_lines = check_obj(path);

  SoupImporter soup;
  {
    std::lock_guard<std::mutex> lock(openmesh_io_mutex());
    CapturedDiagnostics diag;
    try {
      if (ext == ".om") {
        read_om(path, soup, diag);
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
  const fs::path target = fs::is_symlink(fs::symlink_status(path, ec)) ? fs::weakly_canonical(path, ec) : fs::path(path);
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir, ec)) throw IOError(quoted(path) + ": the folder " + quoted(dir.string()) + " does not exist");
  if (fs::is_directory(target, ec)) throw IOError(quoted(path) + ": is a directory");
  // The rename below would replace a device, FIFO or socket (or a link to one) with a regular file.
  const fs::file_status target_status = fs::status(target, ec);
  if (!ec && fs::exists(target_status) && !fs::is_regular_file(target_status))
    throw IOError(quoted(path) + ": not a regular file (a device, FIFO or socket): refusing to replace it");

  bool binary = false;
  switch (options.encoding) {
    case Encoding::Auto: binary = (ext == ".ply" || ext == ".stl" || ext == ".om"); break;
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
    if (!out) throw IOError(quoted(path) + ": cannot create a file in " + quoted(dir.string()) + " (" + std::strerror(errno) + ")");
    if (ext == ".obj") {
      write_obj(mesh, out);
    } else {
      std::lock_guard<std::mutex> lock(openmesh_io_mutex());
      CapturedDiagnostics diag;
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
