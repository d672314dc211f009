// The perceptual model in C++: CSF check values (MODEL_NOTES §4), masking and threshold by hand
// (§6), analytic contrast cases (§1-2), frequency scaling and clamps (§3), regularity (§5),
// flat-shaded model (§8), determinism.
#include <cmath>
#include <random>
#include <algorithm>
#include <functional>
#include <set>

#include "helpers.hpp"

using namespace jndmesh;
using testing::F3;
using testing::V3;

TEST_CASE("CSF peaks match MODEL_NOTES §4 to 3 significant digits", "[model][csf]") {
  struct Check {
    double l, f, s;
  };
  for (const Check c : {Check{33, 2.87, 133.0}, Check{110, 3.26, 151.2}, Check{180, 3.38, 156.6}}) {
    const CSFPeak p = csf_peak(c.l);
    CHECK(p.frequency == Approx(c.f).epsilon(5e-3));
    CHECK(p.sensitivity == Approx(c.s).epsilon(5e-4));
  }
  CHECK(csf(3.0, 10.0) < csf(3.0, 100.0));  // less sensitive in the dark
}

TEST_CASE("masking slope, discrimination, threshold and probability by hand", "[model][masking]") {
  const Masking m;
  CHECK(masking_slope(0.0) == m.gamma);
  CHECK(masking_slope(1e-300) == Approx(m.gamma).margin(1e-12));
  double prev = masking_slope(1e-8);
  for (double r = 1e-7; r < 1.0; r *= 3) {
    const double s = masking_slope(r);
    CHECK(s > prev);
    prev = s;
  }
  // One value by hand: c = 0.05, f = 4 cpd, l = 300, r = 0.01.
  const double c = 0.05, f = 4.0, l = 300.0, r = 0.01;
  const double A = 125.42 * std::pow(1 + 0.7 / l, -0.09), B = 0.343 * std::pow(1 + 100 / l, 0.17);
  const double S = A * f * std::exp(-B * f) * std::sqrt(1 + 0.19 * std::exp(B * f));
  const double s = (1 + 0.23) - (1 - 0.63 + 0.23) * std::exp(-std::pow(10.0, -0.12 * (-std::log(r) + 3.5)));
  const double dis = std::pow(1 + std::pow(0.015 * std::pow(392.5 * c * S, s), 4.0), 0.25);
  CHECK(csf(f, l) == Approx(S).epsilon(1e-12));
  CHECK(masking_slope(r) == Approx(s).epsilon(1e-12));
  CHECK(threshold(c, f, l, r) == Approx(dis / S).epsilon(1e-12));
  CHECK(threshold(c, f, l, 0.1) > threshold(c, f, l, r));
  CHECK(threshold(2 * c, f, l, r) > threshold(c, f, l, r));
  CHECK(detection_probability(1.3682, 1.0) == Approx(0.95).margin(1e-4));
}

TEST_CASE("min_regularity holds the masking slope below it", "[model][masking]") {
  Masking held;
  held.min_regularity = std::exp(-10.0);                       // the end of Fig. 8's -ln r axis
  const double at_floor = masking_slope(held.min_regularity);  // the default's value there
  // By hand: (1 + 0.23) - (1 - 0.63 + 0.23) exp(-10^(-0.12 (10 + 3.5))), 0.0142 above gamma.
  CHECK(at_floor == Approx(1.23 - 0.6 * std::exp(-std::pow(10.0, -0.12 * 13.5))).epsilon(1e-12));
  CHECK(at_floor - held.gamma == Approx(0.0142).margin(5e-4));
  for (double r : {0.0, 1e-300, 1e-9, held.min_regularity}) CHECK(masking_slope(r, held) == at_floor);
  for (double r : {1.001 * held.min_regularity, 1e-3, 0.5, 10.0}) CHECK(masking_slope(r, held) == masking_slope(r));
  CHECK(threshold(0.05, 4.0, 300.0, 1e-9, {}, held) == threshold(0.05, 4.0, 300.0, held.min_regularity));
  CHECK(threshold(0.05, 4.0, 300.0, 1e-9) < threshold(0.05, 4.0, 300.0, held.min_regularity));
  Scene s;
  s.masking.min_regularity = -1e-5;
  CHECK_THROWS_AS(validate(s), InvalidInput);
}

