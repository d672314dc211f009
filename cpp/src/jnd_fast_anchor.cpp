// The face units' anchored bounds (point 2 of jnd_fast.cpp's map): from the last displacement at which a
// face was evaluated exactly, how far its normals can have turned, and so how much its contrast can have
// changed (jnd_bounds.hpp holds the bounds of plain numbers these rest on).
#include <algorithm>
#include <cmath>

#include "jnd_fast_faces.hpp"

namespace jndmesh::detail {

// The rotation bound of a face's normals between displacements t' (the anchor) and t. Smooth: a moved
// vertex normal normalize(s + t a) turns by at most asin(|t - t'| |a| / |s + t' a|), and
// |s + t' a| >= |s| (1 - t' |a| / |s|), so by at most asin(x), x = |t - t'| Q / (1 - t' Q) with Q the largest
// |a| / |s| of the face's corners; its chord is at most 2 sin(asin(x) / 2) = x sqrt(2 / (1 + sqrt(1 - x^2))), and an
// interpolated normal N b, |N b| >= rho, turns by at most asin(chord / rho) (which also bounds the
// vertex normals).
Rotation rotation_from(const Face& fc, double anchor_t, double rho, double t) {
  Rotation r;
  const double room = 1.0 - anchor_t * fc.Q;
  if (!(room > 0.0)) {
    r.unbounded = true;
    return r;
  }
  const double x = std::fabs(t - anchor_t) * fc.Q / room;
  if (x == 0.0) return r;
  if (!(x < 1.0)) {
    r.unbounded = true;
    return r;
  }
  // 2 - 2 sqrt(1 - x^2) = 2 x^2 / (1 + sqrt(1 - x^2)), without the cancellation that made the chord of a
  // rotation below ~1e-8 rad exactly 0 (a bound of 0 then let a face near the terminator, where the
  // contrast is steepest, be skipped at a bisection step that changed its contrast).
  const double chord = x * std::sqrt(2.0 / (1.0 + std::sqrt(1.0 - x * x)));
  if (!(chord < rho)) {
    r.unbounded = true;
    return r;
  }
  const double sin_phi = chord / rho;
  r.s = sin_phi;
  r.c = std::sqrt(1.0 - sin_phi * sin_phi);
  return r;
}

void anchor_face(UnitLight& u, FaceAnchor& x, const Eigen::Matrix3d& N, double y_max, bool exact, bool degenerate,
                 const Eigen::Vector3d& l, double t) {
  double vc_min = 2.0, vc_max = -2.0, min_dot = 1.0;
  for (int k = 0; k < 3; ++k) {
    const double vc = std::clamp(N.col(k).dot(l), -1.0, 1.0);
    vc_min = std::min(vc_min, vc), vc_max = std::max(vc_max, vc);
    x.vc[k] = vc, x.vs[k] = std::sqrt(1.0 - vc * vc);
    min_dot = std::min(min_dot, N.col(k).dot(N.col((k + 1) % 3)));
  }
  x.anchor_t = t;
  x.silent = 0.0;
  u.anchored = true;
  x.lit = exact && y_max > 0.0;
  // Where the face is dark, the brightest cosine is at most the largest vertex cosine (<= 0).
  x.cos_a = std::clamp(y_max > 0.0 ? y_max : vc_max, -1.0, 1.0), x.sin_a = std::sqrt(1.0 - x.cos_a * x.cos_a);
  x.cos_b = std::clamp(vc_min, -1.0, 1.0), x.sin_b = std::sqrt(1.0 - x.cos_b * x.cos_b);
  x.rho_anchor = (min_dot > 0.0 && !degenerate) ? std::sqrt(min_dot) : 0.0;
}

double silent_radius(const Face& fc, const UnitLight& x, const FaceAnchor& a, double A, double dc, double kappa) {
  // From the anchor each extreme moves by at most the chord delta of the interpolated normals' rotation,
  // so the contrast by at most 2 delta / (A - 2 delta) (smooth_critical_change): it stays below kappa T_lb
  // while that is below the room kappa T_lb - dc. rotation_from's bound, inverted for delta.
  const double room = kappa * x.T_lb - dc;
  const double q_room = 1.0 - a.anchor_t * fc.Q;
  if (!(room > 0.0) || !(a.rho_anchor > 0.0) || !(q_room > 0.0) || !std::isfinite(fc.Q)) return 0.0;
  const double delta = smooth_critical_change(A, room);
  return delta >= 2.0 ? kInf : smallest_displacement(fc.Q / q_room, a.rho_anchor, true, sin_of_chord(delta));
}

Interval contrast_range(const Context& ctx, const FaceAnchor& x, const Rotation& r, const Face& fc, double t,
                        const LightSpread* spread) {
  const Scene& sc = ctx.scene;
  // A point light's direction also turns, across the face and as v moves: the angles to the brightest
  // and darkest points change by at most the normals' rotation plus the face's spread.
  const Rotation rf = spread ? widened(r, spread->face) : r;
  Interval M = cosine_interval(rf, x.cos_a, x.sin_a), m = cosine_interval(rf, x.cos_b, x.sin_b);
  if (!x.lit) M.lo = 0.0;  // only an upper bound of the dark face's brightest cosine is known
  // Each vertex normal turns by its own bound (v's own normal not at all inside the mesh: the area
  // vector of its closed fan does not depend on it): the darkest cosine lies between the smallest lower
  // and the smallest upper vertex bound, and the brightest is at least every vertex's lower bound.
  const double room = std::fabs(t - x.anchor_t);
  double m_lo = 2.0, m_hi = 2.0, M_lo = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double g = 1.0 - x.anchor_t * fc.q[k];
    const double xk = fc.q[k] == 0.0 ? 0.0 : (g > 0.0 ? room * fc.q[k] / g : 2.0);
    Rotation rk = xk < 1.0 ? Rotation{std::sqrt(1.0 - xk * xk), xk, false} : rf;
    if (spread && k == fc.corner_v) rk = widened(rk, spread->corner_v);  // (the others do not move)
    if (rk.unbounded) rk = Rotation{-1.0, 0.0, false};                   // any cosine
    const Interval vk = cosine_interval(rk, x.vc[k], x.vs[k]);
    m_lo = std::min(m_lo, vk.lo), m_hi = std::min(m_hi, vk.hi), M_lo = std::max(M_lo, vk.lo);
  }
  // Under a point light the darkest point need not be a corner: only the face's bound holds below.
  m = {spread ? m.lo : std::max(m.lo, m_lo), std::min(m.hi, m_hi)};
  M.lo = std::max(M.lo, M_lo);
  if (sc.shading == Shading::Cell) {
    M = {cell_quantize(M.lo, sc.cell_bands), cell_quantize(M.hi, sc.cell_bands)};
    m = {cell_quantize(m.lo, sc.cell_bands), cell_quantize(m.hi, sc.cell_bands)};
  }
  const double c_max = michelson(M.hi, m.lo, ctx.black);
  const double c_min = M.lo > m.hi ? michelson(M.lo, m.hi, ctx.black) : 0.0;
  return {c_min, c_max};
}

