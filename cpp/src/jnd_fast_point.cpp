// The face units under the scene's point light (smooth and cell shading). The light's direction varies
// across a face, so the extremes have no closed form (contrast.cpp's extremes_point searches them), but
// the directional bounds still apply with the direction's spread added to the normals' rotation
// (jnd_bounds.hpp's widened): seen from the light, the face and v's moves span a small cone. A face is
// searched only where the bound cannot rule it out, first at its anchor (the bound at zero rotation),
// then exactly; the reach test also takes a change the bound shows to be at least kappa T0 as reaching.
// The bounds hold for what the search finds (it keeps every corner's value), so the thresholds are the
// reference's.
#include <algorithm>
#include <cmath>

#include "jnd_fast_faces.hpp"

namespace jndmesh::detail {

double FaceUnits::evaluate_point(int j, bool margin, std::int32_t* face, bool* dark) {
  const double kappa = sh_.kappa, t = step_.t;
  const Light& light = lights_.lights[static_cast<std::size_t>(j)];
  const Eigen::Vector3d& L = std::get<PointLight>(light).position;
  // The bounds' rounding (the search's corner cosines are its own) against a relative 1e-9.
  auto below = [&](double dc_bound, const UnitLight& x, double floor) {
    return dc_bound * (1.0 + 1e-9) + 1e-12 < floor * kappa * x.T_lb;
  };
  auto skip = [&](int i, bool d) { return ignored(i, d); };
  return select(j, margin, static_cast<int>(faces_.size()), face, dark, skip, [&](int i, UnitLight& x, double floor) {
    Outcome o;
    FaceAnchor& xa = anchor(i, j);
    const Face& f0 = faces_[static_cast<std::size_t>(i)];
    const bool incident = f0.corner_v >= 0;
    if (!x.anchored) {
      anchor_point(x, xa, f0.N0, f0.P0, f0.corner_v, prepare_normals(f0.N0), x.degenerate, L, 0.0);
    } else if (floor >= 1.0 && std::fabs(t - xa.anchor_t) < xa.silent) {
      return o;
    }
    const double d = std::fabs(t - xa.anchor_t);
    const LightSpread spread = light_spread(xa, d, incident);
    const Rotation r = rotation_from(f0, xa.anchor_t, xa.rho_anchor, t);
    if (!r.unbounded && below(contrast_change_bound(ctx_, x, xa, r, f0, t, &spread), x, floor)) {
      if (floor <= 1.0) xa.silent = std::max(xa.silent, d);  // the box grows with d
      return o;
    }
    // A face unlit before the move that is still unlit everywhere keeps c = 0: no search.
    if (x.c0 == 0.0) {
      const Face& fn = face_at_step(i);
      if (unlit_everywhere(fn.N, fn.P, L)) return o;
    }
    // A new anchor at this step: the bound there (no rotation, the face's own spread) before the search.
    const Face& fc = prepared_at_step(i);
    anchor_point(x, xa, fc.N, fc.P, fc.corner_v, fc.prepared, x.degenerate, L, t);
    if (xa.rho_anchor > 0.0) {
      const LightSpread here = light_spread(xa, 0.0, incident);
      const Interval c = contrast_range(ctx_, xa, Rotation{}, fc, t, &here);
      if (below(std::max(c.hi - x.c0, x.c0 - c.lo), x, floor)) return o;
      // The reach test only asks whether some unit reaches tau: T <= T0 (Eq. 14 takes the smaller of
      // T0 and the threshold after the move), so a change surely at least kappa T0 reaches it.
      const double dc_lo = std::max({0.0, c.lo - x.c0, x.c0 - c.hi});
      if (!margin && x.c0 > 0.0 && std::isfinite(x.T0) && dc_lo * (1.0 - 1e-9) - 1e-12 >= kappa * x.T0) {
        o.evaluated = true;
        o.dc = dc_lo, o.T = x.T0, o.ratio = dc_lo / (kappa * x.T0), o.face = fc.id;
        return o;
      }
    }
    return exact_outcome(i, j, fc, extremes(light, ctx_.scene.method, fc.N, fc.P), x, floor, margin);
  });
}

}  // namespace jndmesh::detail
