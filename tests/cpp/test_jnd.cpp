// JND profile, reference search (MODEL_NOTES §7): the threshold brackets the tau crossing, saturation,
// determinism, cancellation.
#include <limits>

#include "helpers.hpp"

using namespace jndmesh;

TEST_CASE("jnd thresholds sit where the probability crosses tau", "[jnd]") {
  const Mesh m = read_mesh(testing::sample_mesh());
  const Scene s;
  const JndResult r = jnd(m, s);
  const FaceAnalysis base = analyze(m, s);
  const double D = m.bounding_box().diagonal();
  std::size_t checked = 0;
  for (Eigen::Index v = 0; v < r.threshold.size(); v += 37) {
    const Eigen::Vector3d n = m.vertex_normals().row(v).transpose();
    const double t = r.threshold[v];
    REQUIRE(t >= 1e-6 * D);
    REQUIRE(t <= 0.1 * D);
    if (r.saturated[v]) {
      CHECK(t == 0.1 * D);
      CHECK(displacement_probability(m, s, base, static_cast<std::int32_t>(v), n, t) < 0.95);
      continue;
    }
    std::int32_t face = -1;
    CHECK(displacement_probability(m, s, base, static_cast<std::int32_t>(v), n, t, {}, &face) >= 0.95);
    CHECK(face == r.deciding_face[v]);
    if (t > 1e-6 * D) CHECK(displacement_probability(m, s, base, static_cast<std::int32_t>(v), n, t * (1 - 1e-4)) < 0.95);
    ++checked;
  }
  CHECK(checked > 40);
}

TEST_CASE("jnd is deterministic across thread counts and can be cancelled", "[jnd]") {
  const Mesh m = read_mesh(testing::sample_mesh());
  set_num_threads(1);
  const JndResult a = jnd(m, Scene{});
  set_num_threads(2);
  const JndResult b = jnd(m, Scene{});
  set_num_threads(0);
  CHECK(a.threshold == b.threshold);
  CHECK(a.deciding_face == b.deciding_face);
  JndOptions stop;
  std::size_t calls = 0;
  stop.progress = [&](std::size_t, std::size_t) { return ++calls < 2; };
  CHECK_THROWS_AS(jnd(m, Scene{}, nullptr, stop), Cancelled);
  CHECK(calls == 2);
  JndOptions bad;
  bad.tau = 1.0;
  CHECK_THROWS_AS(jnd(m, Scene{}, nullptr, bad), InvalidInput);
  // A tolerance below what doubles can bisect to would never end: refused.
  JndOptions tiny;
  tiny.bisection_tolerance = 1e-16;
  CHECK_THROWS_WITH(jnd(m, Scene{}, nullptr, tiny), Catch::Matchers::Contains("bisection_tolerance"));
  // The grid: a cap beyond the diagonal (or infinite) and a first point that rounds to 0 (every doubling
  // would be 0, a scan that never ends) are refused.
  JndOptions far;
  far.scan_end = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(jnd(m, Scene{}, nullptr, far), Catch::Matchers::Contains("scan_end <= 1"));
  JndOptions underflow;
  underflow.scan_start = 5e-324;
  const RowMatrixX3d scaled = m.vertices() * 1e-3;
  const Mesh small(scaled, m.faces());
  for (const JndSearch search : {JndSearch::Fast, JndSearch::Reference}) {
    underflow.search = search;
    CHECK_THROWS_WITH(jnd(small, Scene{}, nullptr, underflow), Catch::Matchers::Contains("first scan point"));
  }
}

TEST_CASE("the fast search finds the reference's thresholds", "[jnd]") {
  const Mesh m = read_mesh(testing::sample_mesh());
  Scene flat;
  flat.shading = Shading::Flat;
  struct Setting {
    Scene scene;
    LightSet lights;
  };
  const Setting settings[] = {{Scene{}, std::monostate{}}, {Scene{}, GrazingBandLights{8}}, {flat, std::monostate{}},
                              {flat, GrazingBandLights{8}}};
  for (const Setting& s : settings) {
    JndOptions fast, reference;
    fast.lights = reference.lights = s.lights;
    reference.search = JndSearch::Reference;
    const JndResult a = jnd(m, s.scene, nullptr, fast), b = jnd(m, s.scene, nullptr, reference);
    CHECK(a.search == JndSearch::Fast);
    CHECK(b.search == JndSearch::Reference);
    CHECK(a.evaluations < b.evaluations);
    std::size_t off = 0;
    for (Eigen::Index v = 0; v < a.threshold.size(); ++v) {
      const double rel = std::fabs(a.threshold[v] / b.threshold[v] - 1.0);
      REQUIRE(rel <= 0.01);
      off += rel > 1e-6 ? 1 : 0;
      REQUIRE(a.saturated[v] == b.saturated[v]);
    }
    CHECK(off <= 3);
  }
}

