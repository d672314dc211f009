// The PLY checks (internal; see io_checks.hpp): the header's counts against the file's size, the
// layouts OpenMesh reads correctly, and the body record by record (binary: every list length; text:
// every value).
#include "io_checks.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>
#include <vector>

#include "jndmesh/errors.hpp"

namespace jndmesh::io {

namespace {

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
    if (std::none_of(vertex->properties.begin(), vertex->properties.end(),
                     [&](const PlyProperty& p) { return p.name == axis; }))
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
  static const char* const float_names[] = {"x", "y", "z", "nx", "ny",        "nz",
                                            "u", "v", "s", "t",  "texture_u", "texture_v"};
  static const char* const color_names[] = {"red",         "green",         "blue",         "alpha",
                                            "diffuse_red", "diffuse_green", "diffuse_blue", "diffuse_alpha"};
  auto named = [](const std::string& name, const auto& names) {
    return std::any_of(std::begin(names), std::end(names), [&](const char* n) { return name == n; });
  };
  for (const PlyElement* el : {vertex, face}) {
    for (const PlyProperty& p : el->properties) {
      if (!binary || !p.item_type.empty()) continue;
      const bool is_float = p.type == "float" || p.type == "float32" || p.type == "double" || p.type == "float64";
      if (el == vertex && named(p.name, float_names) && !is_float)
        fail("the vertex property '" + p.name + "' is stored as " + p.type +
             " (binary files must use float or double)");
      if (named(p.name, color_names) && (p.type == "double" || p.type == "float64"))
        fail("the " + el->name + " colour '" + p.name +
             "' is stored as double (binary files must use an integer type or float)");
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
  ChunkReader(std::istream& in, std::uint64_t start) : in_(in), pos_(start) {}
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
  std::istream& in_;
  std::vector<unsigned char> buffer_;
  std::uint64_t begin_ = 0, pos_ = 0;
};

// Walks a binary PLY body record by record, reading only the list counts. OpenMesh's reader trusts each
// count: a face list claiming 5e8 entries made it allocate ~4 GB and spend 20 s before failing on a
// 300-byte file. Every list must fit in what is left of the file, and the body must end inside it.
void check_ply_binary_body(const std::string& path, std::istream& stream, const std::vector<PlyElement>& layout,
                           std::uint64_t start, std::uint64_t file_size, bool little_endian) {
  ChunkReader in(stream, start);
  auto fail = [&](const std::string& why) { throw IOError(quoted(path) + ": truncated or corrupt: " + why); };
  for (const PlyElement& element : layout) {
    std::uint64_t fixed = 0;
    bool has_list = false;
    for (const PlyProperty& p : element.properties) {
      if (p.item_size)
        has_list = true;
      else
        fixed += p.size;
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
          fail(element.name + " " + std::to_string(r) + " starts at byte " + std::to_string(at) +
               ", past the end of the file (" + std::to_string(file_size) + " bytes)");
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
      const std::string where =
          quoted(path) + ": line " + std::to_string(line_no) + ": " + el.name + " " + std::to_string(r);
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
          if (indices) check_vertex_index(where, t, n_vertices);
        }
      }
      if (next < tok.size())
        throw IOError(where + " has " + std::to_string(tok.size() - next) +
                      " values after its last property (corrupt file)");
    }
  }
}

}  // namespace

void check_ply(const std::string& path, std::istream& in, std::uint64_t file_size) {
  std::string line;
  auto fail = [&](const std::string& why) { throw IOError(quoted(path) + ": not a valid PLY file: " + why); };
  if (!std::getline(in, line) || (line != "ply" && line != "ply\r")) fail("it does not start with 'ply'");
  bool binary = false, have_format = false;
  std::uint64_t min_bytes = 0, min_record = 0, count = 0;
  int elements = 0;
  bool little_endian = true;
  std::vector<PlyElement> layout;  // what a binary body is walked by
  auto close_element = [&]() {
    // Lower bound of an element's size: binary, its fixed-size properties plus the count of each
    // list; ASCII, two characters ("0 ") per scalar.
    // Saturating: "element vertex 2^62" times 12 bytes wrapped to 0 and passed the size check.
    const std::uint64_t record = std::max<std::uint64_t>(min_record, 1),
                        most = std::numeric_limits<std::uint64_t>::max();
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
    } else if (key == "property") {
      // OpenMesh's PLY reader crashes on a property that belongs to no element (found by fuzzing).
      if (elements == 0) fail("a property line before any element line: '" + line + "'");
      std::string t, a, b;
      ls >> t >> a >> b;
      if (t == "list") {
        std::string list_name;
        ls >> list_name;
        if (ply_type_size(a) == 0 || ply_type_size(b) == 0 || list_name.empty())
          fail("bad property line '" + line + "'");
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
  if (binary) check_ply_binary_body(path, in, layout, header_end, file_size, little_endian);
  if (!binary) check_ply_ascii_body(path, layout, in, line_number_at(in, static_cast<std::streamoff>(header_end)));
}
}  // namespace jndmesh::io
