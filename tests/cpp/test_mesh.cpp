// Mesh construction, normals (MODEL_NOTES §1), bounding box, neighbourhoods, validation, determinism.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <vector>

#include "helpers.hpp"

using jndmesh::Mesh;
using testing::F3;
using testing::V3;

TEST_CASE("tetrahedron: normals, areas, bounding box and statistics by hand", "[mesh]") {
  const Mesh m = testing::tetrahedron();
  REQUIRE(m.n_vertices() == 4);
  REQUIRE(m.n_faces() == 4);
  // Faces on the coordinate planes point outward along -z, -y, -x; the slanted one along (1,1,1)/sqrt3.
  const auto fn = m.face_normals();
  CHECK((fn.row(0) - Eigen::RowVector3d(0, 0, -1)).norm() < 1e-15);
  CHECK((fn.row(1) - Eigen::RowVector3d(0, -1, 0)).norm() < 1e-15);
  CHECK((fn.row(2) - Eigen::RowVector3d(-1, 0, 0)).norm() < 1e-15);
  CHECK((fn.row(3) - Eigen::RowVector3d(1, 1, 1) / std::sqrt(3.0)).norm() < 1e-15);
  CHECK(m.face_areas()[0] == Approx(0.5).epsilon(1e-15));
  CHECK(m.face_areas()[3] == Approx(std::sqrt(3.0) / 2).epsilon(1e-15));
  // Vertex 0 touches the three axis faces, of equal area: its normal is -(1,1,1)/sqrt3.
  CHECK((m.vertex_normals().row(0) + Eigen::RowVector3d(1, 1, 1) / std::sqrt(3.0)).norm() < 1e-15);
  // Vertex 1 touches faces 0 (-z, area 1/2), 1 (-y, area 1/2) and 3 ((1,1,1)/sqrt3, area sqrt3/2):
  // the area-weighted sum of unit normals is (1/2)(0,0,-1) + (1/2)(0,-1,0) + (1/2)(1,1,1) = (1/2)(1,0,0).
  CHECK((m.vertex_normals().row(1) - Eigen::RowVector3d(1, 0, 0)).norm() < 1e-15);
  CHECK(m.bounding_box().min == Eigen::Vector3d(0, 0, 0));
  CHECK(m.bounding_box().max == Eigen::Vector3d(1, 1, 1));
  CHECK(m.bounding_box().diagonal() == Approx(std::sqrt(3.0)));
  const auto s = m.statistics();
  CHECK(s.n_edges == 6);
  CHECK(s.n_boundary_edges == 0);
  CHECK(s.euler_characteristic == 2);
  CHECK(s.surface_area == Approx(1.5 + std::sqrt(3.0) / 2));
  CHECK(s.min_edge_length == Approx(1.0));
  CHECK(s.max_edge_length == Approx(std::sqrt(2.0)));
}

TEST_CASE("vertex normals weigh faces by area, unlike the mean of unit normals", "[mesh][normals]") {
  // Two faces at vertex 0: a large one in the plane z = 0 and a small one in the plane x = 0.
  V3 V(5, 3);
  V << 0, 0, 0, 4, 0, 0, 0, 4, 0, 0, 0.5, 0, 0, 0, 0.5;
  F3 F(2, 3);
  F << 0, 1, 2, 0, 3, 4;
  const Mesh m(V, F);
  // Cross products: (0,0,16) and (0.25,0,0); normalized sum.
  const Eigen::RowVector3d expected = Eigen::RowVector3d(0.25, 0, 16).normalized();
  CHECK((m.vertex_normals().row(0) - expected).norm() < 1e-15);
  const Eigen::RowVector3d mean_of_units = Eigen::RowVector3d(1, 0, 1).normalized();
  CHECK((m.vertex_normals().row(0) - mean_of_units).norm() > 0.5);
}