TEST_CASE("analytic contrast cases", "[model][contrast]") {
  SECTION("a flat plane has zero contrast everywhere") {
    const Mesh m = testing::plane_grid(8);
    Scene s;
    s.light = DirectionalLight{Eigen::Vector3d(0.3, -0.2, 1.0), 1.0};
    const FaceAnalysis a = analyze(m, s);
    CHECK(a.contrast.maxCoeff() < 1e-15);
    CHECK(a.frequency.array().isNaN().all());  // no pattern, no frequency
    CHECK(a.normalized_contrast.maxCoeff() == 0.0);
  }
  SECTION("a normal cone containing the light gives Y_max = 1 at l") {
    Eigen::Matrix3d N;
    N.col(0) = Eigen::Vector3d(0.2, 0, 1).normalized();
    N.col(1) = Eigen::Vector3d(-0.1, 0.2, 1).normalized();
    N.col(2) = Eigen::Vector3d(-0.1, -0.2, 1).normalized();
    const Eigen::Vector3d l(0, 0, 1);
    const FaceExtremes e = extremes_exact(N, l);
    CHECK(e.y_max == 1.0);
    CHECK(shade(N, e.b_max, l) == Approx(1.0).margin(1e-15));
    // The darkest point is the vertex farthest from l: vertices 1 and 2 tie, the lower index wins.
    CHECK(e.y_min == N.col(1).dot(l));
    CHECK(e.b_min == Eigen::Vector3d(0, 1, 0));
  }
  SECTION("a face crossed by the terminator: c = Ymax / (Ymax + 2b), exactly 1 with no black level") {
    Eigen::Matrix3d N;
    N.col(0) = Eigen::Vector3d(1, 0, 0.3).normalized();
    N.col(1) = Eigen::Vector3d(1, 0.3, -0.3).normalized();
    N.col(2) = Eigen::Vector3d(1, -0.3, -0.3).normalized();
    const Eigen::Vector3d l(0, 0, 1);
    const FaceExtremes e = extremes_exact(N, l);
    CHECK(e.y_min == 0.0);
    const double b = 0.3 / 300.0;
    CHECK(michelson(e.y_max, e.y_min, b) == Approx(e.y_max / (e.y_max + 2 * b)).epsilon(1e-15));
    CHECK(michelson(e.y_max, e.y_min, 0.0) == 1.0);
    CHECK(e.b_min == Eigen::Vector3d(0, 1, 0));  // the smallest n_i · l (vertices 1, 2 tie: the lower)
  }
  SECTION("a fully dark face has contrast 0, not NaN") {
    CHECK(michelson(0.0, 0.0, 0.0) == 0.0);
    CHECK(michelson(0.0, 0.0, 0.001) == 0.0);
  }
}

TEST_CASE("black_scaling: with the light the contrast does not depend on the energy; fixed, it does",
          "[model][contrast]") {
  const Mesh m = read_mesh(testing::sample_mesh());
  Scene full, weak;
  weak.light = DirectionalLight{Eigen::Vector3d(0, 0, 1), 0.25};
  REQUIRE(full.display.black_scaling == BlackScaling::WithLight);  // the default (docs/model.md, decision 6)
  Scene weak_fixed = weak;
  weak_fixed.display.black_scaling = BlackScaling::Fixed;
  // By hand: 2.0 cd/m² x E with the light, 2.0 whatever the light when fixed.
  CHECK(displayed_black(weak.display, 0.25) == 0.5);
  CHECK(displayed_black(weak_fixed.display, 0.25) == 2.0);
  CHECK(relative_black(weak.display, 0.25) == 2.0 / 300.0);
  CHECK(relative_black(full.display, 1.0) == 2.0 / 300.0);
  CHECK(relative_black(weak_fixed.display, 0.25) == 2.0 / 75.0);
  const FaceAnalysis a = analyze(m, full), b = analyze(m, weak), c = analyze(m, weak_fixed);
  CHECK(a.black_luminance == 2.0);
  CHECK(b.black_luminance == 0.5);
  CHECK(c.black_luminance == 2.0);
  CHECK(b.global_luminance == 75.0);
  CHECK(b.contrast == a.contrast);  // exactly: E cancels before the division
  std::size_t lit = 0, lower = 0, higher = 0;
  for (Eigen::Index f = 0; f < a.contrast.size(); ++f) {
    // Every scaling's contrast is Michelson's on its own displayed luminances (MODEL_NOTES §1).
    for (const FaceAnalysis* x : {&a, &b, &c}) {
      const double hi = x->luminance_max[f], lo = x->luminance_min[f];
      CHECK(x->contrast[f] == Approx((hi - lo) / (hi + lo)).epsilon(1e-12).margin(1e-15));
    }
    CHECK(b.luminance_max[f] == Approx(0.25 * a.luminance_max[f]).epsilon(1e-14));
    if (a.contrast[f] > 0) {
      ++lit;
      // Fixed, the weak light's faces are dimmer over the same black: less contrast.
      if (c.contrast[f] < a.contrast[f]) ++lower;
      // With the light, the weak light's face differs only by the CSF's global luminance, 75 cd/m² (Eq. 14).
      CHECK(b.frequency[f] == a.frequency[f]);
      CHECK(b.regularity[f] == a.regularity[f]);
      CHECK(b.threshold[f] == Approx(threshold(a.contrast[f], a.frequency[f], 75.0, a.regularity[f])).epsilon(1e-12));
      if (b.threshold[f] > a.threshold[f]) ++higher;
    }
  }
  CHECK(lit > 1000);
  CHECK(lower == lit);
  CHECK(higher > lit * 9 / 10);  // a dimmer scene is less sensitive (but s(r) > 1 can turn it on busy faces)
}

