// The bounds the fast JND search rests on (cpp/src/jnd_bounds.hpp), each checked directly against the
// exact quantity it bounds, on random values and on the sample mesh's faces: it holds, and it is not
// trivially loose (attained, or within a stated factor, where the exact quantity reaches its extreme).
#include <cmath>
#include <random>

#include "helpers.hpp"
#include "jnd_bounds.hpp"

using namespace jndmesh;
using namespace jndmesh::detail;

namespace {
Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Eigen::Vector3d v(g(rng), g(rng), g(rng));
  return v.normalized();
}
// Rotates x about the unit axis k by angle a (Rodrigues).
Eigen::Vector3d rotate(const Eigen::Vector3d& x, const Eigen::Vector3d& k, double a) {
  return x * std::cos(a) + k.cross(x) * std::sin(a) + k * k.dot(x) * (1 - std::cos(a));
}
}  // namespace

TEST_CASE("threshold_lower_bound is below T over every sensitivity and slope, and attained", "[bounds]") {
  const Masking m;
  const double s_lo = m.gamma, s_hi = 1 - m.delta;  // Eq. 13's slope range
  auto dis = [&](double x, double s) { return discrimination_at_slope(x, s, m); };
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const double c0 = trial % 10 == 0 ? 0.0 : std::pow(10.0, -4 + 4 * u01(rng));
    const double S_max = std::pow(10.0, 3 * u01(rng));
    const double bound = threshold_lower_bound(c0, S_max, s_lo, s_hi, m.k1, m.k2, dis);
    double smallest = kInf;
    for (int k = 0; k < 40; ++k) {
      // Sensitivities up to S_max (S_max itself included), slopes over the range (its ends included).
      const double S = k == 0 ? S_max : S_max * std::pow(u01(rng), 3.0);
      const double s = k < 2 ? (k == 0 ? s_lo : s_hi) : s_lo + (s_hi - s_lo) * u01(rng);
      const double T = dis(c0 * S, s) / S;  // Eq. 14's threshold at this sensitivity and slope
      REQUIRE(bound <= T);
      smallest = std::min(smallest, T);
    }
    // Not loose: within 0.1 % of the smallest threshold sampled, S_max and the slope's ends among them.
    CHECK(bound >= smallest * (1 - 1e-3));
  }
}

TEST_CASE("BoundTable is a monotone lower envelope of its bound", "[bounds]") {
  const Masking m;
  auto dis = [&](double x, double s) { return discrimination_at_slope(x, s, m); };
  auto bound = [&](double c0) { return threshold_lower_bound(c0, 500.0, m.gamma, 1 - m.delta, m.k1, m.k2, dis); };
  const BoundTable table(1024, bound);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int i = 0; i < 5000; ++i) {
    const double c0 = u01(rng);
    REQUIRE(table(c0) <= bound(c0));  // the bin's lower end: the bound grows with c0
    CHECK(table(c0) >= bound(std::max(0.0, c0 - 1.0 / 1024)) * (1 - 1e-12));  // and no lower than one bin below
  }
}

TEST_CASE("smooth_critical_change: moving both extremes by less changes the contrast by less than kappa T",
          "[bounds]") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int i = 0; i < 5000; ++i) {
    const double black = 0.02 * u01(rng), y_min = u01(rng), y_max = y_min + (1 - y_min) * u01(rng);
    const double A = y_max + y_min + 2 * black, kT = 0.5 * u01(rng);
    const double delta = smooth_critical_change(A, kT);
    const double c0 = michelson(y_max, y_min, black);
    // The extremes moved apart (or together) by up to delta each: the contrast moves by less than kT.
    for (const double f : {0.999999, 0.5, -0.5, -0.999999}) {
      const double M = y_max + f * delta, mn = y_min - f * delta;
      if (mn < 0 || M > 1 || M < mn) continue;
      REQUIRE(std::fabs(michelson(M, mn, black) - c0) <= kT * (1 + 1e-9));
    }
    // Not loose: moving them apart by delta changes the contrast by 2 delta / A, within the factor
    // (A - 2 delta) / A of kT = 2 delta / (A - 2 delta) (the bound also covers both falling together).
    if (y_min - delta >= 0 && y_max + delta <= 1 && std::isfinite(delta))
      CHECK(michelson(y_max + delta, y_min - delta, black) - c0 >= kT * (A - 2 * delta) / A * (1 - 1e-9));
  }
}