TEST_CASE("a plane has normal +z everywhere and zero-area faces contribute nothing", "[mesh][normals]") {
  const Mesh m = testing::plane_grid(6);
  for (Eigen::Index v = 0; v < m.vertex_normals().rows(); ++v)
    CHECK((m.vertex_normals().row(v) - Eigen::RowVector3d(0, 0, 1)).norm() < 1e-15);

  // A collinear (zero-area) triangle hanging off a single face; vertex 4 belongs only to it.
  V3 V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0, 3, 0, 0;
  F3 F(2, 3);
  F << 0, 1, 2, 1, 3, 4;
  const Mesh d(V, F);
  CHECK(d.face_areas()[1] == 0.0);
  CHECK(d.face_normals().row(1).norm() == 0.0);
  CHECK(d.vertex_normals().row(4).norm() == 0.0);  // only a degenerate face: zero, not NaN
  CHECK((d.vertex_normals().row(1) - Eigen::RowVector3d(0, 0, 1)).norm() < 1e-15);
  CHECK(d.statistics().n_zero_area_faces == 1);
  CHECK(d.vertex_normals().allFinite());
  CHECK(d.face_normals().allFinite());
}

TEST_CASE("unreferenced vertices are kept, with a zero normal", "[mesh]") {
  V3 V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5;
  F3 F(1, 3);
  F << 0, 1, 2;
  const Mesh m(V, F);
  CHECK(m.n_vertices() == 4);
  CHECK(m.vertex_normals().row(3).norm() == 0.0);
  CHECK(m.vertex_faces()[3].empty());
  CHECK(m.statistics().n_unreferenced_vertices == 1);
  CHECK(m.bounding_box().max == Eigen::Vector3d(5, 5, 5));  // the box covers every vertex
  CHECK(m.statistics().n_boundary_edges == 3);
}

namespace {
// Unit sphere: an octahedron subdivided `levels` times (1-to-4), points projected on the sphere.
Mesh octasphere(int levels) {
  std::vector<Eigen::Vector3d> pts = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<std::array<int, 3>> tris = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                          {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      pts.push_back((pts[static_cast<std::size_t>(a)] + pts[static_cast<std::size_t>(b)]).normalized());
      return mid[key] = static_cast<int>(pts.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& t : tris) {
      const int ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      next.push_back({t[0], ab, ca});
      next.push_back({ab, t[1], bc});
      next.push_back({ca, bc, t[2]});
      next.push_back({ab, bc, ca});
    }
    tris = next;
  }
  V3 V(static_cast<Eigen::Index>(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) V.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
  F3 F(static_cast<Eigen::Index>(tris.size()), 3);
  for (std::size_t i = 0; i < tris.size(); ++i)
    F.row(static_cast<Eigen::Index>(i)) << tris[i][0], tris[i][1], tris[i][2];
  return Mesh(V, F);
}

// Largest angle between a vertex normal and the true (radial) normal of the unit sphere.
double worst_normal_angle(const Mesh& m) {
  double worst = 0.0;
  for (Eigen::Index v = 0; v < m.vertices().rows(); ++v)
    worst = std::max(worst, std::acos(std::min(1.0, m.vertex_normals().row(v).dot(m.vertices().row(v)))));
  return worst;
}
}  // namespace

TEST_CASE("sphere: vertex normals converge to the radial direction", "[mesh][normals]") {
  // Level 1 is symmetric about every vertex: normals are radial to rounding. Beyond it, the rings of
  // the new vertices are irregular and the error falls like the edge length (halves per level).
  CHECK(worst_normal_angle(octasphere(1)) < 1e-7);
  const double e4 = worst_normal_angle(octasphere(4)), e5 = worst_normal_angle(octasphere(5));
  CHECK(e4 < 0.03);
  CHECK(e5 < 0.015);
  CHECK(e5 / e4 == Approx(0.5).margin(0.05));
  CHECK(octasphere(3).statistics().euler_characteristic == 2);
}

namespace {
// Brute-force neighbourhoods from the face list alone.
void check_neighborhoods_brute_force(const Mesh& m) {
  const auto& F = m.faces();
  const std::size_t nv = m.n_vertices();
  std::vector<std::set<int>> vf(nv), vv(nv);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      vf[static_cast<std::size_t>(F(f, k))].insert(static_cast<int>(f));
      for (int j = 0; j < 3; ++j)
        if (j != k) vv[static_cast<std::size_t>(F(f, k))].insert(F(f, j));
    }
  for (std::size_t v = 0; v < nv; ++v) {
    const auto row = m.vertex_faces()[v];
    REQUIRE(std::vector<int>(row.begin(), row.end()) == std::vector<int>(vf[v].begin(), vf[v].end()));
    const auto nrow = m.vertex_neighbors()[v];
    REQUIRE(std::vector<int>(nrow.begin(), nrow.end()) == std::vector<int>(vv[v].begin(), vv[v].end()));
    std::set<int> two(vf[v].begin(), vf[v].end());
    for (const int w : vv[v])
      two.insert(vf[static_cast<std::size_t>(w)].begin(), vf[static_cast<std::size_t>(w)].end());
    const auto trow = m.two_ring_faces()[v];
    REQUIRE(std::vector<int>(trow.begin(), trow.end()) == std::vector<int>(two.begin(), two.end()));
  }
  std::map<std::pair<int, int>, int> directed;  // directed edge -> face
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) directed[{F(f, k), F(f, (k + 1) % 3)}] = static_cast<int>(f);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const auto it = directed.find({F(f, (k + 1) % 3), F(f, k)});
      REQUIRE(m.face_adjacency()(f, k) == (it == directed.end() ? -1 : it->second));
    }
}
}  // namespace

