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
    if (t > 1e-6 * D)
      CHECK(displacement_probability(m, s, base, static_cast<std::int32_t>(v), n, t * (1 - 1e-4)) < 0.95);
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
  const Setting settings[] = {{Scene{}, std::monostate{}},
                              {Scene{}, GrazingBandLights{8}},
                              {flat, std::monostate{}},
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
    // A handful one bisection step (1e-4) apart, where p meets tau within rounding: 5 of 2,930 under 8
    // band lights (their phi_max from the two-ring, with refinement), 0 to 2 elsewhere.
    CHECK(off <= 6);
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
      some.vertices = std::vector<std::int64_t>{nv - 1, 0, 917, 0, 2000};  // any order, repeats allowed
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
  none.vertices = std::vector<std::int64_t>{};
  CHECK(jnd(m, Scene{}, nullptr, none).threshold.size() == 0);
  JndOptions bad;
  bad.vertices = std::vector<std::int64_t>{3, nv};
  CHECK_THROWS_WITH(jnd(m, Scene{}, nullptr, bad), Catch::Matchers::Contains("vertices[1]"));
  bad.vertices = std::vector<std::int64_t>{-1};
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
  random.row(7) *= 1e-300;  // a row whose squared norm underflows: scaled, then normalized like the others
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
    if (std::holds_alternative<HemisphereLights>(s.lights))
      o.vertices = std::vector<std::int64_t>{0, 7, 11, 400, 2501, 11};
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

TEST_CASE("light sets are odd in the normal, their band keeps the two-ring lit, refinement rotates the best light",
          "[jnd]") {
  const Mesh m = read_mesh(testing::sample_mesh());
  const auto VN = m.vertex_normals();
  const auto& F = m.faces();
  for (const std::int32_t v : {0, 17, 1200, 2901}) {
    const Eigen::Vector3d n = VN.row(v).transpose();
    const double a = band_reference_angle(m, v);
    const std::vector<Eigen::Vector3d> up = light_directions(GrazingBandLights{}, n, a),
                                       down = light_directions(GrazingBandLights{}, -n, a);
    REQUIRE(up.size() == 64);
    for (std::size_t i = 0; i < up.size(); ++i) {
      CHECK(down[i] == -up[i]);  // exactly: a reversed winding gets the same thresholds
      for (const std::int32_t g : m.two_ring_faces()[static_cast<std::size_t>(v)])
        for (int k = 0; k < 3; ++k) CHECK(VN.row(F(g, k)).dot(up[i]) > 0.0);  // no terminator in the two-ring
    }
    const std::vector<Eigen::Vector3d> r = refinement_directions(n, up[5], 64, 8),
                                       rd = refinement_directions(-n, -up[5], 64, 8);
    REQUIRE(r.size() == 8);
    for (std::size_t i = 0; i < r.size(); ++i) {
      CHECK(r[i].dot(n) == Approx(up[5].dot(n)).margin(1e-12));  // the same polar angle
      CHECK(r[i].norm() == Approx(1.0).margin(1e-12));
      CHECK((rd[i] + r[i]).norm() < 1e-15);
    }
    // Azimuth offsets +-1..4 steps of 2 pi / (64 * 8), in the order 1, -1, 2, -2, ...
    const Eigen::Vector3d p0 = (up[5] - up[5].dot(n) * n).normalized();
    for (int j = 0; j < 4; ++j)
      for (int s = 0; s < 2; ++s) {
        const Eigen::Vector3d p = (r[static_cast<std::size_t>(2 * j + s)] - r[2 * j + s].dot(n) * n).normalized();
        CHECK(std::acos(std::clamp(p.dot(p0), -1.0, 1.0)) == Approx((j + 1) * 2 * M_PI / 512).epsilon(1e-9));
      }
  }
}

TEST_CASE("band_axis: the normal where its band holds, else the smallest cone's axis, odd in the winding", "[jnd]") {
  const Mesh m = read_mesh(testing::sample_mesh());
  Eigen::Matrix<std::int32_t, Eigen::Dynamic, 3, Eigen::RowMajor> flipped = m.faces();
  flipped.col(1).swap(flipped.col(2));
  const Mesh back(m.vertices(), flipped);
  const auto VN = m.vertex_normals();
  const auto& F = m.faces();
  int empty = 0;
  for (std::int32_t v = 0; v < static_cast<std::int32_t>(m.n_vertices()); ++v) {
    const BandAxis b = band_axis(m, v), r = band_axis(back, v);
    const Eigen::Vector3d n = VN.row(v).transpose();
    CHECK((r.axis + b.axis).norm() == 0.0);  // exactly: a reversed winding negates the axis
    CHECK(r.reference_angle == b.reference_angle);
    const double a = band_reference_angle(m, v);
    if (a < M_PI / 2) {
      CHECK(b.axis == n);
      CHECK(b.reference_angle == a);
      continue;
    }
    ++empty;  // spot's 36 vertices whose two-ring normals spread past a right angle: each has a cone below it
    REQUIRE(b.reference_angle < M_PI / 2);
    CHECK(b.axis.norm() == Approx(1.0).margin(1e-12));
    double smallest = 1.0;
    for (const std::int32_t g : m.two_ring_faces()[static_cast<std::size_t>(v)])
      for (int k = 0; k < 3; ++k) smallest = std::min(smallest, b.axis.dot(VN.row(F(g, k)).transpose()));
    CHECK(std::acos(smallest) == Approx(b.reference_angle).margin(1e-12));
    for (const Eigen::Vector3d& l : light_directions(GrazingBandLights{}, b.axis, b.reference_angle)) {
      CHECK(l.dot(n) > 0.0);  // no light behind the vertex
      for (const std::int32_t g : m.two_ring_faces()[static_cast<std::size_t>(v)])
        for (int k = 0; k < 3; ++k) CHECK(VN.row(F(g, k)).dot(l) > 0.0);  // no terminator in the two-ring
    }
  }
  CHECK(empty == 36);
}

TEST_CASE("unseen faces: the back-face test, ignored by both searches", "[jnd]") {
  const Mesh m = read_mesh(testing::sample_mesh());
  const ViewGeometry view = view_geometry(Scene{}, m);
  const std::vector<std::uint8_t> seen = camera_facing_faces(m, view);
  std::size_t n_seen = 0;
  for (Eigen::Index f = 0; f < m.faces().rows(); ++f) {
    const Eigen::Vector3d a = m.vertices().row(m.faces()(f, 0)).transpose(),
                          b = m.vertices().row(m.faces()(f, 1)).transpose(),
                          c = m.vertices().row(m.faces()(f, 2)).transpose();
    const bool front = (b - a).cross(c - a).dot(view.camera_position - (a + b + c) / 3.0) > 0;
    CHECK(static_cast<bool>(seen[static_cast<std::size_t>(f)]) == front);
    n_seen += front ? 1 : 0;
  }
  CHECK(n_seen > m.faces().rows() / 4);
  CHECK(n_seen < 3 * m.faces().rows() / 4);
  JndOptions fast, reference;
  fast.unseen_faces = reference.unseen_faces = UnseenFaces::Ignore;
  reference.search = JndSearch::Reference;
  const JndResult a = jnd(m, Scene{}, nullptr, fast), b = jnd(m, Scene{}, nullptr, reference), all = jnd(m, Scene{});
  std::size_t off = 0, more_saturated = 0;
  for (Eigen::Index v = 0; v < a.threshold.size(); ++v) {
    REQUIRE(std::fabs(a.threshold[v] / b.threshold[v] - 1.0) <= 0.01);
    off += std::fabs(a.threshold[v] / b.threshold[v] - 1.0) > 1e-6 ? 1 : 0;
    REQUIRE(a.saturated[v] == b.saturated[v]);
    CHECK(a.threshold[v] >= all.threshold[v] * (1 - 1e-12));  // fewer faces can only raise a threshold
    more_saturated += a.saturated[v] > all.saturated[v] ? 1 : 0;
  }
  CHECK(off <= 3);
  CHECK(more_saturated > static_cast<std::size_t>(a.threshold.size() / 5));  // the unseen back
}
