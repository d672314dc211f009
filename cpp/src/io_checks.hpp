// The checks a mesh file passes before OpenMesh parses it (internal; issues #8, #20). OpenMesh's
// readers trust what a file says and misread much of what they cannot parse: every check here makes a
// file either load exactly what it says or raise, naming the line or record. Each takes the stream and
// its size, so that it can be tested on byte strings (tests/cpp/test_io_checks.cpp).
#pragma once

#include <cstdint>
#include <istream>
#include <string>
#include <utility>

namespace jndmesh::io {

/// 'path', for messages.
inline std::string quoted(const std::string& path) { return "'" + path + "'"; }

/// PLY: the header (format, counts that fit in the file, a layout OpenMesh reads correctly), then the
/// body record by record (binary: every list length; text: every value). `name` is for messages.
void check_ply(const std::string& name, std::istream& in, std::uint64_t size);

/// OFF: the keyword, the 'V F E' counts on their own line, then each vertex and face line.
void check_off(const std::string& name, std::istream& in, std::uint64_t size);

/// STL, binary (the declared triangle count, finite and non-degenerate facets) or text (three corners
/// per facet, finite decimal coordinates, none welded by the reader).
void check_stl(const std::string& name, std::istream& in, std::uint64_t size);

/// OBJ: every v and f line; returns (vertex lines, face lines), which the reader must keep.
std::pair<std::size_t, std::size_t> check_obj(const std::string& name, std::istream& in);

/// A decimal number as every OpenMesh text reader reads it ([+-] digits [. digits] [e [+-] digits]).
bool is_decimal(const std::string& token);

/// Why a token is not a coordinate the readers store exactly, or "" when it is one.
std::string coordinate_problem(const std::string& token);

/// A text face's vertex index `token` (already known to be an integer) within [0, n_vertices), or
/// IndexOutOfRange naming it (`where`: the file, line and face); a value beyond 64 bits is out of range
/// too (the readers read 32 bits: -4294967293 wrapped to 3 and loaded).
void check_vertex_index(const std::string& where, const std::string& token, std::uint64_t n_vertices);

/// 1-based number of the line that starts at byte `pos` of the stream (which is put back where it was).
std::size_t line_number_at(std::istream& in, std::streamoff pos);

}  // namespace jndmesh::io
