// The [WTM12] roughness (MODEL_NOTES §9): analytic cases (a plane, an octahedron), the clamped weights
// by hand, and determinism across thread counts.
#include <cmath>

#include "helpers.hpp"

using jndmesh::Mesh;
using testing::F3;
using testing::V3;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST_CASE("plane: flat inside and along straight edges, pi/2 at the corners", "[roughness]") {
  const Mesh m = testing::plane_grid(6);
  const Eigen::VectorXd K = jndmesh::angle_deficit(m);
  const Eigen::VectorXd lr = jndmesh::roughness(m);
  const auto V = m.vertices();
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const bool corner = (V(i, 0) == 0 || V(i, 0) == 6) && (V(i, 1) == 0 || V(i, 1) == 6);
    CHECK(K[i] == Approx(corner ? kPi / 2 : 0.0).margin(1e-12));
    // Two rings away from every corner, all neighbours are flat too.
    const bool far = std::min(V(i, 0), 6 - V(i, 0)) + std::min(V(i, 1), 6 - V(i, 1)) >= 3;
    if (far) CHECK(lr[i] == Approx(0.0).margin(1e-12));
  }
}

TEST_CASE("octahedron: four equilateral corners, equal deficits 2 pi - 4 pi/3, zero roughness", "[roughness]") {
  V3 V(6, 3);
  V << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  F3 F(8, 3);
  F << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
  const Mesh m(V, F);
  const Eigen::VectorXd K = jndmesh::angle_deficit(m);
  for (Eigen::Index i = 0; i < 6; ++i) CHECK(K[i] == Approx(2 * kPi / 3).epsilon(1e-14));
  CHECK(jndmesh::roughness(m).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("tetrahedron by hand: right angles clamp to the lower half-weight", "[roughness]") {
  // Corner 0 of the unit simplex has three right angles (deficit 2 pi - 3 pi / 2 = pi / 2); the others
  // two angles of pi/4 and one of pi/3 (deficit 2 pi - pi / 2 - pi / 3 = 7 pi / 6).
  const Mesh m = testing::tetrahedron();
  const Eigen::VectorXd K = jndmesh::angle_deficit(m);
  CHECK(K[0] == Approx(kPi / 2).epsilon(1e-14));
  for (int i = 1; i < 4; ++i) CHECK(K[i] == Approx(7 * kPi / 6).epsilon(1e-14));
  // Vertex 0: each edge 0-j is opposite a pi/4 angle in both its faces: w = 2 (cot(pi/4) / 2) = 1,
  // so the weighted mean is 7 pi / 6 and lr = 7 pi / 6 - pi / 2 = 2 pi / 3.
  // Vertex 1: edge 1-0 opposite pi/4 twice (w = 1); edges 1-2 and 1-3 opposite a right angle (half
  // weight clamped to 0.001) and pi/3 (cot / 2 = 1 / (2 sqrt 3)).
  const double h = 0.5 / std::sqrt(3.0), w12 = 0.001 + h;
  const double mean1 = (1.0 * kPi / 2 + 2 * w12 * 7 * kPi / 6) / (1.0 + 2 * w12);
  const Eigen::VectorXd lr = jndmesh::roughness(m);
  CHECK(lr[0] == Approx(2 * kPi / 3).epsilon(1e-13));
  CHECK(lr[1] == Approx(std::fabs(7 * kPi / 6 - mean1)).epsilon(1e-13));
  jndmesh::RoughnessParameters wide{1e-9, 1e9};
  const double mean1_wide = (1.0 * kPi / 2 + 2 * (1e-9 + h) * 7 * kPi / 6) / (1.0 + 2 * (1e-9 + h));
  CHECK(jndmesh::roughness(m, wide)[1] == Approx(std::fabs(7 * kPi / 6 - mean1_wide)).epsilon(1e-12));
  CHECK_THROWS_AS(jndmesh::roughness(m, jndmesh::RoughnessParameters{0.0, 1.0}), jndmesh::InvalidInput);
}

TEST_CASE("roughness of a real mesh: finite, deterministic across thread counts", "[roughness]") {
  const Mesh m = jndmesh::read_mesh(testing::sample_mesh());
  jndmesh::set_num_threads(1);
  const Eigen::VectorXd a = jndmesh::roughness(m);
  jndmesh::set_num_threads(2);
  const Eigen::VectorXd b = jndmesh::roughness(m);
  jndmesh::set_num_threads(0);
  CHECK(a.allFinite());
  CHECK(a.minCoeff() >= 0);
  CHECK((a.array() == b.array()).all());
}