TEST_CASE("exact extremes bound a dense sampling of the luminance", "[model][contrast]") {
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0, 1);
  double worst_gap = 0.0;
  for (int t = 0; t < 300; ++t) {
    const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const double spread = 1.0 * u(rng);
    Eigen::Matrix3d N;
    for (int k = 0; k < 3; ++k)
      N.col(k) = (axis + spread * Eigen::Vector3d(g(rng), g(rng), g(rng)) / std::sqrt(3.0)).normalized();
    const Eigen::Vector3d l = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const FaceExtremes e = extremes_exact(N, l);
    double smax = 0.0, smin = 1.0;
    const int n = 40;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const double y = shade(N, Eigen::Vector3d(i, j, n - i - j) / n, l);
        smax = std::max(smax, y);
        smin = std::min(smin, y);
      }
    if (e.degenerate) continue;
    CHECK(smax <= e.y_max + 1e-12);  // sampling can only under-estimate the range
    CHECK(smin >= e.y_min - 1e-12);
    CHECK(shade(N, e.b_max, l) == Approx(e.y_max).margin(1e-12));
    worst_gap = std::max({worst_gap, e.y_max - smax, smin - e.y_min});
  }
  CHECK(worst_gap < 5e-3);  // 861 samples per face
}

TEST_CASE("batched exact extremes equal the one-light function", "[model][contrast]") {
  // extremes_exact_cosines shades one face under many lights in a vectorized loop (the light-independent
  // JND); it must give extremes_exact's cosines, in every case: light inside the cone of the normals,
  // brightest point on an edge or at a vertex, partly and fully unlit faces, nearly parallel normals.
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0, 1);
  const std::size_t n = 37;
  std::vector<double> lx(n), ly(n), lz(n), y_max(n), y_min(n);
  int cases = 0, inside = 0, dark = 0;
  for (int t = 0; t < 400; ++t) {
    const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const double spread = t % 10 == 0 ? 1e-9 : 1.2 * u(rng);
    Eigen::Matrix3d N;
    for (int k = 0; k < 3; ++k)
      N.col(k) = (axis + spread * Eigen::Vector3d(g(rng), g(rng), g(rng)) / std::sqrt(3.0)).normalized();
    const PreparedNormals p = prepare_normals(N);
    if (!p.hemisphere) continue;
    for (std::size_t k = 0; k < n; ++k) {
      // Half the lights near the normals' axis, so that some fall inside their cone.
      const Eigen::Vector3d l = (k % 2 ? Eigen::Vector3d(axis + 0.3 * Eigen::Vector3d(g(rng), g(rng), g(rng)))
                                       : Eigen::Vector3d(g(rng), g(rng), g(rng)))
                                    .normalized();
      lx[k] = l[0], ly[k] = l[1], lz[k] = l[2];
    }
    extremes_exact_cosines(p, lx.data(), ly.data(), lz.data(), n, y_max.data(), y_min.data());
    for (std::size_t k = 0; k < n; ++k) {
      const FaceExtremes e = extremes_exact(p, Eigen::Vector3d(lx[k], ly[k], lz[k]));
      CHECK(y_max[k] == Approx(e.y_max).margin(1e-13));
      CHECK(y_min[k] == Approx(e.y_min).margin(1e-13));
      CHECK(y_max[k] <= 1.0);
      ++cases;
      inside += e.y_max == 1.0 ? 1 : 0;
      dark += e.y_max == 0.0 ? 1 : 0;
    }
  }
  CHECK(cases > 10000);
  CHECK(inside > 100);  // every branch is exercised
  CHECK(dark > 100);
}

