// The fast JND search (MODEL_NOTES §7): the reference's thresholds (the first crossing of tau on the
// scan grid, then the bisection of its bracket) with far fewer contrast evaluations. docs/model.md,
// "Two searches, one definition", explains the five points; where each lives:
//  1. one move, all lights (vertex normals affine in the move): MovingNormals (jnd_fast_faces.cpp),
//     FlatFace (jnd_fast_pairs.cpp), the units' setup;
//  2. proven silence (rotation boxes, the threshold's lower bound): jnd_bounds.hpp, the anchored face
//     bounds in jnd_fast_anchor.cpp, and their per-light loops in jnd_kernels.cpp; applied in the units'
//     setup (t_lb, light_bound) and evaluate;
//  3. only candidates bisect: FastSearch::search and the bisection walk (solve_group), here;
//  4. lazy state (T0, r0, f0 when a bound cannot rule a face out): FaceUnits::initial_threshold,
//     regularity_under (LightSetCache, jnd_fast_cache.cpp), initial_frequency, threshold_after;
//  5. all lights at once (extremes_exact_cosines): FaceUnits::scan (jnd_fast_face_scan.cpp), PairUnits::scan.
// The driver here sees one unit kind per call (jnd_fast.hpp's Units), chosen by the scene's shading.
// Cell shading bounds by the distance to the next band edge; point lights and the gnomonic method are
// not bounded (every light and face is evaluated at every step).
#include "jnd_fast.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "golden_section.hpp"
#include "jndmesh/csf.hpp"
#include "jndmesh/parallel.hpp"

