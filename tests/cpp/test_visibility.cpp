// The visibility of a distortion (Eqs. 18-19, MODEL_NOTES §9) in C++, and the settings' checks.
#include <cmath>

#include "helpers.hpp"

using namespace jndmesh;

TEST_CASE("visibility: theta is the displacement over the JND along it, S their Minkowski mean", "[visibility]") {
  const Mesh m = read_mesh(testing::sample_mesh());
  const Scene s;
  const auto V = m.vertices();
  const auto N = m.vertex_normals();
  // Every tenth vertex moved along its normal by half its JND: theta = 0.5 there, 0 elsewhere.
  const JndResult along_normals = jnd(m, s);
  RowMatrixX3d displaced = V;
  std::size_t moved = 0;
  for (Eigen::Index i = 0; i < V.rows(); i += 10, ++moved)
    displaced.row(i) += 0.5 * along_normals.threshold[i] * N.row(i);
  const Visibility v = visibility(m, displaced, s);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    if (i % 10 == 0) {
      CHECK(v.theta[i] == Approx(0.5).epsilon(1e-9));
      CHECK(v.threshold[i] == Approx(along_normals.threshold[i]).epsilon(1e-12));
    } else {
      CHECK(v.theta[i] == 0.0);
    }
  }
  // S = 0.5 sqrt(moved / N) for p = 2.
  CHECK(v.score == Approx(0.5 * std::sqrt(double(moved) / double(V.rows()))).epsilon(1e-9));
  CHECK_FALSE(v.visible());
  CHECK(visibility(m, V, s).score == 0.0);  // nothing moved
}

TEST_CASE("minkowski_score is exact, scale-safe and refuses what is no mean", "[visibility]") {
  Eigen::VectorXd theta(4);
  theta << 0.0, 1.0, 2.0, 2.0;
  CHECK(minkowski_score(theta, 2.0) == Approx(1.5).epsilon(1e-15));  // sqrt((0 + 1 + 4 + 4) / 4)
  CHECK(minkowski_score(theta, 1.0) == Approx(1.25).epsilon(1e-15));
  CHECK(minkowski_score(1e200 * theta, 2.0) == Approx(1.5e200).epsilon(1e-12));  // squares would overflow
  CHECK(minkowski_score(theta, 1e6) == Approx(2.0 * std::pow(0.5, 1e-6)).epsilon(1e-12));
  CHECK_THROWS_AS(minkowski_score(theta, 0.5), InvalidInput);
  Eigen::VectorXd bad = theta;
  bad[1] = std::nan("");
  CHECK_THROWS_AS(minkowski_score(bad, 2.0), InvalidInput);
}

TEST_CASE("JndSettings are checked once, by validate", "[settings]") {
  CHECK_NOTHROW(validate(JndSettings{}));
  JndSettings s;
  s.tau = 1.0;
  CHECK_THROWS_AS(validate(s), InvalidInput);
  s = {};
  s.scan_end = 2.0;
  CHECK_THROWS_AS(validate(s), InvalidInput);
  s = {};
  s.lights = HemisphereLights{kMaxLights + 1};
  CHECK_THROWS_AS(validate(s), InvalidInput);
  s.lights = GrazingBandLights{64, 0.80, 0.85, 3};  // refine must be even
  CHECK_THROWS_AS(validate(s), InvalidInput);
}
