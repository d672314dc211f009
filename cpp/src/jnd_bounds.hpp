// The bounds the fast JND search rests on (internal; MODEL_NOTES §7, docs/model.md "Two searches, one
// definition"): free functions of plain numbers, each a provable bound of an exact quantity of the model,
// checked against it directly in tests/cpp/test_jnd_bounds.cpp (each holds, and is attained or nearly).
//  - threshold_lower_bound: T(c0, f, l, r) from below over every frequency and regularity (Eqs. 13-14),
//    and BoundTable, the same precomputed over c0 (the plain precomputed struct of the bounds);
//  - smooth_critical_change, sin_of_chord, vertex_sin_for, smallest_displacement: how far a face's
//    extremes and normals may move before its contrast can change by kappa T;
//  - Rotation, widened, cosine_interval: the cosines a normal rotated by at most phi can take;
//  - band_edge_distance: cell shading's distance to the next band edge.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "jndmesh/contrast.hpp"

namespace jndmesh::detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();

// Lower bound of dis(c0 S; s) / S over S in (0, S_max] and s in [s_lo, s_hi] (Eq. 13-14), dis(x; s) =
// (1 + (k1 (k2 x)^s)^b)^(1/b) given as `dis(x, s)`. For fixed s <= 1, dis(c0 S; s) / S =
// (S^-b + (k1 (k2 c0)^s)^b S^((s-1) b))^(1/b) is non-increasing in S: its minimum is dis(c0 S_max; s) / S_max,
// monotone in s, so over s <= 1 at s_lo or min(s_hi, 1). For s > 1, from dis >= max(1, k1 (k2 c0 S)^s): the
// minimum of max(1/S, k1 (k2 c0)^s S^(s-1)) is where the two terms meet, k1 (k2 c0 S)^s = 1, or S_max, and is
// monotone in s, so over s > 1 at s_hi or as s falls to 1.
template <class Dis>
double threshold_lower_bound(double c0, double S_max, double s_lo, double s_hi, double k1, double k2, Dis dis) {
  auto relaxed = [&](double s) {  // s >= 1
    if (!(c0 > 0.0)) return 1.0 / S_max;
    const double S_cross = std::pow(k1, -1.0 / s) / (k2 * c0);
    return 1.0 / std::min(S_cross, S_max);
  };
  auto exact = [&](double s) { return dis(c0 * S_max, s) / S_max; };  // s <= 1
  double b = s_lo <= 1.0 ? exact(s_lo) : relaxed(s_lo);
  b = std::min(b, s_hi <= 1.0 ? exact(s_hi) : relaxed(s_hi));
  if (s_lo < 1.0 && 1.0 < s_hi) b = std::min({b, exact(1.0), relaxed(1.0)});
  return b * (1.0 - 1e-12);
}

// std::clamp(x, 0, 1) and the flat model's contrast of two faces' shadings, michelson(max, min) (MODEL_NOTES
// §8), as selects: loops over lights or pairs that call them vectorize (the same values).
inline double clamp01(double x) { return x < 0.0 ? 0.0 : (1.0 < x ? 1.0 : x); }
inline double pair_contrast(double y1, double y2, double black) {
  return michelson(y1 < y2 ? y2 : y1, y2 < y1 ? y2 : y1, black);
}

// The bound above as a monotone table over c0 in [0, 1] (both models' bounds grow with c0): entry i
// holds the bound at i / n, the lower end of its bin.
struct BoundTable {
  std::vector<double> value;
  double n = 0.0;
  template <class F>
  BoundTable(std::size_t size, F bound) : value(size + 1), n(static_cast<double>(size)) {
    for (std::size_t i = 0; i <= size; ++i) value[i] = bound(static_cast<double>(i) / n);
  }
  double operator()(double c0) const { return lookup(value.data(), n, c0); }
  // The same from the table's entries (for loops that vectorize).
  static double lookup(const double* value, double n, double c0) { return value[static_cast<int>(clamp01(c0) * n)]; }
};

// These helpers compute every branch and select (divisions and roots outside the selects, the same
// values) so that the setup's loops over lights, which call them, vectorize.