TEST_CASE("sin_of_chord, vertex_sin_for and smallest_displacement invert the rotation bounds exactly", "[bounds]") {
  for (int i = 0; i <= 200; ++i) {
    const double phi = 0.5 * M_PI * i / 201.0;
    CHECK(sin_of_chord(2 * std::sin(phi / 2)) == Approx(std::sin(phi)).margin(1e-12));
    for (const double rho : {1.0, 0.9, 0.5}) {
      const double z = rho * std::sin(phi) / 2;  // sin(alpha / 2)
      const double alpha = 2 * std::asin(z);
      if (alpha <= M_PI / 2) CHECK(vertex_sin_for(rho, std::sin(phi)) == Approx(std::sin(alpha)).margin(1e-12));
    }
    // Below the displacement, the normal's rotation asin(t Q) stays under phi; at it, it reaches phi.
    const double Q = 3.7, t = smallest_displacement(Q, 1.0, false, std::sin(phi));
    CHECK(std::asin(std::min(1.0, t * Q)) <= phi + 1e-15);
    CHECK(std::asin(std::min(1.0, t * Q / (1 - 1e-12))) == Approx(phi).margin(1e-9));
  }
  CHECK(smallest_displacement(0.0, 1.0, true, 0.5) == kInf);  // a normal that does not turn never gets there
}

TEST_CASE("cosine_interval holds every cosine a rotation by at most phi reaches, on the sample's faces", "[bounds]") {
  const Mesh mesh = read_mesh(testing::sample_mesh());
  const auto& N = mesh.face_normals();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (Eigen::Index f = 0; f < N.rows(); f += 7) {
    const Eigen::Vector3d n = N.row(f).transpose().normalized(), l = random_unit(rng);
    const double phi = 0.5 * u01(rng);
    Rotation r;
    r.c = std::cos(phi), r.s = std::sin(phi);
    const double cos_t = std::clamp(n.dot(l), -1.0, 1.0), sin_t = std::sqrt(1 - cos_t * cos_t);
    const Interval box = cosine_interval(r, cos_t, sin_t);
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3d moved = rotate(n, random_unit(rng), phi * u01(rng));
      const double y = std::max(0.0, moved.dot(l));  // Y = max(0, n · l)
      REQUIRE(y >= box.lo - 1e-12);
      REQUIRE(y <= box.hi + 1e-12);
    }
    // Attained: turning n towards, and away from, the light by phi in their common plane.
    const Eigen::Vector3d axis = n.cross(l);
    if (axis.norm() > 1e-6) {
      const Eigen::Vector3d k = axis.normalized();
      const double towards = std::max(0.0, rotate(n, k, std::min(phi, std::acos(cos_t))).dot(l));
      const double away = std::max(0.0, rotate(n, k, -std::min(phi, M_PI - std::acos(cos_t))).dot(l));
      CHECK(towards == Approx(box.hi).margin(1e-9));
      CHECK(away == Approx(box.lo).margin(1e-9));
    }
  }
}

TEST_CASE("band_edge_distance: a shading moved by less stays in its band", "[bounds]") {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    const int bands = 1 + static_cast<int>(8 * u01(rng));
    const double y = u01(rng), d = band_edge_distance(y, bands);
    const double moved = std::clamp(y + (2 * u01(rng) - 1) * d * 0.999, 0.0, 1.0);
    if (y > 0) REQUIRE(std::ceil(bands * moved) == std::ceil(bands * y));
    // Attained: a move by a little more than d reaches the next band edge or past it.
    const double edge_lo = (std::ceil(bands * y) - 1) / bands, edge_hi = std::ceil(bands * y) / bands;
    CHECK(std::min(y - edge_lo, edge_hi - y) == Approx(d).margin(1e-15));
  }
}

TEST_CASE("widened: a normal turned by phi against a light turned by alpha keeps its cosine in the interval",
          "[bounds]") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 3000; ++trial) {
    const Eigen::Vector3d n = random_unit(rng), l = random_unit(rng);
    const double phi = 0.6 * u01(rng), alpha = 0.6 * u01(rng);
    const Rotation r{std::cos(phi), std::sin(phi), false};
    const Rotation w = widened(r, std::sin(alpha));
    REQUIRE(!w.unbounded);
    REQUIRE(w.c == Approx(std::cos(phi + alpha)).margin(1e-12));
    const double cos_t = std::clamp(n.dot(l), -1.0, 1.0), sin_t = std::sqrt(1 - cos_t * cos_t);
    const Interval box = cosine_interval(w, cos_t, sin_t);
    for (int k = 0; k < 10; ++k) {
      const Eigen::Vector3d n2 = rotate(n, random_unit(rng), phi * u01(rng));
      const Eigen::Vector3d l2 = rotate(l, random_unit(rng), alpha * u01(rng));
      const double y = std::max(0.0, n2.dot(l2));
      REQUIRE(y >= box.lo - 1e-12);
      REQUIRE(y <= box.hi + 1e-12);
    }
    // Attained: both turned towards each other in their common plane.
    const Eigen::Vector3d axis = n.cross(l);
    if (axis.norm() > 1e-6 && std::acos(cos_t) > phi + alpha) {
      const Eigen::Vector3d k = axis.normalized();
      CHECK(std::max(0.0, rotate(n, k, phi).dot(rotate(l, k, -alpha))) == Approx(box.hi).margin(1e-9));
    }
  }
  CHECK(widened(Rotation{0.0, 1.0, false}, 1.0).unbounded);  // pi / 2 + pi / 2
  CHECK(widened(Rotation{1.0, 0.0, true}, 0.1).unbounded);
}