TEST_CASE("neighbourhoods match a brute-force computation", "[mesh][adjacency]") {
  SECTION("sample mesh (closed)") { check_neighborhoods_brute_force(jndmesh::read_mesh(testing::sample_mesh())); }
  SECTION("plane grid (open)") {
    const Mesh m = testing::plane_grid(5);
    check_neighborhoods_brute_force(m);
    CHECK(m.statistics().n_boundary_edges == 20);
  }
  SECTION("real open scan with unreferenced vertices") {
    const std::string p = testing::real_mesh("bunny_35947.ply");
    if (p.empty()) return;
    const Mesh m = jndmesh::read_mesh(p);
    check_neighborhoods_brute_force(m);
    const auto s = m.statistics();
    CHECK(s.n_boundary_edges == 223);
    CHECK(s.n_unreferenced_vertices == 1113);
  }
}

TEST_CASE("every input layout and scalar type gives the same mesh", "[mesh][layout]") {
  const Mesh ref = jndmesh::read_mesh(testing::sample_mesh());
  const V3 V = ref.vertices();
  const F3 F = ref.faces();
  const Eigen::MatrixXd Vcol = V;              // column-major
  const Eigen::MatrixXf Vf = V.cast<float>();  // float32 (exact: data are float32)
  const Eigen::Matrix<std::uint32_t, Eigen::Dynamic, 3> Fu = F.cast<std::uint32_t>();
  const Eigen::Matrix<std::int64_t, Eigen::Dynamic, 3, Eigen::RowMajor> Fl = F.cast<std::int64_t>();
  for (const Mesh& m : {Mesh(Vcol, F), Mesh(Vf, Fu), Mesh(V, Fl)}) {
    CHECK(m.vertices() == ref.vertices());
    CHECK(m.faces() == ref.faces());
    CHECK(m.vertex_normals() == ref.vertex_normals());
  }
}

