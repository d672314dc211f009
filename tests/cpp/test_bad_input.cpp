// The bad-input matrix of issue #8 through the C++ API (tests/python/test_bad_input_matrix.py is its
// Python twin): each hostile mesh either works, with analyze / jnd / roughness / subdivision /
// simplification / rendering free of NaN, or raises a typed jndmesh::Error that says what is wrong.
// Hostile files raise IOError or InvalidInput naming the file.
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "helpers.hpp"

using namespace jndmesh;
using testing::F3;
using testing::V3;

namespace {

enum class Expect { Works, Error, Either };

struct Case {
  std::string name;
  V3 V;
  F3 F;
  Expect expect;
};

V3 rows(std::initializer_list<std::array<double, 3>> r) {
  V3 V(static_cast<Eigen::Index>(r.size()), 3);
  Eigen::Index i = 0;
  for (const auto& p : r) V.row(i++) << p[0], p[1], p[2];
  return V;
}
F3 tris(std::initializer_list<std::array<int, 3>> r) {
  F3 F(static_cast<Eigen::Index>(r.size()), 3);
  Eigen::Index i = 0;
  for (const auto& p : r) F.row(i++) << p[0], p[1], p[2];
  return F;
}
V3 stack(const V3& a, const V3& b) {
  V3 out(a.rows() + b.rows(), 3);
  out << a, b;
  return out;
}
F3 stack(const F3& a, const F3& b) {
  F3 out(a.rows() + b.rows(), 3);
  out << a, b;
  return out;
}

std::vector<Case> cases() {
  const V3 tv = rows({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
  const F3 tf = tris({{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
  std::vector<Case> c;
  c.push_back({"single triangle", rows({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}), tris({{0, 1, 2}}), Expect::Works});
  c.push_back({"unreferenced vertex", stack(tv, rows({{5, 5, 5}})), tf, Expect::Works});
  c.push_back({"isolated vertices only", tv, F3(0, 3), Expect::Error});
  c.push_back({"duplicate vertices", rows({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 0}, {2, 1, 0}, {2, 0, 1}}),
               tris({{0, 1, 2}, {3, 4, 5}}), Expect::Works});
  c.push_back({"zero-area face", rows({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {1, 1, 0}}),
               tris({{0, 1, 3}, {1, 2, 3}, {0, 2, 1}}), Expect::Either});
  c.push_back({"needle face", rows({{0, 0, 0}, {1, 0, 0}, {0.5, 1e-12, 0}, {0.5, 1, 0}}), tris({{0, 2, 1}, {0, 1, 3}}),
               Expect::Works});
  c.push_back({"open boundary", tv, tf.topRows(3), Expect::Works});
  V3 tv3 = tv.array() + 3.0;
  F3 tf4 = tf.array() + 4;
  c.push_back({"two components", stack(tv, tv3), stack(tf, tf4), Expect::Works});
  c.push_back({"huge coordinates", tv * 1e30, tf, Expect::Works});
  c.push_back({"tiny mesh", tv * 1e-9, tf, Expect::Works});
  c.push_back({"beyond 1e75", tv * 1e200, tf, Expect::Error});
  c.push_back({"beyond 1e75 (fourth powers overflow)", tv * 1e140, tf, Expect::Error});
  c.push_back({"empty", V3(0, 3), F3(0, 3), Expect::Error});
  V3 nan = tv, inf = tv;
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  inf(1, 1) = std::numeric_limits<double>::infinity();
  c.push_back({"NaN coordinate", nan, tf, Expect::Error});
  c.push_back({"inf coordinate", inf, tf, Expect::Error});
  c.push_back({"index out of range", tv, tris({{0, 1, 7}}), Expect::Error});
  c.push_back({"negative index", tv, tris({{0, 1, -1}}), Expect::Error});
  c.push_back({"repeated corner", tv, tris({{0, 1, 1}}), Expect::Error});
  c.push_back({"non-manifold edge", stack(tv, rows({{1, 1, 1}})), stack(tf, tris({{0, 1, 4}})), Expect::Error});
  c.push_back({"inconsistent winding", tv, tris({{0, 2, 1}, {1, 0, 3}}), Expect::Error});
  // A closed fan (the tetrahedron around vertex 0) meeting another fan at vertex 0: non-manifold vertex.
  c.push_back({"closed fan meets a fan", stack(tv, rows({{-1, -1, 0}, {-1, 0, -1}})), stack(tf, tris({{0, 4, 5}})),
               Expect::Error});
  // Two open fans meeting at boundary vertex 0 (a bow-tie): OpenMesh represents it; results finite.
  c.push_back({"bow-tie vertex", rows({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}}),
               tris({{0, 1, 2}, {0, 3, 4}}), Expect::Either});
  return c;
}

bool finite(const Eigen::VectorXd& x) { return x.allFinite(); }

void check_everything_finite(const Mesh& m, const std::string& name) {
  INFO(name);
  const Scene scene;
  const FaceAnalysis a = analyze(m, scene);
  CHECK(finite(a.contrast));
  CHECK(finite(a.regularity));
  for (const Shading sh : {Shading::Smooth, Shading::Flat}) {
    Scene s;
    s.shading = sh;
    JndOptions o;
    const JndResult fixed = jnd(m, s, nullptr, o);
    CHECK(finite(fixed.threshold));
    CHECK((fixed.threshold.array() > 0).all());
    o.lights = GrazingBandLights{8};
    const JndResult band = jnd(m, s, nullptr, o);
    CHECK(finite(band.threshold));
    CHECK((band.threshold.array() > 0).all());
    // The band's minimum is never above the threshold of no light at all: both saturate at 0.1 D.
    CHECK((band.threshold.array() <= 0.1 * m.bounding_box().diagonal() * (1 + 1e-12)).all());
  }
  CHECK(finite(roughness(m)));
  SubdivisionOptions so;
  so.max_faces = 200;
  const SubdivisionResult sub = adaptive_subdivide(m, scene, so);
  CHECK(sub.vertices.allFinite());
  CHECK(sub.faces.rows() >= m.faces().rows());
  RenderOptions ro;
  ro.width = 40, ro.height = 30;
  const RenderImage img = render(m, scene, ro);
  for (std::size_t p = 0; p < img.face.size(); ++p)
    if (img.face[p] >= 0) CHECK(std::isfinite(img.shading[p]));
  const JndResult j = jnd(m, scene);
  const SimplifyResult simp = simplify(m, j.threshold);
  CHECK(simp.vertices.allFinite());
}

std::string write_file(const std::string& name, const std::string& content) {
  const auto path = std::filesystem::temp_directory_path() / ("jndmesh_bad_" + name);
  std::ofstream(path, std::ios::binary) << content;
  return path.string();
}

}  // namespace

TEST_CASE("bad-input matrix: each mesh works with finite results or raises a typed error", "[robustness]") {
  for (const Case& c : cases()) {
    INFO(c.name);
    bool built = false;
    try {
      const Mesh m(c.V, c.F);
      built = true;
      CHECK(c.expect != Expect::Error);
      check_everything_finite(m, c.name);
    } catch (const InvalidInput& e) {
      CHECK(!built);
      CHECK(c.expect != Expect::Works);
      CHECK(std::string(e.what()).size() > 10);
    } catch (const IndexOutOfRange& e) {
      CHECK(!built);
      CHECK(c.expect != Expect::Works);
      CHECK(std::string(e.what()).find("face") != std::string::npos);
    }
  }
}

TEST_CASE("bad-input matrix: hostile files raise IOError or InvalidInput naming the file", "[robustness][io]") {
  const std::vector<std::pair<std::string, std::string>> files = {
      {"empty.ply", ""},
      {"truncated.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n"},
      {"billions.ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
       "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"},
      {"billions.off", "OFF\n3000000000 1 0\n0 0 0\n"},
      {"garbage.stl", std::string("\x00\x01garbage", 9)},
      {"wrong_format.obj", "ply\nformat ascii 1.0\n"},
      {"nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n"},
      {"out_of_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"},
      {"short.om", "OM"},
  };
  for (const auto& [name, content] : files) {
    INFO(name);
    const std::string path = write_file(name, content);
    try {
      (void)read_mesh(path);
      FAIL("read without an error");
    } catch (const IOError& e) {
      CHECK(std::string(e.what()).find(name) != std::string::npos);
    } catch (const InvalidInput& e) {
      CHECK(std::string(e.what()).find(name) != std::string::npos);
    } catch (const IndexOutOfRange& e) {
      CHECK(std::string(e.what()).find(name) != std::string::npos);
    }
    std::filesystem::remove(path);
  }
  CHECK_THROWS_AS(read_mesh("/nonexistent/dir/mesh.ply"), IOError);
}

TEST_CASE("bad-input matrix: quads and polygons are split into fans, or rejected on request", "[robustness][io]") {
  const std::string path =
      write_file("quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0\nf 1 2 3 4\nf 4 3 5\n");
  const Mesh m = read_mesh(path);
  CHECK(m.n_faces() == 3);  // (1 2 3), (1 3 4), (4 3 5)
  check_everything_finite(m, "quad mesh");
  ReadOptions strict;
  strict.triangulate = false;
  CHECK_THROWS_AS(read_mesh(path, strict), InvalidInput);
  std::filesystem::remove(path);
}
