// Adaptive subdivision (paper §5.3, MODEL_NOTES §9): Phong tessellation by hand, conformity and the
// budget on the sample mesh.
#include <cmath>
#include <map>
#include <utility>

#include "helpers.hpp"

using jndmesh::Mesh;

TEST_CASE("Phong midpoint on a sphere: radius cos(t/2) (1 + alpha sin^2(t/2))", "[subdivision]") {
  const double t = 0.6;  // angle between the edge's endpoints
  const Eigen::Vector3d a(1, 0, 0), b(std::cos(t), std::sin(t), 0);
  for (const double alpha : {0.0, 0.5, 0.75, 1.0}) {
    const Eigen::Vector3d p = jndmesh::phong_midpoint(a, a, b, b, alpha);
    const double s2 = std::pow(std::sin(t / 2), 2);
    CHECK(p.norm() == Approx(std::cos(t / 2) * (1 + alpha * s2)).epsilon(1e-14));
    CHECK((p.normalized() - (a + b).normalized()).norm() < 1e-14);  // stays on the bisector
  }
  // Equal normals (a flat region): the midpoint stays on the edge whatever alpha.
  const Eigen::Vector3d n(0, 0, 1), c(2, 1, 0);
  CHECK((jndmesh::phong_midpoint(a, n, c, n, 0.75) - 0.5 * (a + c)).norm() < 1e-15);
}

TEST_CASE("refined sample mesh: every edge in two faces, budget kept, deterministic", "[subdivision]") {
  const Mesh m = jndmesh::read_mesh(testing::sample_mesh());
  jndmesh::SubdivisionOptions o;
  o.max_faces = 40000;
  const jndmesh::SubdivisionResult r = jndmesh::adaptive_subdivide(m, jndmesh::Scene{}, o);
  CHECK(r.budget_reached);
  CHECK(static_cast<std::size_t>(r.faces.rows()) <= o.max_faces);
  CHECK(r.faces.rows() > static_cast<Eigen::Index>(m.n_faces()));
  std::map<std::pair<int, int>, int> count;
  for (Eigen::Index f = 0; f < r.faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = r.faces(f, k), b = r.faces(f, (k + 1) % 3);
      ++count[{std::min(a, b), std::max(a, b)}];
    }
  bool all_two = true;
  for (const auto& [e, n] : count) all_two = all_two && n == 2;
  CHECK(all_two);                           // the sample mesh is closed: no crack, no T-junction
  const Mesh refined(r.vertices, r.faces);  // validates manifoldness and orientation
  CHECK(refined.statistics().n_boundary_edges == 0);
  jndmesh::set_num_threads(1);
  const jndmesh::SubdivisionResult again = jndmesh::adaptive_subdivide(m, jndmesh::Scene{}, o);
  jndmesh::set_num_threads(0);
  CHECK((again.vertices.array() == r.vertices.array()).all());
  CHECK((again.faces.array() == r.faces.array()).all());
  jndmesh::Scene flat;
  flat.shading = jndmesh::Shading::Flat;
  CHECK_THROWS_AS(jndmesh::adaptive_subdivide(m, flat, o), jndmesh::InvalidInput);
}
