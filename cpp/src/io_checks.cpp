#include "io_checks.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>
#include <vector>

#include "jndmesh/errors.hpp"

namespace jndmesh::io {

namespace {

// ---- header checks ------------------------------------------------------------------------------
// OpenMesh's readers trust the counts in a file's header: a header cut short can make the PLY reader
// loop, printing to stderr, and a header claiming billions of elements makes it allocate them. So the
// headers of PLY, OFF and binary STL files are checked here first, and the counts they declare must
// fit in the file (each element takes at least a few bytes).

// Text formats: OpenMesh's parsers read coordinates as float and, on a token they cannot read ("nan",
// "inf", 1e39), silently drop the line or desynchronize, which later shows as a wrong mesh or a
// misleading error. The vertex lines are checked here first: every coordinate must be a finite
// number within single precision.
// A decimal number as every OpenMesh text reader reads it: [+-] digits [. digits] [e [+-] digits]
// (either digit run may be empty, not both). strtod also reads hexadecimal ("0x1p1"), "inf" and
// "nan(...)", which the readers take as "0" and leave the rest of the token for the next value: a
// hexadecimal coordinate shifted every later number of the file (found comparing the two, spelling by
// spelling).
bool decimal(const std::string& t) {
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
std::string problem_of_coordinate(const std::string& t) {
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
void check_face_line(const std::string& path, const std::string& line, std::size_t line_no, std::size_t face,
                     bool exact, std::uint64_t n_vertices) {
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
    check_vertex_index(where, t, n_vertices);
  }
  if (exact && tok.size() - 1 > static_cast<std::size_t>(n))
    throw IOError(where + " has " + std::to_string(tok.size() - 1 - static_cast<std::size_t>(n)) +
                  " values after its " + tok[0] + " corners (corrupt file)");
}

}  // namespace

void check_vertex_index(const std::string& where, const std::string& token, std::uint64_t n_vertices) {
  errno = 0;
  const long long index = std::strtoll(token.c_str(), nullptr, 10);
  if (errno == ERANGE || index < 0 || static_cast<unsigned long long>(index) >= n_vertices)
    throw IndexOutOfRange(where + " has the vertex index " + token + ", outside 0.." +
                          std::to_string(n_vertices == 0 ? 0 : n_vertices - 1) + " (the file declares " +
                          std::to_string(n_vertices) + " vertices)");
}

std::size_t line_number_at(std::istream& in, std::streamoff pos) {
  // Counted from the start and the stream put back where it was.
  const auto here = in.tellg();
  in.clear();
  in.seekg(0);
  std::size_t n = 1;
  for (std::streamoff i = 0; i < pos && in; ++i)
    if (in.get() == '\n') ++n;
  in.clear();
  in.seekg(here);
  return n;
}

namespace {

// OBJ: vertex lines are checked as above; face lines must not repeat a vertex (OpenMesh's OBJ reader
// drops such faces, shifting the numbers of all later faces). Returns the number of vertex and face
// lines, which the reader's output must match.
std::pair<std::size_t, std::size_t> obj_lines(const std::string& path, std::istream& in) {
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
        if (k < 0) k += static_cast<long long>(nv) + 1;  // relative index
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

void off_checks(const std::string& path, std::istream& in, std::uint64_t file_size) {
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
      throw IOError(quoted(path) +
                    ": not a valid OFF file: text after the OFF keyword on its line (the counts "
                    "'V F E' must be on a line of their own)");
    } else {
      // Counts on their own line, after optional comments.
      std::string line;
      while (std::getline(in, line)) {
        if (blank(line)) continue;
        if (!counts_from(line))
          throw IOError(quoted(path) + ": not a valid OFF file: bad vertex and face counts '" + line +
                        "' (expected three integers 'V F E')");
        break;
      }
    }
  }
  if (nv < 0 || nf < 0) throw IOError(quoted(path) + ": not a valid OFF file: no vertex and face counts");
  const auto counts_end = in.tellg();
  // Lower bounds per element: ASCII "x y z\n" takes 6 bytes and "3 a b c\n" 8; binary 12 and 16.
  const double need = static_cast<double>(nv) * (binary ? 12 : 6) + static_cast<double>(nf) * (binary ? 16 : 8);
  if (need > static_cast<double>(file_size)) {
    throw IOError(quoted(path) + ": truncated or corrupt: the header declares " + std::to_string(nv) +
                  " vertices and " + std::to_string(nf) + " faces, more than the file's " + std::to_string(file_size) +
                  " bytes can hold");
  }
  // A vertex line holds x y z, then a normal (N prefix: 3 numbers) and texture coordinates (ST: 2) before
  // any colour: a NOFF line without its normal desynchronized the reader, which then reported an index
  // read from uninitialised memory.
  const std::string prefix = word.substr(0, word.size() - 3);
  const std::size_t vertex_numbers =
      3 + (prefix.find('N') != std::string::npos ? 3 : 0) + (prefix.find("ST") != std::string::npos ? 2 : 0);
  if (!binary) {
    in.seekg(counts_end);
    std::size_t line_no = line_number_at(in, counts_end);  // counts_end: the start of the line after the counts
    std::string line;
    for (std::int64_t v = 0; v < nv; ++line_no) {
      if (!std::getline(in, line))
        throw IOError(quoted(path) + ": truncated: vertex " + std::to_string(v) + " is missing");
      if (blank(line)) continue;
      check_vertex_line(path, line, line_no, static_cast<std::size_t>(v), 0, vertex_numbers);
      ++v;
    }
    // Face lines may carry a colour after their indices (COFF), so extra values are allowed.
    for (std::int64_t f = 0; f < nf; ++line_no) {
      if (!std::getline(in, line))
        throw IOError(quoted(path) + ": truncated: face " + std::to_string(f) + " is missing");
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

void stl_checks(const std::string& path, std::istream& in, std::uint64_t file_size) {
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
      auto where = [&] {
        return quoted(path) + ": line " + std::to_string(line_no) + ": facet " + std::to_string(facet);
      };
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

}  // namespace

void check_off(const std::string& name, std::istream& in, std::uint64_t size) { off_checks(name, in, size); }
void check_stl(const std::string& name, std::istream& in, std::uint64_t size) { stl_checks(name, in, size); }
std::pair<std::size_t, std::size_t> check_obj(const std::string& name, std::istream& in) { return obj_lines(name, in); }
bool is_decimal(const std::string& token) { return decimal(token); }
std::string coordinate_problem(const std::string& token) { return problem_of_coordinate(token); }

}  // namespace jndmesh::io
