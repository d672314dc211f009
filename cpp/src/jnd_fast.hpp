// The fast JND search's parts (internal; MODEL_NOTES §7, docs/model.md "Two searches, one definition"):
//  - FastShared: what every thread of one jnd call shares (kappa, the threshold bound table);
//  - Step, VertexLights: the vertex being moved, its displacement, and the lights searched;
//  - Units: the model's units of a vertex under each light, behind one interface chosen once per call:
//    FaceUnits (smooth and cell shading, jnd_fast_faces.hpp) or PairUnits (flat, jnd_fast_pairs.hpp);
//  - the driver (the scan and the bisection walk) is FastSearch, in jnd_fast.cpp.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "jnd_bounds.hpp"
#include "jnd_common.hpp"
#include "jndmesh/masking.hpp"

namespace jndmesh::detail {

struct FastShared {
  const Context& ctx;
  const FaceAnalysis* analysis;  // the fixed light's initial state (smooth and cell shading)
  bool fixed_light, flat, bounded;
  double kappa;  // dc / T at p = tau: (-ln(1 - tau))^(1 / exponent) (Eq. 15)
  double tolerance;
  double S_max;  // the largest csf value a pattern can have (before `bound`, which uses it)
  // The range of the masking slope s(r) over every regularity, [gamma, 1 - delta] (Eq. 13; before `bound`).
  double slope_lo, slope_hi;
  BoundTable bound;  // lower bound of the threshold over unknown frequency (and regularity), by c0
  // The fixed light's per-face threshold bound, min(threshold_lower_bound_at(c0, r0), T0) (the analysis
  // knows c0, r0 and T0): it does not depend on the vertex, and each face is in a dozen two-rings.
  std::vector<double> fixed_T_lb;

  FastShared(const Context& c, const FaceAnalysis* a);

  // The smallest T(c0, f, l, r0) over every frequency f, at a known regularity r0 (Eq. 14): at the
  // CSF's peak where s(r0) <= 1 (see threshold_lower_bound), else the bound over every regularity.
  double threshold_lower_bound_at(double c0, double r0) const;
  // The smallest T(c0, f, l, r) over every regularity r and both frequencies f0, f_t (f_t NaN: f0
  // only) (Eq. 14): dis is monotone in s, so its extremes over r are at the ends of s's range.
  double threshold_any_regularity(const Context& c, double c0, double f0, double f_t) const;

 private:
  static double largest_sensitivity(const Context& ctx);
  double lower_bound(double c0) const;
};

// The vertex being searched and its current displacement t along u (steps count from 1 at each vertex:
// a unit's state cached at step k is valid while `index` is k).
struct Step {
  std::int32_t v = -1;
  Eigen::Vector3d u = Eigen::Vector3d::Zero(), moved = Eigen::Vector3d::Zero();  // moved: v's position at t
  double t = 0.0;
  std::uint32_t index = 0;
  void start(std::int32_t vertex, const Eigen::Vector3d& direction) { v = vertex, u = direction, t = 0.0, index = 0; }
  // Moves to displacement t; false where it is already there.
  bool set(const Mesh& mesh, double to) {
    if (to == t && index != 0) return false;
    t = to;
    ++index;
    moved = mesh.vertices().row(v).transpose() + to * u;
    return true;
  }
};

// The lights a vertex is searched under: its light set (or the scene's light), or a set's refinement
// lights; directional lights' unit directions also as arrays (the all-lights loops read them so).
struct VertexLights {
  std::vector<Light> lights;
  std::vector<Eigen::Vector3d> dirs;
  std::vector<double> x, y, z;
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();  // the set's axis (vertex_lights); kept under `refined`
  bool is_set = true;  // the vertex's light set (not refinement lights): the units' state can be reused
  std::size_t size() const { return lights.size(); }
  // `refined`: refinement lights to search instead of the vertex's set (nullptr: the set).
  void start(const Context& ctx, std::int32_t v, const std::vector<Light>* refined);
};

// A unit of the model (a face, flat: an edge pair) under one light: the state every visit needs (64
// bytes: the scan, which visits every unit of every light in play, reads one cache line per unit).
struct UnitLight {
  double c0 = 0.0, A = 0.0;
  double T_lb = 0.0;                  // lower bound of the threshold (any frequency after the move)
  double T0 = kNaN;                   // T(c0, f0, ...), lazily; +inf when c0 = 0 (no initial frequency)
  double t_lb = 0.0;                  // below this displacement the unit cannot reach tau under this light
  double y_max0 = 0.0, y_min0 = 0.0;  // smooth: unquantized extremes before the move
  bool dark = false;
  // Smooth: the anchor at t = 0 is set on the unit's first bounded evaluation (most units never get
  // one: their t_lb is past the threshold), from the brightest cosine before the move.
  bool anchored = false, degenerate = false;
  bool has_r0 = false, has_f0 = false;  // FaceAnchor::r0 and f0 are known
};

// One unit's evaluation at the current step (evaluated = false: its bound ruled it out).
struct Outcome {
  bool evaluated = false;
  double ratio = 0.0, dc = 0.0, T = 0.0;
  std::int32_t face = -1;
};

// The units of one vertex under each of its lights, what the driver sees of them. The driver calls, per
// vertex: start (a new vertex, its lights started), reset_hints and setup (each direction), then at each
// displacement (after Step::set) on_step, and scan or evaluate.
class Units {
 public:
  Units(const Context& ctx, const Step& step, const VertexLights& lights) : ctx_(ctx), step_(step), lights_(lights) {}
  virtual ~Units() = default;
  // A new vertex (step_.v): the state that does not depend on the direction.
  virtual void start() = 0;
  // The units along step_.u; `reuse`: the same vertex as the last setup, along another direction.
  virtual void setup(bool reuse) = 0;
  // Whether setup may reuse the last vertex's state (reusable() and the same vertex and light set).
  virtual bool reusable() const = 0;
  // Called after each Step::set that moved.
  virtual void on_step() {}
  // Whether scan decides every light at once (light sets of directional lights, bounded).
  virtual bool scans_lights() const = 0;
  // Which lights in play reach tau at the current step: reached[j] = the ratio where >= 1; upper[j] >= 1
  // where light j was left undecided (it needs a regularity fit to tell).
  virtual void scan(std::vector<double>& reached, std::vector<double>& upper) = 0;
  // The largest ratio dc / (kappa T) of light j's units at the current step (>= 1: p >= tau), with its
  // unit's face and dark flag. Reach test (margin = false): stops at the first ratio >= 1. Margin: the
  // largest ratio (exact where >= 1), and the deciding unit is the one of largest p.
  virtual double evaluate(int j, bool margin, std::int32_t* face, bool* dark) = 0;