TEST_CASE("invalid input throws a typed, precise error", "[mesh][validation]") {
  V3 V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  F3 F(1, 3);
  F << 0, 1, 2;
  using Catch::Matchers::Contains;

  SECTION("empty") {
    CHECK_THROWS_MATCHES(Mesh(V3(0, 3), F), jndmesh::InvalidInput, Catch::Message("empty mesh: vertices has no rows"));
    CHECK_THROWS_MATCHES(Mesh(V, F3(0, 3)), jndmesh::InvalidInput, Catch::Message("empty mesh: faces has no rows"));
  }
  SECTION("shapes and types") {
    CHECK_THROWS_WITH(Mesh(Eigen::MatrixXd::Zero(4, 2).eval(), F),
                      Contains("vertices must have shape (N, 3), got (4, 2)"));
    CHECK_THROWS_WITH(Mesh(V, Eigen::MatrixXi::Zero(1, 4).eval()), Contains("faces must have shape (M, 3)"));
    CHECK_THROWS_WITH(Mesh(V.cast<int>().eval(), F), Contains("vertices must be float32 or float64, got int32"));
    CHECK_THROWS_WITH(Mesh(V, F.cast<double>().eval()), Contains("faces must be an integer array, got float64"));
  }
  SECTION("non-finite coordinates name the vertex") {
    V3 bad = V;
    bad(2, 1) = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_MATCHES(Mesh(bad, F), jndmesh::InvalidInput,
                         Catch::Message("vertex 2 has a non-finite coordinate (0, nan, 0)"));
    bad(2, 1) = std::numeric_limits<double>::infinity();
    CHECK_THROWS_AS(Mesh(bad, F), jndmesh::InvalidInput);
  }
  SECTION("indices out of range, before and after narrowing") {
    F3 bad = F;
    bad(0, 2) = 4;
    CHECK_THROWS_MATCHES(
        Mesh(V, bad), jndmesh::IndexOutOfRange,
        Catch::Message("face 0 refers to vertex 4, but the mesh has 4 vertices (valid indices are 0..3)"));
    bad(0, 2) = -1;
    CHECK_THROWS_AS(Mesh(V, bad), jndmesh::IndexOutOfRange);
    // 2^32 + 1 narrows to 1, a valid index: it must be rejected on its 64-bit value.
    Eigen::Matrix<std::int64_t, 1, 3, Eigen::RowMajor> wide;
    wide << 0, (std::int64_t{1} << 32) + 1, 2;
    CHECK_THROWS_WITH(Mesh(V, wide), Contains("refers to vertex 4294967297"));
    Eigen::Matrix<std::uint64_t, 1, 3, Eigen::RowMajor> huge;
    huge << 0, (std::uint64_t{1} << 63) + 5, 2;
    CHECK_THROWS_WITH(Mesh(V, huge), Contains("index above 2^63 - 1"));
  }
  SECTION("degenerate and non-manifold topology") {
    F3 rep(1, 3);
    rep << 0, 1, 1;
    CHECK_THROWS_WITH(Mesh(V, rep), Contains("face 0 (0, 1, 1) repeats a vertex"));
    F3 three(3, 3);  // edge 0-1 shared by three faces
    three << 0, 1, 2, 1, 0, 3, 0, 1, 3;
    CHECK_THROWS_WITH(Mesh(V, three), Contains("in the same direction"));
    F3 flipped(2, 3);  // two faces using 0 -> 1
    flipped << 0, 1, 2, 0, 1, 3;
    CHECK_THROWS_AS(Mesh(V, flipped), jndmesh::InvalidInput);
    // Two closed tetrahedra sharing only vertex 0: two closed fans at one vertex.
    V3 W(7, 3);
    W << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 0, 0, -1, 0, 0, 0, -1;
    F3 bowtie(8, 3);
    bowtie << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 0, 5, 4, 0, 4, 6, 0, 6, 5, 4, 5, 6;
    CHECK_THROWS_WITH(Mesh(W, bowtie), Contains("non-manifold"));
  }
}

TEST_CASE("results are bit-identical for 1 and 2 threads", "[mesh][determinism]") {
  const std::string p = testing::real_mesh("bimba_8857.ply");
  if (p.empty()) return;
  jndmesh::set_num_threads(1);
  const Mesh a = jndmesh::read_mesh(p);
  jndmesh::set_num_threads(2);
  const Mesh b = jndmesh::read_mesh(p);
  jndmesh::set_num_threads(0);
  CHECK(a.vertex_normals() == b.vertex_normals());
  CHECK(a.face_normals() == b.face_normals());
  CHECK(a.face_areas() == b.face_areas());
  CHECK(a.two_ring_faces().indices == b.two_ring_faces().indices);
  CHECK(a.two_ring_faces().offsets == b.two_ring_faces().offsets);
  CHECK(a.face_adjacency() == b.face_adjacency());
  CHECK_THROWS_AS(jndmesh::set_num_threads(-1), jndmesh::InvalidInput);
}

TEST_CASE("the mesh exposes OpenMesh's storage and topology", "[mesh][openmesh]") {
  const Mesh m = testing::tetrahedron();
  const auto& om = m.openmesh();
  CHECK(om.n_vertices() == 4);
  CHECK(om.n_faces() == 4);
  CHECK(om.n_edges() == 6);
  // The views are OpenMesh's own arrays, not copies.
  CHECK(m.vertices().data() == om.points()->data());
  CHECK(m.vertex_normals().data() == om.vertex_normals()->data());
  // Same triangles with the same orientation (OpenMesh may start each face's cycle elsewhere).
  for (const auto fh : om.faces()) {
    std::vector<int> cyc;
    for (const auto vh : om.fv_range(fh)) cyc.push_back(vh.idx());
    REQUIRE(cyc.size() == 3);
    const auto f = m.faces().row(fh.idx());
    const auto start = std::find(cyc.begin(), cyc.end(), f(0)) - cyc.begin();
    REQUIRE(start < 3);
    for (int k = 0; k < 3; ++k) CHECK(cyc[static_cast<std::size_t>((start + k) % 3)] == f(k));
  }
}