namespace jndmesh::detail {

FastShared::FastShared(const Context& c, const FaceAnalysis* a)
    : ctx(c),
      analysis(a),
      fixed_light(std::holds_alternative<std::monostate>(c.options.lights)),
      flat(c.scene.shading == Shading::Flat),
      bounded(fast_search_bounded(c.scene)),
      kappa(std::pow(-std::log1p(-c.options.tau), 1.0 / c.scene.psychometric.exponent)),
      tolerance(c.options.bisection_tolerance),
      S_max(largest_sensitivity(c)),
      slope_lo(std::min(c.scene.masking.gamma, 1.0 - c.scene.masking.delta)),
      slope_hi(std::max(c.scene.masking.gamma, 1.0 - c.scene.masking.delta)),
      bound(4096, [&](double c0) { return lower_bound(c0); }) {
  if (!(fixed_light && analysis)) return;
  const FaceAnalysis& an = *analysis;
  const std::int64_t n = static_cast<std::int64_t>(an.contrast.size());
  fixed_T_lb.resize(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(static) num_threads(num_threads())
  for (std::int64_t f = 0; f < n; ++f) {
    const double c0 = an.contrast[f];
    double T_lb = threshold_lower_bound_at(c0, an.regularity[f]);
    if (c0 > 0.0 && std::isfinite(an.threshold[f])) T_lb = std::min(T_lb, an.threshold[f]);
    fixed_T_lb[static_cast<std::size_t>(f)] = T_lb;
  }
}

double FastShared::threshold_lower_bound_at(double c0, double r0) const {
  const Masking& m = ctx.scene.masking;
  const double s = masking_slope(r0, m);
  if (!(s <= 1.0)) return bound(c0);
  return std::max(bound(c0), discrimination_at_slope(c0 * S_max, s, m) / S_max * (1.0 - 1e-12));
}

double FastShared::threshold_any_regularity(const Context& c, double c0, double f0, double f_t) const {
  const Masking& m = c.scene.masking;
  double T = kInf;
  for (const double f : {f0, f_t}) {
    if (std::isnan(f)) continue;
    const double S = c.sensitivity(f);
    // (k2 ĉ)^s grows with s where k2 ĉ > 1 and falls where it is below 1: the smaller dis is at that end.
    T = std::min(T, discrimination_at_slope(c0 * S, m.k2 * c0 * S >= 1.0 ? slope_lo : slope_hi, m) / S);
  }
  return T * (1.0 - 1e-12);
}

double FastShared::largest_sensitivity(const Context& ctx) {
  const Scene& s = ctx.scene;
  auto S_at = [&](double x) { return s.shading == Shading::Flat ? csf_flat(x, s.flat_csf) : ctx.sensitivity(x); };
  double f = 0.0, S = 0.0;
  const double hi = ctx.view.f_nyquist, lo = std::min(ctx.view.f_min, hi);
  for (int i = 0; i <= 256; ++i) S = std::max(S, S_at(lo + (hi - lo) * i / 256.0));
  if (hi > lo) S = std::max(S, detail::golden_max(S_at, lo, hi, 1e-9 * hi, f));
  return S * (1.0 + 1e-6);
}

double FastShared::lower_bound(double c0) const {
  const Scene& s = ctx.scene;
  if (s.shading == Shading::Flat)
    return threshold_lower_bound(c0, S_max, s.flat_masking.s, s.flat_masking.s, s.flat_masking.k1, s.flat_masking.k2,
                                 [&](double x, double) { return discrimination_flat(x, s.flat_masking); });
  return threshold_lower_bound(c0, S_max, slope_lo, slope_hi, s.masking.k1, s.masking.k2,
                               [&](double x, double slope) { return discrimination_at_slope(x, slope, s.masking); });
}

bool fast_search_bounded(const Scene& scene) {
  return std::holds_alternative<DirectionalLight>(scene.light) &&
         (scene.shading == Shading::Flat || scene.method == ContrastMethod::Exact);
}

void VertexLights::start(const Context& ctx, std::int32_t v, const std::vector<Light>* refined) {
  is_set = !refined;
  if (refined)
    lights = *refined;
  else
    axis = vertex_lights(ctx, v, lights, dirs);  // dirs as its scratch, then normalized:
  dirs.resize(lights.size());
  for (std::size_t j = 0; j < lights.size(); ++j) {
    const auto* dl = std::get_if<DirectionalLight>(&lights[j]);
    dirs[j] = dl ? Eigen::Vector3d(dl->direction.normalized()) : Eigen::Vector3d::Zero();  // (point lights: unused)
  }
  x.resize(lights.size()), y.resize(lights.size()), z.resize(lights.size());
  for (std::size_t j = 0; j < lights.size(); ++j) x[j] = dirs[j][0], y[j] = dirs[j][1], z[j] = dirs[j][2];
}

// The driver: per vertex, the scan from the first grid point where some light may reach tau, then the
// bisection walk of the candidate lights (MODEL_NOTES §7), over one unit kind.
class FastSearch {
 public:
  explicit FastSearch(const FastShared& s)
      : sh_(s), ctx_(s.ctx), units_(s.flat ? make_pair_units(s, step_, lights_) : make_face_units(s, step_, lights_)) {}

  // The threshold of v along u: the set's lights, then (a grazing band with `refine`) its refinement
  // lights around the best one, counted where strictly lower (the reference's order of lights).
  // `reuse_vertex`: v may be the vertex of the previous call (same result, the direction-independent
  // state kept).
  VertexThreshold run(std::int32_t v, const Eigen::Vector3d& u, const ScanGrid& grid, bool reuse_vertex = false);

 private:
  // One pass over `lights` (nullptr: the vertex's light set).
  VertexThreshold run_lights(std::int32_t v, const Eigen::Vector3d& u, const ScanGrid& grid, bool reuse_vertex,
                             const std::vector<Light>* lights);
  VertexThreshold search(const ScanGrid& grid);  // the scan and bisections, once set up
  void set_step(double t) {
    if (step_.set(ctx_.mesh, t)) units_->on_step();
  }
  double evaluate(int j, bool margin, std::int32_t* face, bool* dark) {
    ++evaluations_;
    return units_->evaluate(j, margin, face, dark);
  }
  // The crossings of the lights group_[b, e) in (lo, hi] by bisection to the tolerance, keeping the lowest
  // in best / best_light (then the lowest light index); each light visits its own midpoints, but lights on
  // the same path share each step. `confirm_at` > 0: a crossing counts only if its light also reaches tau
  // there (the scan point, for the lights left undecided at it).
  void solve_group(std::size_t b, std::size_t e, double lo, double hi, double& best, int& best_light,
                   double confirm_at = 0.0);

  const FastShared& sh_;
  const Context& ctx_;
  Step step_;
  VertexLights lights_;
  std::unique_ptr<Units> units_;
  std::vector<Light> refined_;   // refinement lights (scratch)
  std::vector<int> group_;       // the lights being bisected
  std::vector<double> reached_;  // per light: its ratio at the scan point (>= 1: reaches tau)
  std::vector<double> upper_;    // per light: >= 1 where the scan left it undecided
  std::uint32_t evaluations_ = 0;
};

// Lights whose bisections have taken the same decisions so far sit in one bracket: each step (the moved
// normals, the faces updated or prepared there, the patterns' CSF values) is then computed once for all
// of them, and the group splits by the light's own decision at the midpoint. The lower part is solved first
// (depth first), so that the upper part, whose crossings lie above the midpoint, is ruled out as soon as a
// light of the lower part has a crossing (the prune: lo >= best). Each light's decisions, hence
// its crossing, are those of the reference's bisection of (lo, hi] (the same midpoints, so that a p that is
// not monotone in the bracket gives the same crossing), each decided by the bounded reach test; a light
// stops once its lower end passes the best, where it can no longer be the minimum. The best (lowest, then
// the lowest light index) does not depend on the order in which the lights are solved.
void FastSearch::solve_group(std::size_t b, std::size_t e, double lo, double hi, double& best, int& best_light,
                             double confirm_at) {
  std::int32_t face = -1;
  bool dark = false;
  while (b < e) {
    // lo = 0: t_0 itself reaches tau (no bracket), the crossing is t_0.
    if (!(lo > 0.0) || !(hi - lo > sh_.tolerance * hi)) {
      for (std::size_t k = b; k < e; ++k) {
        const int j = group_[k];
        if (!(hi < best || (hi == best && j < best_light))) continue;
        if (confirm_at > 0.0) {
          set_step(confirm_at);
          if (evaluate(j, false, &face, &dark) < 1.0) continue;
        }
        best = hi, best_light = j;
      }
      return;
    }
    if (lo >= best) return;
    const double mid = 0.5 * (lo + hi);
    set_step(mid);
    // Reaching lights first (their bracket is (lo, mid]), the others after (mid, hi].
    std::size_t m = b;
    for (std::size_t k = b; k < e; ++k)
      if (evaluate(group_[k], false, &face, &dark) >= 1.0) std::swap(group_[k], group_[m++]);
    solve_group(b, m, lo, mid, best, best_light, confirm_at);
    b = m, lo = mid;
  }
}

VertexThreshold FastSearch::run(std::int32_t v, const Eigen::Vector3d& u, const ScanGrid& grid, bool reuse_vertex) {
  VertexThreshold r = run_lights(v, u, grid, reuse_vertex, nullptr);
  if (r.light < 0) return r;
  const int n_set = static_cast<int>(lights_.size());
  refinement_lights(ctx_, lights_.axis, lights_.lights[static_cast<std::size_t>(r.light)], n_set, refined_);
  if (refined_.empty()) return r;
  VertexThreshold q = run_lights(v, u, grid, false, &refined_);
  q.evaluations += r.evaluations;
  if (q.light >= 0 && q.threshold < r.threshold) {
    q.light += n_set;
    return q;
  }
  r.evaluations = q.evaluations;
  return r;
}

VertexThreshold FastSearch::run_lights(std::int32_t v, const Eigen::Vector3d& u, const ScanGrid& grid,
                                       bool reuse_vertex, const std::vector<Light>* lights) {
  const bool reuse = reuse_vertex && v == step_.v && units_->reusable() && lights_.is_set && !lights;
  step_.start(v, u);
  evaluations_ = 0;
  if (!reuse) {
    lights_.start(ctx_, v, lights);
    units_->start();
  }
  units_->reset_hints();
  units_->setup(reuse);
  return search(grid);
}

VertexThreshold FastSearch::search(const ScanGrid& grid) {
  VertexThreshold out{grid.last};
  const int nL = static_cast<int>(lights_.size());
  // The scan, from the first grid point where some light may reach tau (MODEL_NOTES §7); the lights
  // reaching tau at the first such point are the candidates, the others cannot be the minimum.
  double lowest = kInf;
  for (const double b : units_->light_bound()) lowest = std::min(lowest, b);
  int k = 0;
  while (grid(k) < lowest && grid(k) < grid.last) ++k;
  std::vector<int>& candidates = group_;  // the lights reaching tau at the scan point (solve_group's order is free)
  candidates.clear();
  std::vector<double>& reached = reached_;
  reached.assign(static_cast<std::size_t>(nL), 0.0);
  upper_.assign(static_cast<std::size_t>(nL), 0.0);
  if (lowest <= grid.last) {
    for (;; ++k) {
      const double t = grid(k);
      set_step(t);
      if (units_->scans_lights()) {
        for (int j = 0; j < nL; ++j) evaluations_ += t >= units_->light_bound()[static_cast<std::size_t>(j)] ? 1 : 0;
        units_->scan(reached, upper_);
        for (int j = 0; j < nL; ++j)
          if (reached[static_cast<std::size_t>(j)] >= 1.0) candidates.push_back(j);
      } else {
        for (int j = 0; j < nL; ++j) {
          if (t < units_->light_bound()[static_cast<std::size_t>(j)]) continue;
          std::int32_t face = -1;
          bool dark = false;
          const double r = evaluate(j, false, &face, &dark);
          if (r >= 1.0) candidates.push_back(j);
        }
      }
      if (!candidates.empty() || t >= grid.last) break;
    }
  }
  double best = kInf;
  int best_light = -1;
  if (!candidates.empty()) {
    const double hi0 = grid(k), lo0 = k > 0 ? grid(k - 1) : 0.0;
    solve_group(0, group_.size(), lo0, hi0, best, best_light);
    // Lights left undecided at the scan point: bisected against the best (most are ruled out at the
    // first midpoints, at smaller displacements than the scan point's), and counted only if they also
    // reach tau at the scan point, as the reference requires of a light's crossing.
    group_.clear();
    for (int j = 0; j < nL; ++j)
      if (upper_[static_cast<std::size_t>(j)] >= 1.0 && reached[static_cast<std::size_t>(j)] < 1.0) group_.push_back(j);
    solve_group(0, group_.size(), lo0, hi0, best, best_light, hi0);
  }
  if (best_light >= 0) {
    // The deciding face: the largest probability at the threshold.
    set_step(best);
    out.threshold = best;
    out.light = best_light;
    evaluate(best_light, true, &out.face, &out.dark);
  }
  out.evaluations = evaluations_;
  return out;
}

std::shared_ptr<FastShared> make_fast_shared(const Context& ctx, const FaceAnalysis* base) {
  return std::make_shared<FastShared>(ctx, base);
}

std::shared_ptr<FastSearch> make_fast_search(const FastShared& shared) { return std::make_shared<FastSearch>(shared); }

VertexThreshold fast_threshold(FastSearch& search, std::int32_t v, const Eigen::Vector3d& u, const ScanGrid& grid,
                               bool reuse_vertex) {
  return search.run(v, u, grid, reuse_vertex);
}

}  // namespace jndmesh::detail
