// The pre-parse checks (cpp/src/io_checks.hpp) on byte strings: what a file must be for OpenMesh's
// readers to load exactly what it says (issue #20).
#include <sstream>
#include <string>

#include "helpers.hpp"
#include "io_checks.hpp"

using namespace jndmesh;

namespace {
void ply(const std::string& bytes) {
  std::istringstream in(bytes);
  io::check_ply("t.ply", in, bytes.size());
}
void off(const std::string& text) {
  std::istringstream in(text);
  io::check_off("t.off", in, text.size());
}
const std::string kHead =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
}  // namespace

TEST_CASE("number spellings: decimal only, as the readers read them", "[io]") {
  for (const char* ok : {"1", "+1", "-.5", "1.", ".5", "1e5", "1E+5", "00012", "-0"}) CHECK(io::is_decimal(ok));
  for (const char* bad : {"0x10", "0x1p1", "inf", "nan", "1e", ".", "+", "1.5.5", "1,5", "1d5", "1f", "--1"})
    CHECK_FALSE(io::is_decimal(bad));
  CHECK(io::coordinate_problem("1e39").find("non-finite") != std::string::npos);  // beyond single precision
  CHECK(io::coordinate_problem("0x10").find("not a decimal") != std::string::npos);
  CHECK(io::coordinate_problem("3.5").empty());
}

TEST_CASE("text PLY: every record of any layout is checked", "[io]") {
  CHECK_NOTHROW(ply(kHead + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
  CHECK_THROWS_AS(ply(kHead + "0 0 0\n1 0 0\n0 1 0\n3 0 1\n"), IOError);            // short face line
  CHECK_THROWS_AS(ply(kHead + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"), IndexOutOfRange);  // index beyond vertices
  CHECK_THROWS_AS(ply(kHead + "0 0 0\n0x1 0 0\n0 1 0\n3 0 1 2\n"), InvalidInput);   // hexadecimal
  CHECK_THROWS_AS(ply(kHead + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 9\n"), IOError);        // a value too many
}

TEST_CASE("PLY layouts OpenMesh misreads are refused", "[io]") {
  std::string no_z = kHead;
  no_z.replace(no_z.find("property float z\n"), 17, "");
  CHECK_THROWS_AS(ply(no_z + "0 0\n1 0\n0 1\n3 0 1 2\n"), IOError);
  std::string twice = kHead;
  twice.replace(twice.find("property float z\n"), 17, "property float z\nproperty float z\n");
  CHECK_THROWS_AS(ply(twice + "0 0 0 0\n1 0 0 0\n0 1 0 0\n3 0 1 2\n"), IOError);
}

TEST_CASE("binary PLY: a list longer than the rest of the file is refused before reading", "[io]") {
  std::string b =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list int int vertex_indices\nend_header\n";
  b += std::string(36, '\0');                              // three vertices at the origin
  const char count[4] = {'\x00', '\x65', '\xcd', '\x1d'};  // 500,000,000
  b.append(count, 4);
  b += std::string(12, '\0');
  try {
    ply(b);
    FAIL("no error");
  } catch (const IOError& e) {
    CHECK(std::string(e.what()).find("declares a list of 500000000 entries") != std::string::npos);
  }
}

TEST_CASE("OFF counts: three integers on a line of their own", "[io]") {
  CHECK_NOTHROW(off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
  CHECK_THROWS_AS(off("OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), IOError);   // E missing
  CHECK_THROWS_AS(off("OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), IOError);  // on the keyword's line
}