// The largest displacement change delta of both extremes of a face for which its contrast, (M - m) / A,
// A = M + m + 2b, provably moves by less than kappa T_lb (smooth shading): 2 delta / (A - 2 delta) = kappa T_lb.
inline double smooth_critical_change(double A, double kappa_T) {
  const double delta = kappa_T * A / (2.0 * (1.0 + kappa_T));
  return kappa_T > 1.0 ? kInf : delta;  // a contrast change is at most 1
}

// sin(phi) for the rotation phi whose chord 2 sin(phi / 2) is delta: delta sqrt(1 - delta^2 / 4) (1 beyond
// pi / 2).
inline double sin_of_chord(double delta) {
  const double q = 1.0 - 0.25 * delta * delta, root = std::sqrt(q < 0.0 ? 0.0 : q);
  return delta >= std::sqrt(2.0) ? 1.0 : delta * root;
}

// sin(alpha) for the vertex rotation alpha after which an interpolated normal (|N b| >= rho) may have turned
// by phi, given sin(phi): sin(alpha / 2) = z = rho sin(phi) / 2, sin(alpha) = 2 z sqrt(1 - z^2) while
// alpha <= pi / 2 (z <= 1 / sqrt 2), 1 beyond.
inline double vertex_sin_for(double rho, double sin_phi) {
  const double z = 0.5 * rho * sin_phi, root = std::sqrt(1.0 - (z < 1.0 ? z * z : 1.0));
  return z < std::sqrt(0.5) ? 2.0 * z * root : 1.0;
}

// The smallest displacement at which a rotation bound from t = 0 with rate Q reaches an angle phi <= pi / 2,
// given sin(phi). Flat (an interpolated normal is not involved, rho = 1 and `interpolated` false):
// asin(t Q) >= phi. Smooth: asin(2 sin(alpha / 2) / rho) >= phi <=> sin(alpha / 2) >= z = rho sin(phi) / 2,
// alpha = asin(t Q): t Q >= sin(alpha) = 2 z sqrt(1 - z^2) while alpha <= pi / 2 (z <= 1 / sqrt 2).
inline double smallest_displacement(double Q, double rho, bool interpolated, double sin_phi) {
  if (!(Q > 0)) return kInf;
  return (interpolated ? vertex_sin_for(rho, sin_phi) : sin_phi) / Q * (1.0 - 1e-12);
}

// Cell shading: Y_q = ceil(K Y) / K changes only when Y crosses a band edge.
inline double band_edge_distance(double y, int bands) {
  const double q = std::ceil(bands * y);
  return std::max(0.0, std::min(y - (q - 1.0) / bands, q / bands - y));
}

// A rotation of a unit normal by at most phi (cos phi, sin phi) moves its cosine with the light,
// cos(theta) (c, with s = sin(theta)), within [cos(min(pi, theta + phi)), cos(max(0, theta - phi))].
struct Rotation {
  double c = 1.0, s = 0.0;
  bool unbounded = false;  // phi may reach pi
  double up(double cos_t, double sin_t) const { return cos_t >= c ? 1.0 : cos_t * c + sin_t * s; }
  double down(double cos_t, double sin_t) const { return cos_t <= -c ? -1.0 : cos_t * c - sin_t * s; }
};

// The rotation r followed by one of at most alpha (sin alpha given, alpha <= pi / 2): at most phi + alpha,
// unbounded where that may reach pi. (A normal rotated by phi against a light direction rotated by
// alpha: their angle changes by at most phi + alpha.)
inline Rotation widened(const Rotation& r, double sin_alpha) {
  if (r.unbounded || !(sin_alpha < 1.0)) return Rotation{1.0, 0.0, true};
  const double ca = std::sqrt(1.0 - sin_alpha * sin_alpha);
  Rotation w{r.c * ca - r.s * sin_alpha, r.s * ca + r.c * sin_alpha, false};
  w.unbounded = !(w.s > 0.0) && w.c < 0.0;
  return w;
}

// The cosine interval of a unit normal at angle theta from the light, clamped at 0 as Y = max(0, n · l).
struct Interval {
  double lo, hi;
};
inline Interval cosine_interval(const Rotation& r, double cos_t, double sin_t) {
  return {std::max(0.0, r.down(cos_t, sin_t)), std::max(0.0, r.up(cos_t, sin_t))};
}

}  // namespace jndmesh::detail