TEST_CASE("frequency follows the viewing geometry and clamps", "[model][frequency]") {
  const Mesh m = testing::tetrahedron();
  Scene s;
  ViewGeometry v = view_geometry(s, m);
  CHECK(v.ppcm == Approx(std::sqrt(1600.0 * 1600 + 1200.0 * 1200) / (20 * 2.54)));
  CHECK(v.d_1deg == Approx(50 * std::tan(M_PI / 180)));
  CHECK(v.f_nyquist == Approx(v.ppd / 2));
  CHECK(v.camera_position.isApprox(Eigen::Vector3d(0.5, 0.5, 0.5 + std::sqrt(3.0))));
  // A pattern of 20 pixels at depth d.
  const double d = 2.0, px = 20.0;
  const double len = px * v.world_per_pixel(d);
  const double f = spatial_frequency(len, d, v);
  CHECK(f == Approx(v.d_1deg / (px / v.ppcm)).epsilon(1e-12));
  s.viewer.distance_cm = 100;
  const ViewGeometry v2 = view_geometry(s, m);
  CHECK(spatial_frequency(len, d, v2) == Approx(2 * f).epsilon(1e-12));     // twice as far: twice the cpd
  CHECK(spatial_frequency(len / 2, d, v) == Approx(2 * f).epsilon(1e-12));  // twice as dense
  CHECK(spatial_frequency(0.0, d, v) == v.f_nyquist);
  CHECK(spatial_frequency(1e9, d, v) == v.f_min);
}

TEST_CASE("regularity is zero where contrast is exactly predictable", "[model][regularity]") {
  // Constant non-zero contrast everywhere: every least-squares row is (c, c, c) -> c, fitted exactly.
  const Mesh m = jndmesh::read_mesh(testing::sample_mesh());
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(m.n_faces()), 0.2);
  const Eigen::VectorXd r = regularity(m, c, Scene{});
  CHECK(r.cwiseAbs().maxCoeff() < 1e-12);
  // Noise on the contrast makes it irregular.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 0.2);
  Eigen::VectorXd noisy = c;
  for (Eigen::Index f = 0; f < noisy.size(); ++f) noisy[f] += u(rng);
  CHECK(regularity(m, noisy, Scene{}).mean() > 0.01);
}

TEST_CASE("regularity neighbourhood: the ball by hand, united with the vertex-sharing faces", "[model][regularity]") {
  const Mesh m = testing::plane_grid(10);  // unit squares, centroids on a regular lattice
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> C(m.n_faces(), 3);
  for (Eigen::Index f = 0; f < C.rows(); ++f)
    C.row(f) =
        (m.vertices().row(m.faces()(f, 0)) + m.vertices().row(m.faces()(f, 1)) + m.vertices().row(m.faces()(f, 2))) / 3;
  const Eigen::Index f = 2 * (5 * 10 + 5);  // a face in the middle
  for (const double R : {0.0, 1.0, 2.5}) {
    std::set<int> expected;
    for (Eigen::Index g = 0; g < C.rows(); ++g)
      if ((C.row(g) - C.row(f)).norm() <= R) expected.insert(static_cast<int>(g));  // convex plane: ball is connected
    for (int k = 0; k < 3; ++k)
      for (const int g : m.vertex_faces()[static_cast<std::size_t>(m.faces()(f, k))]) expected.insert(g);
    const auto got = regularity_neighborhood(m, C, f, R);
    CHECK(std::vector<int>(got.begin(), got.end()) == std::vector<int>(expected.begin(), expected.end()));
  }
  // The default radius: one cycle at 3.5 cpd at the face's depth.
  const ViewGeometry v = view_geometry(Scene{}, m);
  const double depth = (v.camera_position - C.row(f).transpose()).norm();
  CHECK(cycle_length(3.5, depth, v) == Approx((v.ppd / 3.5) * 2 * depth * std::tan(M_PI / 6) / 1200).epsilon(1e-12));
}

TEST_CASE("analysis is bit-identical for 1 and 2 threads and never NaN where defined", "[model][determinism]") {
  const std::string p = testing::real_mesh("bimba_2502.ply");
  if (p.empty()) return;
  const Mesh m = read_mesh(p);
  for (const Light& light : {Light{DirectionalLight{}}, Light{PointLight{m.bounding_box().max * 2.0, 1.0}}}) {
    Scene s;
    s.light = light;
    set_num_threads(1);
    const FaceAnalysis a = analyze(m, s);
    set_num_threads(2);
    const FaceAnalysis b = analyze(m, s);
    set_num_threads(0);
    CHECK(a.contrast == b.contrast);
    CHECK(a.regularity == b.regularity);
    CHECK(a.brightest == b.brightest);
    CHECK(a.threshold.array().isNaN().matrix() == b.threshold.array().isNaN().matrix());
    CHECK(a.contrast.allFinite());
    CHECK(a.regularity.allFinite());
    CHECK(a.luminance_max.allFinite());
    for (Eigen::Index f = 0; f < a.contrast.size(); ++f) {
      if (a.contrast[f] > 0) {
        REQUIRE(std::isfinite(a.threshold[f]));
        REQUIRE(a.threshold[f] == b.threshold[f]);
      }
    }
  }
}

