// The face units' scan under a light set (point 5 of jnd_fast.cpp's map): at one displacement, every
// face shaded under all lights at once, and which lights in play reach tau.
#include <algorithm>
#include <cmath>

#include "jnd_fast_faces.hpp"
#include "jnd_kernels.hpp"

namespace jndmesh::detail {

// Once one light reaches, the others may be left undecided (upper[j] >= 1: they need a regularity fit
// to tell).
void FaceUnits::scan(std::vector<double>& reached, std::vector<double>& upper) {
  const double kappa = sh_.kappa, t = step_.t;
  const std::size_t nL = lights_.size();
  const std::vector<double>& bound = light_bound_;
  std::fill(reached.begin(), reached.end(), 0.0);
  std::fill(upper.begin(), upper.end(), 0.0);
  deferred_.units.clear();
  const bool smooth = ctx_.scene.shading == Shading::Smooth;
  scan_.dc.resize(nL), scan_.pass.resize(nL);
  double *y_max = columns_.y_max.data(), *y_min = columns_.y_min.data();
  for (int i = 0; i < static_cast<int>(faces_.size()); ++i) {
    // The lights in play for which this face is not provably silent.
    const std::size_t at = static_cast<std::size_t>(i) * nL;
    const double* t_lb = &scan_.t_lb[at];
    bool any = false;
    for (std::size_t j = 0; j < nL && !any; ++j) any = t >= bound[j] && t >= t_lb[j];
    if (!any) continue;
    const Face& fc = prepared_at_step(i);
    double* dc = scan_.dc.data();
    if (fc.prepared.hemisphere) {
      extremes_exact_cosines(fc.prepared, lights_.x.data(), lights_.y.data(), lights_.z.data(), nL, y_max, y_min);
      if (smooth) {
        scan_changes(nL, y_max, y_min, &scan_.c0[at], ctx_.black, dc);
      } else {
        for (std::size_t j = 0; j < nL; ++j) {
          FaceExtremes e;
          e.y_max = y_max[j], e.y_min = y_min[j];
          dc[j] = std::fabs(contrast_of(ctx_, e) - scan_.c0[at + j]);
        }
      }
    } else {
      for (std::size_t j = 0; j < nL; ++j)
        dc[j] = std::fabs(contrast_of(ctx_, extremes_exact(fc.prepared, lights_.dirs[j])) - scan_.c0[at + j]);
    }
    // (t_lb is +inf where the unit is ignored as dark)
    if (!scan_candidates(nL, dc, &scan_.kT[at], t_lb, t, reached.data(), scan_.pass.data())) continue;
    for (std::size_t j = 0; j < nL; ++j) {
      if (!scan_.pass[j]) continue;
      UnitLight& x = unit(i, static_cast<int>(j));
      // Past the bound: the exact probability (frequency after the move, masking) for this light.
      const FaceExtremes e = extremes_exact(fc.prepared, lights_.dirs[j]);
      const double ce = contrast_of(ctx_, e), dce = std::fabs(ce - x.c0);
      if (dce == 0.0 || dce < kappa * x.T_lb) continue;
      const double f_t = frequency_after(fc, e, ce);
      if (std::isnan(x.T0) && x.c0 > 0.0) {
        // The regularity fit (the costly part of T) is still to be done: T over every regularity bounds
        // it from below (Eq. 14); the unit is decided later, and only if its light has to be.
        const double T_lo = sh_.threshold_any_regularity(ctx_, x.c0, initial_frequency(i, static_cast<int>(j)), f_t);
        if (dce < kappa * T_lo) continue;
        deferred_.units.push_back({i, static_cast<int>(j), ce, dce, f_t});
        upper[j] = std::max(upper[j], dce / (kappa * T_lo));
        continue;
      }
      const double ratio = dce / (kappa * threshold_after(i, static_cast<int>(j), f_t, ce, dce, false));
      if (ratio >= 1.0) reached[j] = ratio, hint_[j] = i;
    }
  }
  // Deferred units: one light reaching tau at this grid point is enough to end the scan here (the
  // others are then settled by their bisection, see FastSearch::search), so the lights are decided in
  // the order of their upper bounds until one reaches; if none does, every light in play has been decided.
  for (std::size_t j = 0; j < nL; ++j)
    if (reached[j] >= 1.0) return;
  std::vector<std::pair<double, int>>& order = deferred_.order;
  order.clear();
  for (std::size_t j = 0; j < nL; ++j)
    if (upper[j] >= 1.0) order.emplace_back(-upper[j], static_cast<int>(j));
  std::sort(order.begin(), order.end());
  for (const auto& [neg_upper, j] : order) {
    for (const Deferred::Unit& d : deferred_.units) {
      if (d.j != j) continue;
      const double ratio = d.dc / (kappa * threshold_after(d.i, j, d.f_t, d.c, d.dc, false));
      if (ratio >= 1.0) {
        reached[static_cast<std::size_t>(j)] = ratio, hint_[static_cast<std::size_t>(j)] = d.i;
        break;
      }
    }
    upper[static_cast<std::size_t>(j)] = 0.0;  // decided
    if (reached[static_cast<std::size_t>(j)] >= 1.0) return;
  }
}

}  // namespace jndmesh::detail