TEST_CASE("jnd of listed vertices gives the whole profile's thresholds at them", "[jnd]") {
  const Mesh m = read_mesh(testing::sample_mesh());
  const auto nv = static_cast<std::int32_t>(m.n_vertices());
  for (const LightSet& lights : {LightSet{std::monostate{}}, LightSet{GrazingBandLights{8}}}) {
    for (const JndSearch search : {JndSearch::Fast, JndSearch::Reference}) {
      JndOptions all, some;
      all.lights = some.lights = lights;
      all.search = some.search = search;
      some.vertices = std::vector<std::int32_t>{nv - 1, 0, 917, 0, 2000};  // any order, repeats allowed
      const JndResult a = jnd(m, Scene{}, nullptr, all), b = jnd(m, Scene{}, nullptr, some);
      REQUIRE(b.threshold.size() == 5);
      for (std::size_t k = 0; k < 5; ++k) {
        const Eigen::Index v = (*some.vertices)[k], i = static_cast<Eigen::Index>(k);
        CHECK(b.threshold[i] == a.threshold[v]);
        CHECK(b.light_index[i] == a.light_index[v]);
        CHECK(b.deciding_face[i] == a.deciding_face[v]);
        CHECK(b.saturated[i] == a.saturated[v]);
      }
    }
  }
  JndOptions none;
  none.vertices = std::vector<std::int32_t>{};
  CHECK(jnd(m, Scene{}, nullptr, none).threshold.size() == 0);
  JndOptions bad;
  bad.vertices = std::vector<std::int32_t>{3, nv};
  CHECK_THROWS_WITH(jnd(m, Scene{}, nullptr, bad), Catch::Matchers::Contains("vertices[1]"));
  bad.vertices = std::vector<std::int32_t>{-1};
  CHECK_THROWS_AS(jnd(m, Scene{}, nullptr, bad), InvalidInput);
}

TEST_CASE("jnd along several direction fields at once equals one call per field", "[jnd]") {
  const Mesh m = read_mesh(testing::sample_mesh());
  const Eigen::Index nv = static_cast<Eigen::Index>(m.n_vertices());
  RowMatrixX3d random(nv, 3), inward = -m.vertex_normals();
  std::uint32_t state = 12345u;  // a small LCG: the directions only need to differ per vertex
  for (Eigen::Index i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) {
      state = state * 1664525u + 1013904223u;
      random(i, k) = static_cast<double>(state >> 8) / 16777216.0 - 0.5;
    }
  random.row(7).setZero();  // a zero direction: saturated in every call
  Scene flat;
  flat.shading = Shading::Flat;
  struct Setting {
    Scene scene;
    LightSet lights;
  };
  for (const Setting& s : {Setting{Scene{}, GrazingBandLights{8}}, Setting{Scene{}, HemisphereLights{8}},
                           Setting{Scene{}, std::monostate{}}, Setting{flat, GrazingBandLights{4}}}) {
    JndOptions o;
    o.lights = s.lights;
    if (std::holds_alternative<HemisphereLights>(s.lights)) o.vertices = std::vector<std::int32_t>{0, 7, 11, 400, 2501, 11};
    const std::vector<const RowMatrixX3d*> fields = {&random, nullptr, &inward, &random};
    const std::vector<JndResult> many = jnd_many(m, s.scene, fields, o);
    REQUIRE(many.size() == fields.size());
    for (std::size_t d = 0; d < fields.size(); ++d) {
      const JndResult one = jnd(m, s.scene, fields[d], o);
      CHECK(many[d].threshold == one.threshold);
      CHECK(many[d].light_index == one.light_index);
      CHECK(many[d].deciding_face == one.deciding_face);
      CHECK(many[d].saturated == one.saturated);
      CHECK(many[d].decided_by_dark_face == one.decided_by_dark_face);
    }
    CHECK(many[0].threshold != many[1].threshold);
  }
  CHECK_THROWS_AS(jnd_many(m, Scene{}, {}, JndOptions{}), InvalidInput);
}