TEST_CASE("flat-shaded model: per-edge contrast, frequency and threshold", "[model][flat]") {
  const Mesh m = testing::tetrahedron();
  Scene s;
  s.shading = Shading::Flat;
  s.display.black_luminance = 0.0;
  s.light = DirectionalLight{Eigen::Vector3d(1, 1, 1).normalized(), 1.0};
  const EdgeAnalysis a = analyze_flat(m, s);
  REQUIRE(a.contrast.size() == 6);
  const ViewGeometry v = view_geometry(s, m);
  for (Eigen::Index e = 0; e < 6; ++e) {
    const Eigen::Vector3d n1 = m.face_normals().row(a.faces(e, 0)).transpose();
    const Eigen::Vector3d n2 = m.face_normals().row(a.faces(e, 1)).transpose();
    const Eigen::Vector3d l = Eigen::Vector3d(1, 1, 1).normalized();
    const double y1 = std::max(0.0, n1.dot(l)), y2 = std::max(0.0, n2.dot(l));
    const double c = (y1 + y2) > 0 ? std::abs(y1 - y2) / (y1 + y2) : 0.0;
    CHECK(a.contrast[e] == Approx(c).margin(1e-15));
    if (c > 0) {
      CHECK(a.threshold[e] == Approx(threshold_flat(c, a.frequency[e])).epsilon(1e-12));
      CHECK(a.frequency[e] >= v.f_min);
      CHECK(a.frequency[e] <= v.f_nyquist);
    }
  }
}

TEST_CASE("invalid scenes are rejected with the field named", "[model][validation]") {
  const Mesh m = testing::tetrahedron();
  Scene s;
  s.viewer.distance_cm = -1;
  CHECK_THROWS_WITH(analyze(m, s), Catch::Matchers::Contains("viewer distance must be positive"));
  s = Scene{};
  s.light = DirectionalLight{Eigen::Vector3d::Zero(), 1.0};
  CHECK_THROWS_AS(analyze(m, s), InvalidInput);
  s = Scene{};
  s.shading = Shading::Flat;
  CHECK_THROWS_AS(analyze(m, s), InvalidInput);
}

TEST_CASE("local regularity equals the mesh-wide one", "[model][regularity]") {
  const Mesh m = read_mesh(testing::sample_mesh());
  Scene s;
  s.light = DirectionalLight{Eigen::Vector3d(0.3, 0.5, 0.8), 1.0};
  const FaceAnalysis a = analyze(m, s);
  LocalRegularity local(m, s);
  const std::function<double(std::int32_t)> contrast = [&](std::int32_t g) { return a.contrast[g]; };
  for (Eigen::Index f = 0; f < a.contrast.size(); f += 7)
    CHECK(local(f, contrast) == Approx(a.regularity[f]).margin(1e-15));
}

TEST_CASE("a fit over the returned neighbourhood equals the local regularity", "[model][regularity]") {
  // The JND under light sets fits from LocalRegularity::neighborhood and its own cached rows.
  const Mesh m = read_mesh(testing::sample_mesh());
  Scene s;
  s.light = DirectionalLight{Eigen::Vector3d(-0.2, 0.6, 0.7), 1.0};
  const FaceAnalysis a = analyze(m, s);
  LocalRegularity local(m, s);
  std::vector<std::int32_t> nb;
  int fitted = 0;
  for (Eigen::Index f = 0; f < a.contrast.size(); f += 5) {
    const Eigen::Vector3d own = neighbor_contrasts(m, a.contrast, f);
    if (own.isZero(0.0)) continue;
    local.neighborhood(f, nb);
    REQUIRE(std::find(nb.begin(), nb.end(), static_cast<std::int32_t>(f)) != nb.end());
    RegularityFit fit;
    for (const std::int32_t g : nb) fit.add(neighbor_contrasts(m, a.contrast, g), a.contrast[g]);
    CHECK(fit.residual(a.contrast[f], own) == a.regularity[f]);  // same rows, same order: bit-identical
    ++fitted;
  }
  CHECK(fitted > 100);
}