double contrast_change_bound(const Context& ctx, const UnitLight& u, const FaceAnchor& x, const Rotation& r,
                             const Face& fc, double t, const LightSpread* spread) {
  const Interval c = contrast_range(ctx, x, r, fc, t, spread);
  return std::max(c.hi - u.c0, u.c0 - c.lo);
}

LightSpread light_spread(const FaceAnchor& a, double d, bool incident) {
  // From a point p of the face at the anchor to p + e at d later (|e| <= d, e != 0 only at v's corner),
  // seen from the light at distance light_d of the centroid: |p + e - centroid| <= radius + d, so the
  // direction turns by at most asin((radius + d) / light_d) (1: no bound).
  LightSpread s;
  const double reach = a.radius + (incident ? d : 0.0);
  s.face = a.light_d > 0.0 && reach < a.light_d ? reach / a.light_d : 1.0;
  s.corner_v = a.light_dv > 0.0 && d < a.light_dv ? d / a.light_dv : 1.0;
  return s;
}

void anchor_point(UnitLight& x, FaceAnchor& a, const Eigen::Matrix3d& N, const Eigen::Matrix3d& P, int corner_v,
                  const PreparedNormals& prepared, bool degenerate, const Eigen::Vector3d& light, double t) {
  const Eigen::Vector3d centroid = P.rowwise().mean(), to_light = light - centroid;
  const double d = to_light.norm();
  const bool ok = prepared.hemisphere && !degenerate && d > 0.0;
  const Eigen::Vector3d l = ok ? Eigen::Vector3d(to_light / d) : Eigen::Vector3d::UnitZ();
  double y_max = 0.0, y_min = 0.0;
  if (ok) extremes_exact_cosines(prepared, l, &y_max, &y_min);
  // The brightest cosine under the centroid's direction (exact: the face's normals in a hemisphere), the
  // darkest at a vertex; not `lit` (the point light's brightest point is not that one).
  anchor_face(x, a, N, y_max, false, !ok, l, t);
  a.light_d = d, a.radius = 0.0, a.light_dv = 0.0;
  for (int k = 0; k < 3; ++k) {
    a.radius = std::max(a.radius, (P.col(k) - centroid).norm());
    // Each corner under its own direction (the search of the extremes evaluates every corner).
    const Eigen::Vector3d lk = light - P.col(k);
    const double nk = lk.norm();
    const double vc = nk > 0.0 ? std::clamp(N.col(k).dot(lk / nk), -1.0, 1.0) : 0.0;
    a.vc[k] = vc, a.vs[k] = std::sqrt(1.0 - vc * vc);
  }
  if (corner_v >= 0) a.light_dv = (light - P.col(corner_v)).norm();
  if (!ok) a.rho_anchor = 0.0;  // no bound: rotation_from is unbounded
}

bool unlit_everywhere(const Eigen::Matrix3d& N, const Eigen::Matrix3d& P, const Eigen::Vector3d& light) {
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      const Eigen::Vector3d li = light - P.col(i), lj = light - P.col(j);
      const double g = 0.5 * (N.col(i).dot(lj) + N.col(j).dot(li));
      const double scale = std::max(li.norm(), lj.norm()) * std::max(N.col(i).norm(), N.col(j).norm());
      if (!(g < -1e-9 * scale)) return false;
    }
  return true;
}

}  // namespace jndmesh::detail
