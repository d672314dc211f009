// Mesh I/O through OpenMesh: agreement with an independent PLY parser, round trips in every format,
// triangulation, and clear errors for bad files (missing, empty, garbage, truncated, lying headers).
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "helpers.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using jndmesh::Mesh;

namespace {

// A fresh, empty folder for one test.
fs::path scratch_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("jndmesh_cpp_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write_text(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Independent reader for the shared meshes' layout: binary little-endian PLY, float32 x y z,
// "list uchar int" faces (see shared/meshes/LICENSES.md).
void parse_binary_ply(const std::string& path, testing::V3& V, testing::F3& F) {
  const std::string bytes = read_bytes(path);
  const std::size_t end = bytes.find("end_header\n");
  REQUIRE(end != std::string::npos);
  std::istringstream header(bytes.substr(0, end));
  std::string line;
  long nv = -1, nf = -1;
  while (std::getline(header, line)) {
    std::istringstream ls(line);
    std::string k, name;
    long n = 0;
    if (ls >> k >> name >> n && k == "element") (name == "vertex" ? nv : nf) = n;
  }
  const char* p = bytes.data() + end + std::strlen("end_header\n");
  V.resize(nv, 3);
  for (long i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k, p += 4) {
      float x;
      std::memcpy(&x, p, 4);
      V(i, k) = x;
    }
  F.resize(nf, 3);
  for (long i = 0; i < nf; ++i) {
    REQUIRE(static_cast<unsigned char>(*p) == 3);
    ++p;
    for (int k = 0; k < 3; ++k, p += 4) std::memcpy(&F(i, k), p, 4);
  }
}

}  // namespace

TEST_CASE("reading a binary PLY agrees with an independent parser", "[io]") {
  for (const std::string name : {"sample", "bimba_2502.ply", "feline_49864.ply"}) {
    const std::string path = name == "sample" ? testing::sample_mesh() : testing::real_mesh(name);
    if (path.empty()) continue;
    testing::V3 V;
    testing::F3 F;
    parse_binary_ply(path, V, F);
    const Mesh m = jndmesh::read_mesh(path);
    CHECK(m.vertices() == V);
    CHECK(m.faces() == F);
  }
}

TEST_CASE("every format round-trips the geometry", "[io]") {
  const Mesh m = jndmesh::read_mesh(testing::sample_mesh());
  const fs::path dir = scratch_dir("roundtrip");
  for (const std::string ext : {".obj", ".off", ".ply", ".om"}) {
    for (const auto enc : {jndmesh::Encoding::Auto, jndmesh::Encoding::Ascii, jndmesh::Encoding::Binary}) {
      if ((ext == ".obj" && enc == jndmesh::Encoding::Binary) || (ext == ".om" && enc == jndmesh::Encoding::Ascii)) {
        CHECK_THROWS_AS(jndmesh::write_mesh(m, (dir / ("x" + ext)).string(), {enc}), jndmesh::IOError);
        continue;
      }
      const fs::path p = dir / ("spot_" + std::to_string(static_cast<int>(enc)) + ext);
      jndmesh::write_mesh(m, p.string(), {enc});
      const Mesh r = jndmesh::read_mesh(p.string());
      INFO(p);
      // The sample's coordinates are float32 values, which every format keeps exactly (spot has
      // x = -4.3e-19, which OpenMesh's own OBJ writer, printing 17 fixed decimals, wrote as 0).
      CHECK(r.vertices() == m.vertices());
      CHECK(r.faces() == m.faces());
    }
  }
  // STL stores a triangle soup; OpenMesh merges equal points on reading, so compare triangles by
  // their coordinates.
  for (const auto enc : {jndmesh::Encoding::Binary, jndmesh::Encoding::Ascii}) {
    const fs::path p = dir / (std::string("spot_") + (enc == jndmesh::Encoding::Binary ? "b" : "a") + ".stl");
    jndmesh::write_mesh(m, p.string(), {enc});
    const Mesh r = jndmesh::read_mesh(p.string());
    auto soup = [](const Mesh& x) {
      std::multiset<std::vector<double>> s;
      for (Eigen::Index f = 0; f < x.faces().rows(); ++f) {
        std::vector<double> t;
        for (int k = 0; k < 3; ++k)
          for (int c = 0; c < 3; ++c) t.push_back(x.vertices()(x.faces()(f, k), c));
        s.insert(t);
      }
      return s;
    };
    CHECK(r.n_faces() == m.n_faces());
    CHECK(soup(r) == soup(m));
  }
  fs::remove_all(dir);
}

TEST_CASE("OM keeps double precision, the text and PLY writers keep float32", "[io]") {
  testing::V3 V(4, 3);
  V << 0.1234567890123456789, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  testing::F3 F(4, 3);
  F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  const Mesh m(V, F);
  const fs::path dir = scratch_dir("precision");
  jndmesh::write_mesh(m, (dir / "t.om").string());
  CHECK(jndmesh::read_mesh((dir / "t.om").string()).vertices()(0, 0) == V(0, 0));
  for (const std::string ext : {".obj", ".off", ".ply"}) {
    jndmesh::write_mesh(m, (dir / ("t" + ext)).string());
    CHECK(jndmesh::read_mesh((dir / ("t" + ext)).string()).vertices()(0, 0) ==
          static_cast<double>(static_cast<float>(V(0, 0))));
  }
  fs::remove_all(dir);
}

TEST_CASE("polygons are fan-triangulated, or rejected on request", "[io]") {
  const fs::path dir = scratch_dir("poly");
  write_text(dir / "quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0.5 0\nf 1 2 3 4\nf 2 5 3\n");
  const Mesh m = jndmesh::read_mesh((dir / "quad.obj").string());
  REQUIRE(m.n_faces() == 3);
  testing::F3 expected(3, 3);
  expected << 0, 1, 2, 0, 2, 3, 1, 4, 2;
  CHECK(m.faces() == expected);
  CHECK_THROWS_WITH(jndmesh::read_mesh((dir / "quad.obj").string(), {false}),
                    Contains("face 0 has 4 vertices; only triangles are accepted"));
  write_text(dir / "pent.off", "OFF\n5 1 0\n0 0 0\n1 0 0\n1.5 1 0\n0.5 1.5 0\n-0.5 1 0\n5 0 1 2 3 4\n");
  CHECK(jndmesh::read_mesh((dir / "pent.off").string()).n_faces() == 3);
  fs::remove_all(dir);
}

TEST_CASE("bad files raise IOError or a validation error naming the file", "[io][validation]") {
  const fs::path dir = scratch_dir("bad");
  const std::string sample = read_bytes(testing::sample_mesh());
  auto path = [&](const std::string& name) { return (dir / name).string(); };

  CHECK_THROWS_MATCHES(jndmesh::read_mesh(path("missing.ply")), jndmesh::IOError,
                       Catch::Message("'" + path("missing.ply") + "': no such file"));
  CHECK_THROWS_WITH(jndmesh::read_mesh(dir.string()), Contains("is a directory"));
  write_text(dir / "empty.ply", "");
  CHECK_THROWS_WITH(jndmesh::read_mesh(path("empty.ply")), Contains("the file is empty"));
  write_text(dir / "mesh.xyz", "1 2 3\n");
  CHECK_THROWS_WITH(jndmesh::read_mesh(path("mesh.xyz")), Contains("unsupported file format '.xyz'"));
  write_text(dir / "garbage.ply", "this is not a mesh\n");
  CHECK_THROWS_WITH(jndmesh::read_mesh(path("garbage.ply")), Contains("not a valid PLY file"));
  write_text(dir / "garbage.obj", "this is not a mesh\n");
  CHECK_THROWS_AS(jndmesh::read_mesh(path("garbage.obj")), jndmesh::InvalidInput);  // no vertices

  // Truncated in the data, and inside the header (which once sent OpenMesh's reader into a loop).
  write_text(dir / "half.ply", sample.substr(0, sample.size() / 2));
  CHECK_THROWS_AS(jndmesh::read_mesh(path("half.ply")), jndmesh::IOError);
  write_text(dir / "cut_header.ply", sample.substr(0, 300));
  CHECK_THROWS_WITH(jndmesh::read_mesh(path("cut_header.ply")), Contains("not a valid PLY file"));
  write_text(dir / "orphan.ply", "ply\nformat ascii 1.0\nproperty float x\nelement vertex 0\nend_header\n");
  CHECK_THROWS_WITH(jndmesh::read_mesh(path("orphan.ply")), Contains("a property line before any element line"));
  write_text(dir / "no_end.ply", "ply\nformat ascii 1.0\nelement vertex 3\n");
  CHECK_THROWS_WITH(jndmesh::read_mesh(path("no_end.ply")), Contains("ends before 'end_header'"));

  // A header that claims two billion vertices must not make anything allocate them.
  write_text(dir / "liar.ply",
             "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\nproperty float x\nproperty float y\n"
             "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n");
  CHECK_THROWS_WITH(jndmesh::read_mesh(path("liar.ply")), Contains("truncated or corrupt"));
  write_text(dir / "liar.off", "OFF\n2000000000 1 0\n0 0 0\n");
  CHECK_THROWS_WITH(jndmesh::read_mesh(path("liar.off")), Contains("truncated or corrupt"));

  // Binary STL cut short; OM cut short.
  const Mesh m = jndmesh::read_mesh(testing::sample_mesh());
  jndmesh::write_mesh(m, path("full.stl"));
  write_text(dir / "cut.stl", read_bytes(path("full.stl")).substr(0, 1000));
  CHECK_THROWS_WITH(jndmesh::read_mesh(path("cut.stl")), Contains("truncated or corrupt"));
  jndmesh::write_mesh(m, path("full.om"));
  write_text(dir / "cut.om", read_bytes(path("full.om")).substr(0, 2000));
  CHECK_THROWS_AS(jndmesh::read_mesh(path("cut.om")), jndmesh::IOError);

  // Valid syntax, invalid mesh: the validation error keeps its type and gains the path.
  write_text(dir / "bad_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  CHECK_THROWS_MATCHES(
      jndmesh::read_mesh(path("bad_index.obj")), jndmesh::IndexOutOfRange,
      Catch::Message("'" + path("bad_index.obj") +
                     "': face 0 refers to vertex 8, but the mesh has 3 vertices (valid indices are 0..2)"));
  write_text(dir / "nan.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n");
  CHECK_THROWS_AS(jndmesh::read_mesh(path("nan.obj")), jndmesh::Error);
  fs::remove_all(dir);
}

TEST_CASE("writing is atomic: a failed write leaves nothing behind", "[io]") {
  const fs::path dir = scratch_dir("atomic");
  const Mesh m = testing::tetrahedron();
  CHECK_THROWS_WITH(jndmesh::write_mesh(m, (dir / "no" / "such" / "dir.ply").string()), Contains("does not exist"));
  CHECK_THROWS_WITH(jndmesh::write_mesh(m, (dir / "t.xyz").string()), Contains("unsupported file format"));
  CHECK(fs::is_empty(dir));
  // Overwriting an existing file replaces it whole; no temporary file remains.
  write_text(dir / "t.ply", "old contents");
  jndmesh::write_mesh(m, (dir / "t.ply").string());
  CHECK(jndmesh::read_mesh((dir / "t.ply").string()).n_faces() == 4);
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);
  fs::remove_all(dir);
}