  // Per light: below this displacement none of its units can reach tau.
  const std::vector<double>& light_bound() const { return light_bound_; }
  void reset_hints() { hint_.assign(lights_.size(), 0); }

 protected:
  UnitLight& unit(int i, int j) {
    return units_[static_cast<std::size_t>(i) * lights_.size() + static_cast<std::size_t>(j)];
  }
  // Visits light j's n units, skipping those whose bound rules them out, and keeps the best:
  // `ignored(i, dark)` says whether unit i contributes p = 0 (Context::ignores), `eval(i, x, floor)`
  // evaluates unit i (UnitLight x), or returns an Outcome with evaluated = false when its bound shows
  // that its ratio stays below `floor`.
  template <class Ignored, class Eval>
  double select(int j, bool margin, int n, std::int32_t* face, bool* dark, Ignored&& ignored, Eval&& eval) {
    // Units whose ratio provably stays below `floor` are skipped: 1 for the reach test, the best ratio so
    // far for the margin (whose value is then exact where it is >= 1). The deciding unit is the
    // reference's: the first, in the units' order, of the largest p (which rounds to 1 for large
    // ratios); the reach test starts from the unit that was best for this light last time instead.
    double best = 0.0, best_p = -1.0;
    const int first = margin ? 0 : hint_[static_cast<std::size_t>(j)];
    for (int step = 0; step < n; ++step) {
      const int i = first + step < n ? first + step : first + step - n;
      UnitLight& x = unit(i, j);
      if (step_.t < x.t_lb) continue;
      if (ignored(i, x.dark)) continue;
      const Outcome o = eval(i, x, margin ? best : 1.0);
      if (!o.evaluated) continue;
      if (!margin) {
        if (o.ratio > best) {
          best = o.ratio, *face = o.face, *dark = x.dark;
          hint_[static_cast<std::size_t>(j)] = i;
          if (o.ratio >= 1.0) return o.ratio;
        }
        continue;
      }
      const double p = detection_probability(o.dc, o.T, ctx_.scene.psychometric);
      best = std::max(best, o.ratio);
      if (p > best_p) best_p = p, *face = o.face, *dark = x.dark;
    }
    return best;
  }

  const Context& ctx_;
  const Step& step_;
  const VertexLights& lights_;
  std::vector<UnitLight> units_;  // unit-major: unit i under light j at i * lights + j
  std::vector<double> light_bound_;
  std::vector<int> hint_;  // per light: the unit that had the largest ratio last time (evaluated first)
};

// The unit kind of a call's scene: faces (smooth, cell) or edge pairs (flat).
std::unique_ptr<Units> make_face_units(const FastShared& shared, const Step& step, const VertexLights& lights);
std::unique_ptr<Units> make_pair_units(const FastShared& shared, const Step& step, const VertexLights& lights);

}  // namespace jndmesh::detail
