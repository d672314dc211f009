// The fast JND search (MODEL_NOTES §7): the reference's thresholds (the first crossing of tau on the
// scan grid, then the bisection of its bracket) with far fewer contrast evaluations. docs/model.md,
// "Two searches, one definition", explains the five points; where each lives:
//  1. one move, all lights (vertex normals affine in the move): FastSearch::set_step, setup_smooth
//     and setup_flat;
//  2. proven silence (rotation boxes, the threshold's lower bound): jnd_bounds.hpp, and their per-light
//     loops in jnd_kernels.cpp; applied in setup_lights_smooth, setup_flat_lights, scan_lights and
//     contrast_change_bound_smooth;
//  3. only candidates bisect: FastSearch::search and the bisection walk;
//  4. lazy state (T0, r0, f0 when a bound cannot rule a face out): initial_threshold_smooth,
//     regularity_under, initial_frequency, threshold_after;
//  5. all lights at once (extremes_exact_cosines): FastSearch::scan_lights.
// Cell shading bounds by the distance to the next band edge; point lights and the gnomonic method are
// not bounded (every light and face is evaluated at every step).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "jnd_common.hpp"
#include "jndmesh/contrast.hpp"
#include "jndmesh/csf.hpp"
#include "jndmesh/frequency.hpp"
#include "jndmesh/masking.hpp"
#include "jndmesh/parallel.hpp"
#include "jndmesh/regularity.hpp"

#include "golden_section.hpp"
#include "jnd_bounds.hpp"
#include "jnd_kernels.hpp"

namespace jndmesh::detail {

struct FastShared {
  const Context& ctx;
  const FaceAnalysis* analysis;  // the fixed light's initial state (smooth and cell shading)
  bool fixed_light, flat, bounded;
  double kappa;   // dc / T at p = tau: (-ln(1 - tau))^(1 / exponent) (Eq. 15)
  double energy;  // the effective energy of the light set's lights
  double tolerance;
  double S_max;  // the largest csf value a pattern can have (before `bound`, which uses it)
  // The range of the masking slope s(r) over every regularity, [gamma, 1 - delta] (Eq. 13; before `bound`).
  double slope_lo, slope_hi;
  BoundTable bound;  // lower bound of the threshold over unknown frequency (and regularity), by c0
  // The fixed light's per-face threshold bound, min(threshold_lower_bound_at(c0, r0), T0) (the analysis
  // knows c0, r0 and T0): it does not depend on the vertex, and each face is in a dozen two-rings.
  std::vector<double> fixed_T_lb;

  // The smallest T(c0, f, l, r0) over every frequency f, at a known regularity r0 (Eq. 14): at the
  // CSF's peak where s(r0) <= 1 (see threshold_lower_bound), else the bound over every regularity.
  double threshold_lower_bound_at(double c0, double r0) const {
    const Masking& m = ctx.scene.masking;
    const double s = masking_slope(r0, m);
    if (!(s <= 1.0)) return bound(c0);
    return std::max(bound(c0), discrimination_at_slope(c0 * S_max, s, m) / S_max * (1.0 - 1e-12));
  }

  // The smallest T(c0, f, l, r) over every regularity r and both frequencies f0, f_t (f_t NaN: f0
  // only) (Eq. 14): dis is monotone in s, so its extremes over r are at the ends of s's range.
  double threshold_any_regularity(const Context& c, double c0, double f0, double f_t) const {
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

  FastShared(const Context& c, const FaceAnalysis* a)
      : ctx(c),
        analysis(a),
        fixed_light(std::holds_alternative<std::monostate>(c.options.lights)),
        flat(c.scene.shading == Shading::Flat),
        bounded(fast_search_bounded(c.scene)),
        kappa(std::pow(-std::log1p(-c.options.tau), 1.0 / c.scene.psychometric.exponent)),
        energy(effective_energy(c.scene, c.mesh)),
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

 private:
  // The CSF's largest value on the frequencies a pattern can have, [min(f_min, f_nyquist), f_nyquist]
  // (spatial_frequency clamps to them), Barten's (smooth, cell) or the flat model's: sampled, then
  // refined, with 1e-6 of margin. (Barten's peak from csf_peak is searched on [0.1, 30] cpd only, and a far
  // viewer's Nyquist frequency passes 30 cpd: with the exact bounds at S_max, a peak outside made them
  // overshoot, found by the review's random CSF parameters.)
  static double largest_sensitivity(const Context& ctx) {
    const Scene& s = ctx.scene;
    auto S_at = [&](double x) { return s.shading == Shading::Flat ? csf_flat(x, s.flat_csf) : ctx.sensitivity(x); };
    double f = 0.0, S = 0.0;
    const double hi = ctx.view.f_nyquist, lo = std::min(ctx.view.f_min, hi);
    for (int i = 0; i <= 256; ++i) S = std::max(S, S_at(lo + (hi - lo) * i / 256.0));
    if (hi > lo) S = std::max(S, detail::golden_max(S_at, lo, hi, 1e-9 * hi, f));
    return S * (1.0 + 1e-6);
  }
  double lower_bound(double c0) const {
    const Scene& s = ctx.scene;
    if (s.shading == Shading::Flat)
      return threshold_lower_bound(c0, S_max, s.flat_masking.s, s.flat_masking.s, s.flat_masking.k1, s.flat_masking.k2,
                                   [&](double x, double) { return discrimination_flat(x, s.flat_masking); });
    return threshold_lower_bound(c0, S_max, slope_lo, slope_hi, s.masking.k1, s.masking.k2,
                                 [&](double x, double slope) { return discrimination_at_slope(x, slope, s.masking); });
  }
};

bool fast_search_bounded(const Scene& scene) {
  return std::holds_alternative<DirectionalLight>(scene.light) &&
         (scene.shading == Shading::Flat || scene.method == ContrastMethod::Exact);
}

class FastSearch {
 public:
  explicit FastSearch(const FastShared& s)
      : sh_(s),
        ctx_(s.ctx),
        mesh_(s.ctx.mesh),
        vertex_slot_(s.ctx.mesh.n_vertices(), -1),
        face_slot_(s.ctx.mesh.n_faces(), -1) {}

  // The threshold of vertex v along unit u; `reuse_vertex`: v may be the vertex of the previous call
  // (same result, the direction-independent state kept; see setup_smooth).
  // The threshold of v along u: the set's lights, then (a grazing band with `refine`) its refinement
  // lights around the best one, counted where strictly lower (the reference's order of lights).
  VertexThreshold run(std::int32_t v, const Eigen::Vector3d& u, const ScanGrid& grid, bool reuse_vertex = false);

 private:
  // A face whose contrast the move can change (smooth: a two-ring face; flat: a face of an affected edge).
  struct Face {
    std::int32_t id;
    std::int8_t local[3];       // corners' index among the moved normals (-1: unchanged)
    std::int8_t corner_v = -1;  // the corner that is v (-1: none)
    Eigen::Matrix3d N0 = Eigen::Matrix3d::Zero(), P0 = Eigen::Matrix3d::Zero();  // initial normals and positions
    Eigen::Vector3d A = Eigen::Vector3d::Zero(),
                    B = Eigen::Vector3d::Zero();  // flat: area vector at t = 0, its derivative
    double Q = 0.0;                               // the fastest relative normal change among its corners (per unit t)
    double q[3] = {0, 0, 0};  // each corner's |a_w| / |s_w| (0: unchanged, such as v itself inside the mesh)
    double rho = 0.0;         // lower bound of |N0 b| on the face
    // at the current step
    std::uint32_t step = 0;
    Eigen::Matrix3d N = Eigen::Matrix3d::Zero(), P = Eigen::Matrix3d::Zero();
    PreparedNormals prepared;  // of N, for the exact extremes (prepared_at_step)
    std::uint32_t prepared_step = 0;
    Eigen::Vector3d n = Eigen::Vector3d::Zero();  // flat: the face normal
  };
  // A unit of the model and one light: a face (smooth) or an edge pair (flat). Split in two so that the
  // scan, which visits every unit of every light in play, reads one cache line per unit: the state every
  // visit needs (UnitLight, 64 bytes) and the state of the few units bounded or fitted (UnitAnchor).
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
    bool has_r0 = false, has_f0 = false;  // UnitAnchor::r0 and f0 are known
  };
  struct UnitAnchor {
    double r0 = kNaN;  // regularity, lazily (light sets)
    double f0 = kNaN;  // initial frequency, lazily (light sets)
    // Cosines (and sines) of the angles from the light: the brightest point's (an upper bound where the
    // face is dark, or where the anchor had only a bound) and the darkest vertex's (smooth and cell
    // shading: flat pairs are evaluated exactly).
    // They are known at the anchor: the last displacement at which the unit was evaluated exactly
    // (first 0), with rho_anchor the lower bound of |N b| there; the bounds start from it.
    double cos_a = 1.0, sin_a = 0.0, cos_b = 1.0, sin_b = 0.0;
    double vc[3] = {1, 1, 1}, vs[3] = {0, 0, 0};  // smooth: the vertex cosines with the light, and sines
    bool lit = false;  // smooth: Ymax > 0, so that the brightest point's cosine is known exactly
    double anchor_t = 0.0, rho_anchor = 0.0;
    // Smooth shading: within this distance of anchor_t the unit provably stays below kappa T_lb (from
    // its contrast at the anchor and the rotation bound, or the box at a step that far), so the reach
    // test skips it without the box.
    double silent = 0.0;
  };
  struct Pair {
    int f, g;  // indices into faces_
    std::int32_t opp_f, opp_g;
    double freq0;        // frequency of the initial pattern (light-independent)
    bool moves = false;  // v is opp_f or opp_g: the pattern, and its frequency, move with it
    // The flat CSF at the pattern (light-independent): before the move, and at the current step where
    // the pattern moves.
    double S0 = kNaN, S_t = kNaN;
    std::uint32_t S_step = 0;
  };

  // `reuse`: the same vertex as the last search, along another direction: what does not depend on the
  // direction (the faces' initial state under every light, their regularities, frequencies and the
  // cached contrasts) is kept, the rest (the rates of the normals, the silence bounds, the anchors) redone.
  void setup_smooth(std::int32_t v, const Eigen::Vector3d& u, bool reuse);
  void setup_flat(std::int32_t v, const Eigen::Vector3d& u);
  void setup_flat_lights();  // its units under a light set of directional lights
  // One pass over `lights` (nullptr: the vertex's light set).
  VertexThreshold run_lights(std::int32_t v, const Eigen::Vector3d& u, const ScanGrid& grid, bool reuse_vertex,
                             const std::vector<Light>* lights);
  // The light set (or `lights`), local indices and cached faces of a new vertex.
  void start_vertex(std::int32_t v, const std::vector<Light>* lights = nullptr);
  VertexThreshold search(const ScanGrid& grid);  // the scan and bisections, once set up
  void set_step(double t);
  // Face i's normals and positions at the current step (updated on its first use there).
  Face& face_at_step(int i) {
    Face& fc = faces_[static_cast<std::size_t>(i)];
    return fc.step == step_ ? fc : update_face(fc);
  }
  Face& update_face(Face& fc);
  const Face& prepared_at_step(int i);  // and its prepared normals (bounded searches)
  // Bound on the rotation of a face's (interpolated) normals between the anchor and the current step.
  Rotation rotation_from(const Face& fc, double anchor_t, double rho) const;
  // The anchor (UnitAnchor::anchor_t) at displacement t, from the face's normals N there and its
  // brightest cosine (smooth and cell shading; flat shading evaluates exactly, see evaluate_flat).
  // `exact`: y_max is the brightest cosine (else an upper bound of it).
  static void anchor_smooth(UnitLight& x, UnitAnchor& a, const Eigen::Matrix3d& N, double y_max, bool exact,
                            bool degenerate, const Eigen::Vector3d& l, double t);
  // T = min(T(c0, f0), T(c0, f(t))) of a face past its bound (Eq. 14): the initial one lazily, the one
  // after the move when it matters (dc below kappa T0, or `always`).
  double threshold_after(int i, int j, double f_t, double c, double dc, bool always);
  // The frequency of face fc's pattern after the move (NaN where its contrast c is 0).
  double frequency_after(const Face& fc, const FaceExtremes& e, double c) const {
    return c > 0.0 ? spatial_frequency(fc.P * e.b_min, fc.P * e.b_max, ctx_.view) : kNaN;
  }
  // The half-width of the displacements around unit (x, a)'s anchor at which it provably stays below
  // kappa T_lb, given its extremes' sum A and contrast change dc there (smooth shading; 0: none).
  double silent_radius(const Face& fc, const UnitLight& x, const UnitAnchor& a, double A, double dc) const;
  // Upper bound of the contrast change of a unit at the current step (box over the cosine intervals).
  double contrast_change_bound_smooth(const UnitLight& x, const UnitAnchor& a, const Rotation& r, const Face& fc) const;
  // The largest ratio dc / (kappa T) of light j's units at the current step (>= 1: p >= tau), with its
  // unit's face and dark flag. Reach test (margin = false): stops at the first ratio >= 1. Margin: the
  // largest ratio (exact where >= 1), for the root finder.
  double evaluate(int j, bool margin, std::int32_t* face, bool* dark);
  double evaluate_smooth(int j, bool margin, std::int32_t* face, bool* dark);
  struct Outcome {
    bool evaluated = false;
    double ratio = 0.0, dc = 0.0, T = 0.0;
    std::int32_t face = -1;
  };
  template <class Unit>
  double select(int j, bool margin, int n, std::int32_t* face, bool* dark, Unit&& unit);
  // Whether unit i (a face, flat: an edge pair) contributes p = 0 (Context::ignores), `dark` its light's flag.
  bool unit_ignored(int i, bool dark) const {
    if (!sh_.flat) return ctx_.ignores(faces_[static_cast<std::size_t>(i)].id, dark);
    const Pair& p = pairs_[static_cast<std::size_t>(i)];
    return ctx_.ignores_pair(faces_[static_cast<std::size_t>(p.f)].id, faces_[static_cast<std::size_t>(p.g)].id, dark);
  }
  double evaluate_flat(int j, bool margin, std::int32_t* face, bool* dark);
  // evaluate_flat's reach test under a light set of directional lights: every pair's contrast change
  // first, without branches, then the units past their bounds in select's order.
  double reach_flat(int j);
  std::vector<double> reach_y_, reach_c_, reach_dc_;
  std::vector<unsigned char> reach_pass_;
  // Flat light sets: the faces' normals at the current step as arrays (set_step updates the moving ones),
  // the pairs' faces, and the scan's c0, kappa T_lb and t_lb light-major (a light's pairs contiguous).
  std::vector<double> flat_nx_, flat_ny_, flat_nz_, lm_c0_, lm_kT_, lm_t_lb_;
  std::vector<int> pair_f_, pair_g_;
  // The crossings of the lights group_[b, e) in (lo, hi] by bisection to the tolerance, keeping the lowest
  // in best / best_light (then the lowest light index); each light visits its own midpoints, but lights on
  // the same path share each step. `confirm_at` > 0: a crossing counts only if its light also reaches tau
  // there (the scan point, for the lights left undecided at it).
  void solve_group(std::size_t b, std::size_t e, double lo, double hi, double& best, int& best_light,
                   double confirm_at = 0.0);
  std::vector<int> group_;
  double initial_threshold_smooth(int i, int j);
  double initial_frequency(int i, int j);  // f0 of face i under light j (light sets), lazily
  double regularity_under(int i, int j);
  // A face's row of the regularity fit (Eq. 11) as slots: the face's own, then its edge neighbours' (-1: none).
  using RowSlots = std::array<std::int32_t, 4>;
  RowSlots row_slots(std::int32_t g);
  // The row under light j: the neighbours' contrasts in descending order (a missing one counts as 0,
  // MODEL_NOTES §5), and the face's own contrast.
  double row_under(const RowSlots& r, int j, Eigen::Vector3d& a);
  // The contrast of a slot's face under light j before the move (the light's two-ring column filled).
  double base_contrast(std::int32_t slot, int j) {
    const std::size_t at = static_cast<std::size_t>(j) * slot_cap_ + static_cast<std::size_t>(slot);
    return slot_stamp_[at] == row_stamp_ ? slot_contrast_[at] : shade_slot(slot, j, at);
  }
  double shade_slot(std::int32_t slot, int j, std::size_t at);
  std::int32_t slot_for(std::int32_t g);  // a face's entry in the per-vertex cache
  UnitLight& ul(int i, int j) {
    return unit_light_[static_cast<std::size_t>(i) * lights_.size() + static_cast<std::size_t>(j)];
  }
  UnitAnchor& ua(int i, int j) {
    return unit_anchor_[static_cast<std::size_t>(i) * lights_.size() + static_cast<std::size_t>(j)];
  }

  const FastShared& sh_;
  const Context& ctx_;
  const Mesh& mesh_;
  std::optional<LocalRegularity> regularity_;  // light sets only (built on first use: it holds per-face scratch)

  // the vertex being searched
  std::int32_t v_ = -1;
  Eigen::Vector3d u_, moved_;
  double t_ = 0.0;
  std::uint32_t step_ = 0;
  std::vector<std::int32_t> W_;               // v and its one-ring
  std::vector<Eigen::Vector3d> s_, a_, n_t_;  // area-vector sums, their derivative, normals at t
  std::vector<std::int32_t> vertex_slot_;     // vertex -> index in W_ (for this vertex's search)
  std::vector<Face> faces_;
  std::vector<Pair> pairs_;
  std::vector<Light> lights_;
  bool set_lights_ = true;      // lights_ is the vertex's light set (not refinement lights): its state can be reused
  std::vector<Light> refined_;  // refinement lights (scratch)
  std::vector<Eigen::Vector3d> light_dirs_;
  std::vector<UnitLight> unit_light_;
  std::vector<UnitAnchor> unit_anchor_;  // read only where UnitLight's flags say it is set
  std::vector<double> light_bound_;
  std::vector<int> hint_;        // per light: the unit that had the largest ratio last time (evaluated first)
  std::vector<double> reached_;  // per light: its ratio at the scan point (light sets)
  // Light sets: the directions as arrays, and one face's extremes under all of them (batched shading).
  std::vector<double> lx_, ly_, lz_, y_max_, y_min_;
  bool batched() const { return !sh_.fixed_light && !sh_.flat && sh_.bounded; }
  // The scan under a light set: which lights in play reach tau at the current step (reached[j] = the
  // ratio >= 1), every face shaded under all lights at once. Once one light reaches, the others may be
  // left undecided (upper_[j] >= 1: they need a regularity fit to tell).
  void scan_lights(std::vector<double>& reached);
  // The same for flat shading (a light set of directional lights): each face shaded under all lights once.
  void scan_flat(std::vector<double>& reached);
  bool batched_flat() const { return !sh_.fixed_light && sh_.flat && sh_.bounded; }
  std::vector<double> face_cos_;  // flat: per face and light, its shading at the current step
  // Light sets (smooth and cell shading per face, flat per pair) and light: what the scan reads of each
  // unit, as arrays (the scan's loops over the lights then vectorize): c0, kappa T_lb, and t_lb (+inf
  // where the unit is ignored as dark).
  std::vector<double> scan_c0_, scan_kT_, scan_t_lb_;
  std::vector<double> scan_dc_;           // one face's (pair's) contrast change under every light
  std::vector<double> scan_c_;            // flat: one pair's contrast under every light
  std::vector<unsigned char> scan_pass_;  // and which of them pass the scan's bounds
  std::vector<double> setup_A_, setup_T_lb_, setup_c0_, setup_vc_, setup_t_lb_;  // one face's or pair's, in setup
  void setup_lights_smooth(int i);
  // Flat: T = min(T(c0, f0), T(c0, f(t))) of pair i past its bound (Eq. 14, MODEL_NOTES §8), the one after
  // the move only where it matters (dc below kappa T0, or `always`); the CSF values kept per pair.
  // c0 and T0 are the unit's (T0 NaN until computed here).
  double threshold_flat_after(int i, double c0, double& T0, double c, double dc, bool always);
  // Flat light sets keep their units' state in arrays (pair-major, as the scan's): T_lb, T0 (lazily) and
  // whether both faces were unlit; the final evaluation copies one light's into unit_light_ for select.
  std::vector<double> flat_T_lb_, flat_T0_;
  std::vector<unsigned char> flat_dark_;
  // Units whose threshold needs the regularity fit, and per light the upper bound of their ratio.
  struct Deferred {
    int i, j;
    double c, dc, f_t;
  };
  std::vector<Deferred> deferred_;
  std::vector<double> upper_;
  std::vector<std::pair<double, int>> order_;
  // light sets: contrasts of any face under each light before the move
  std::vector<std::int32_t> face_slot_;
  std::vector<std::int32_t> slot_faces_;
  std::vector<PreparedNormals> slot_prepared_;
  // Per light and slot (light-major: a fit under one light reads one run of memory): the contrasts of
  // the faces outside the two-ring (those of the two-ring are its units' c0), valid where the stamp is
  // this vertex's.
  std::vector<double> slot_contrast_;
  std::vector<std::uint32_t> slot_stamp_;
  std::size_t slot_cap_ = 0;               // slots per light in those
  std::size_t ring_slots_ = 0;             // slots 0 .. ring_slots_ - 1: the two-ring, in faces_' order
  std::vector<std::uint32_t> ring_stamp_;  // per light: its two-ring units' c0 copied into the slots
  std::uint32_t row_stamp_ = 0;            // one per vertex search
  // Per two-ring face, its fit as slots, built on its first fit at this vertex: its own row, and its
  // neighbourhood's rows in LocalRegularity's order.
  struct FitTable {
    bool own_built = false, rows_built = false;
    RowSlots own{};
    std::vector<RowSlots> rows;
  };
  std::vector<FitTable> fit_tables_;
  std::vector<std::int32_t> neighborhood_;  // scratch
  std::uint32_t evaluations_ = 0;
};

// ---- smooth and cell shading ---------------------------------------------------------------------

void FastSearch::setup_smooth(std::int32_t v, const Eigen::Vector3d& u, bool reuse) {
  const auto V = mesh_.vertices();
  const auto VN = mesh_.vertex_normals();
  const auto& F = mesh_.faces();
  const std::size_t nL = lights_.size();
  // Area-vector sums of v and its one-ring, and their derivative in t: in a face with v at corner k
  // the area vector (p1 - p0) x (p2 - p0) = p0 x p1 + p1 x p2 + p2 x p0 changes by u x (p_k+1 - p_k+2).
  for (std::size_t i = 0; i < W_.size(); ++i) {
    Eigen::Vector3d s = Eigen::Vector3d::Zero(), a = Eigen::Vector3d::Zero();
    for (const std::int32_t g : mesh_.vertex_faces()[static_cast<std::size_t>(W_[i])]) {
      const Eigen::Vector3d p0 = V.row(F(g, 0)).transpose(), p1 = V.row(F(g, 1)).transpose(),
                            p2 = V.row(F(g, 2)).transpose();
      s += (p1 - p0).cross(p2 - p0);
      for (int k = 0; k < 3; ++k)
        if (F(g, k) == v) {
          const Eigen::Vector3d pk1 = V.row(F(g, (k + 1) % 3)).transpose(), pk2 = V.row(F(g, (k + 2) % 3)).transpose();
          a += u.cross(pk1 - pk2);
        }
    }
    s_[i] = s;
    a_[i] = a;
  }
  const auto& ring2 = mesh_.two_ring_faces()[static_cast<std::size_t>(v)];
  faces_.resize(ring2.size());
  if (fit_tables_.size() < faces_.size()) fit_tables_.resize(faces_.size());
  if (!reuse)
    for (FitTable& t : fit_tables_) t.own_built = t.rows_built = false;
  for (std::size_t i = 0; i < ring2.size(); ++i) {
    Face& fc = faces_[i];
    fc.id = ring2[i];
    fc.step = fc.prepared_step = 0;  // steps count from 1 at every vertex
    fc.Q = 0.0;
    fc.corner_v = -1;
    double min_dot = 1.0;
    for (int k = 0; k < 3; ++k) {
      const std::int32_t w = F(fc.id, k);
      const std::int32_t slot = vertex_slot_[static_cast<std::size_t>(w)];
      fc.local[k] = static_cast<std::int8_t>(slot);
      fc.N0.col(k) = VN.row(w).transpose();
      fc.P0.col(k) = V.row(w).transpose();
      if (w == v) fc.corner_v = static_cast<std::int8_t>(k);
      fc.q[k] = 0.0;
      if (slot >= 0) {
        const double sn = s_[static_cast<std::size_t>(slot)].norm();
        fc.q[k] = sn > 0 ? a_[static_cast<std::size_t>(slot)].norm() / sn : kInf;
        fc.Q = std::max(fc.Q, fc.q[k]);
      }
    }
    for (int k = 0; k < 3; ++k) min_dot = std::min(min_dot, fc.N0.col(k).dot(fc.N0.col((k + 1) % 3)));
    fc.rho = min_dot > 0 ? std::sqrt(min_dot) : 0.0;
  }

  // Initial state of every face under every light, and the displacement below which it is silent.
  if (!reuse) {
    unit_light_.assign(faces_.size() * nL, UnitLight{});
    unit_anchor_.resize(faces_.size() * nL);
  }
  light_bound_.assign(nL, kInf);
  const Scene& sc = ctx_.scene;
  for (std::size_t i = 0; i < faces_.size(); ++i) {
    const Face& fc = faces_[i];
    // Light sets: the face's initial cosines under every light at once (hemisphere faces).
    const PreparedNormals* base =
        sh_.fixed_light && sh_.analysis
            ? nullptr
            : &slot_prepared_[static_cast<std::size_t>(face_slot_[static_cast<std::size_t>(fc.id)])];
    const bool batch = !reuse && batched() && base && base->hemisphere;
    if (batch) extremes_exact_cosines(*base, lx_.data(), ly_.data(), lz_.data(), nL, y_max_.data(), y_min_.data());
    if (batch && sc.shading == Shading::Smooth && fc.rho > 0.0 && std::isfinite(fc.Q)) {
      setup_lights_smooth(static_cast<int>(i));
      continue;
    }
    for (std::size_t j = 0; j < nL; ++j) {
      UnitLight& x = ul(static_cast<int>(i), static_cast<int>(j));
      double y_max = 0.0, y_min = 0.0;  // unquantized extremes
      bool degenerate = false;          // found by sampling: no bound
      if (reuse) {
        x.anchored = false;  // the anchors and t_lb below depend on the direction, nothing else does
        y_max = x.y_max0, y_min = x.y_min0, degenerate = x.degenerate;
      } else if (sh_.fixed_light && sh_.analysis) {
        const FaceAnalysis& a = *sh_.analysis;
        degenerate = a.degenerate[fc.id] != 0;
        x.c0 = a.contrast[fc.id];
        x.T0 = x.c0 > 0.0 ? a.threshold[fc.id] : kInf;
        ua(static_cast<int>(i), static_cast<int>(j)).r0 = a.regularity[fc.id];
        x.has_r0 = true;
        x.dark = a.luminance_max[fc.id] == sc.display.black_luminance;
        if (sc.shading == Shading::Cell) {
          const FaceExtremes e = extremes(lights_[j], sc.method, fc.N0, fc.P0);
          y_max = e.y_max, y_min = e.y_min;
        } else {
          y_max = (a.luminance_max[fc.id] - sc.display.black_luminance) / ctx_.global_luminance;
          y_min = (a.luminance_min[fc.id] - sc.display.black_luminance) / ctx_.global_luminance;
        }
      } else if (batch) {
        y_max = y_max_[j], y_min = y_min_[j];
        FaceExtremes e;
        e.y_max = y_max, e.y_min = y_min;
        x.c0 = contrast_of(ctx_, e);
        x.dark = y_max == 0.0;
      } else {
        const std::int32_t slot = face_slot_[static_cast<std::size_t>(fc.id)];
        const FaceExtremes e = sh_.bounded
                                   ? extremes_exact(slot_prepared_[static_cast<std::size_t>(slot)], light_dirs_[j])
                                   : extremes(lights_[j], sc.method, fc.N0, fc.P0);
        y_max = e.y_max, y_min = e.y_min;
        degenerate = e.degenerate;
        x.c0 = contrast_of(ctx_, e);
        x.dark = e.y_max == 0.0;
      }
      if (!reuse) {
        x.A = y_max + y_min + 2.0 * ctx_.black;
        // The fixed light's analysis knows the regularity: the bound over frequencies at its masking slope
        // (computed once per call); light sets: over every regularity (tightened once the face is fitted).
        x.T_lb = sh_.fixed_light && sh_.analysis ? sh_.fixed_T_lb[static_cast<std::size_t>(fc.id)] : sh_.bound(x.c0);
        x.y_max0 = y_max, x.y_min0 = y_min, x.degenerate = degenerate;
      }
      if (!sh_.bounded || fc.rho <= 0.0 || !std::isfinite(fc.Q)) {
        x.t_lb = 0.0;
      } else {
        // Both extremes move by at most the chord of the rotation: 2 sin(phi / 2) >= delta.
        const double delta = sc.shading == Shading::Cell ? std::min(band_edge_distance(y_max, sc.cell_bands),
                                                                    band_edge_distance(y_min, sc.cell_bands))
                                                         : smooth_critical_change(x.A, sh_.kappa * x.T_lb);
        x.t_lb = delta >= 2.0 ? kInf : smallest_displacement(fc.Q, fc.rho, true, sin_of_chord(delta));
        // A dark face stays dark until its brightest normal turns past the terminator (where it is dark
        // its brightest cosine is at most its largest vertex cosine).
        if (!(y_max > 0.0)) {
          const Eigen::Vector3d vc = fc.N0.transpose() * light_dirs_[j];
          const double cos_a = std::clamp(vc.maxCoeff(), -1.0, 1.0);
          if (cos_a < 0.0) x.t_lb = std::max(x.t_lb, smallest_displacement(fc.Q, fc.rho, true, -cos_a));
        }
      }
      light_bound_[j] = std::min(light_bound_[j], x.t_lb);
    }
  }
  if (batched()) {  // the scan's arrays
    const std::size_t n = faces_.size() * nL;
    scan_c0_.resize(n), scan_kT_.resize(n), scan_t_lb_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const UnitLight& x = unit_light_[k];
      scan_c0_[k] = x.c0, scan_kT_[k] = sh_.kappa * x.T_lb;
      scan_t_lb_[k] = unit_ignored(static_cast<int>(k / nL), x.dark) ? kInf : x.t_lb;
    }
  }
}

// setup_smooth's unit loop for face i under a light set (smooth shading, its extremes in y_max_, y_min_):
// the same values in loops that vectorize, into the units (field by field: they are freshly reset).
void FastSearch::setup_lights_smooth(int i) {
  const std::size_t nL = lights_.size();
  const Face& fc = faces_[static_cast<std::size_t>(i)];
  setup_A_.resize(nL), setup_T_lb_.resize(nL), setup_c0_.resize(nL), setup_vc_.resize(nL), setup_t_lb_.resize(nL);
  double *A = setup_A_.data(), *T_lb = setup_T_lb_.data(), *c0 = setup_c0_.data(), *vc = setup_vc_.data();
  const double black = ctx_.black;
  const double* y_max = y_max_.data();
  const double* y_min = y_min_.data();
  for (std::size_t j = 0; j < nL; ++j) {  // contrast_of (smooth: michelson), A
    c0[j] = michelson(y_max[j], y_min[j], black);
    A[j] = y_max[j] + y_min[j] + 2.0 * black;
  }
  for (std::size_t j = 0; j < nL; ++j) T_lb[j] = sh_.bound(c0[j]);
  const double n00 = fc.N0(0, 0), n10 = fc.N0(1, 0), n20 = fc.N0(2, 0), n01 = fc.N0(0, 1), n11 = fc.N0(1, 1),
               n21 = fc.N0(2, 1), n02 = fc.N0(0, 2), n12 = fc.N0(1, 2), n22 = fc.N0(2, 2);
  for (std::size_t j = 0; j < nL; ++j) {  // the largest vertex cosine (a dark face's brightest is below it)
    const double a = n00 * lx_[j] + n10 * ly_[j] + n20 * lz_[j], b = n01 * lx_[j] + n11 * ly_[j] + n21 * lz_[j];
    const double c = n02 * lx_[j] + n12 * ly_[j] + n22 * lz_[j], ab = a < b ? b : a;
    vc[j] = ab < c ? c : ab;
  }
  smooth_silence_bounds(nL, A, y_max, vc, T_lb, sh_.kappa, fc.Q, fc.rho, setup_t_lb_.data());
  for (std::size_t j = 0; j < nL; ++j) {
    UnitLight& x = ul(i, static_cast<int>(j));
    x.c0 = c0[j], x.A = A[j], x.T_lb = T_lb[j], x.t_lb = setup_t_lb_[j];
    x.dark = y_max[j] == 0.0;
    x.y_max0 = y_max[j], x.y_min0 = y_min[j];
    light_bound_[j] = std::min(light_bound_[j], x.t_lb);
  }
}

std::int32_t FastSearch::slot_for(std::int32_t g) {
  std::int32_t& slot = face_slot_[static_cast<std::size_t>(g)];
  if (slot < 0) {
    slot = static_cast<std::int32_t>(slot_faces_.size());
    slot_faces_.push_back(g);
    Eigen::Matrix3d N;
    for (int k = 0; k < 3; ++k) N.col(k) = mesh_.vertex_normals().row(mesh_.faces()(g, k)).transpose();
    if (slot_prepared_.size() < slot_faces_.size()) slot_prepared_.resize(slot_faces_.size());
    slot_prepared_[static_cast<std::size_t>(slot)] = prepare_normals(N);
    if (slot_faces_.size() > slot_cap_) {  // grow, keeping this vertex's entries
      const std::size_t cap = std::max<std::size_t>(256, 2 * slot_cap_), nL = lights_.size();
      std::vector<double> contrast(cap * nL);
      std::vector<std::uint32_t> stamp(cap * nL, 0);
      for (std::size_t j = 0; j < nL && slot_cap_ > 0; ++j) {
        std::copy_n(slot_contrast_.begin() + static_cast<std::ptrdiff_t>(j * slot_cap_), slot_cap_,
                    contrast.begin() + static_cast<std::ptrdiff_t>(j * cap));
        std::copy_n(slot_stamp_.begin() + static_cast<std::ptrdiff_t>(j * slot_cap_), slot_cap_,
                    stamp.begin() + static_cast<std::ptrdiff_t>(j * cap));
      }
      slot_contrast_.swap(contrast);
      slot_stamp_.swap(stamp);
      slot_cap_ = cap;
    }
  }
  return slot;
}

double FastSearch::shade_slot(std::int32_t slot, int j, std::size_t at) {
  const PreparedNormals& pn = slot_prepared_[static_cast<std::size_t>(slot)];
  double c;
  if (sh_.bounded && pn.hemisphere) {
    FaceExtremes e;  // only the two cosines matter for a contrast
    extremes_exact_cosines(pn, light_dirs_[static_cast<std::size_t>(j)], &e.y_max, &e.y_min);
    c = contrast_of(ctx_, e);
  } else if (sh_.bounded) {
    c = contrast_of(ctx_, extremes_exact(pn, light_dirs_[static_cast<std::size_t>(j)]));
  } else {
    const std::int32_t g = slot_faces_[static_cast<std::size_t>(slot)];
    Eigen::Matrix3d P;
    for (int k = 0; k < 3; ++k) P.col(k) = mesh_.vertices().row(mesh_.faces()(g, k)).transpose();
    c = contrast_of(ctx_, extremes(lights_[static_cast<std::size_t>(j)], ctx_.scene.method, pn.N, P));
  }
  slot_contrast_[at] = c;
  slot_stamp_[at] = row_stamp_;
  return c;
}

FastSearch::RowSlots FastSearch::row_slots(std::int32_t g) {
  RowSlots r;
  r[0] = slot_for(g);
  for (int k = 0; k < 3; ++k) {
    const std::int32_t h = mesh_.face_adjacency()(g, k);
    r[static_cast<std::size_t>(k) + 1] = h >= 0 ? slot_for(h) : -1;
  }
  return r;
}

double FastSearch::row_under(const RowSlots& r, int j, Eigen::Vector3d& a) {
  for (int k = 0; k < 3; ++k) {
    const std::int32_t h = r[static_cast<std::size_t>(k) + 1];
    a[k] = h >= 0 ? base_contrast(h, j) : 0.0;
  }
  std::sort(a.data(), a.data() + 3, std::greater<double>());
  return base_contrast(r[0], j);
}

// The regularity of face i under light j, as LocalRegularity computes it (the same rows in the same
// order), from this search's cached neighbourhoods and rows.
double FastSearch::regularity_under(int i, int j) {
  UnitLight& x = ul(i, j);
  UnitAnchor& xa = ua(i, j);
  if (!x.has_r0) {
    if (!regularity_) regularity_.emplace(mesh_, ctx_.scene);
    const std::int32_t f = faces_[static_cast<std::size_t>(i)].id;
    if (ring_stamp_[static_cast<std::size_t>(j)] != row_stamp_) {  // the two-ring's contrasts, set up with the units
      for (std::size_t k = 0; k < ring_slots_; ++k) {
        const std::size_t at = static_cast<std::size_t>(j) * slot_cap_ + k;
        slot_contrast_[at] = ul(static_cast<int>(k), j).c0;
        slot_stamp_[at] = row_stamp_;
      }
      ring_stamp_[static_cast<std::size_t>(j)] = row_stamp_;
    }
    FitTable& table = fit_tables_[static_cast<std::size_t>(i)];
    if (!table.own_built) table.own = row_slots(f), table.own_built = true;
    Eigen::Vector3d own_a;
    const double own_c = row_under(table.own, j, own_a);
    if (own_a.isZero(0.0)) {
      xa.r0 = std::fabs(own_c);  // the prediction is 0 whatever the fit
    } else {
      if (!table.rows_built) {
        regularity_->neighborhood(f, neighborhood_);
        table.rows.clear();
        for (const std::int32_t g : neighborhood_) table.rows.push_back(row_slots(g));
        table.rows_built = true;
      }
      RegularityFit fit;
      Eigen::Vector3d a;
      for (const RowSlots& r : table.rows) {
        const double c = row_under(r, j, a);
        fit.add(a, c);
      }
      xa.r0 = fit.residual(own_c, own_a);
    }
    x.has_r0 = true;
  }
  return xa.r0;
}

double FastSearch::initial_threshold_smooth(int i, int j) {
  UnitLight& x = ul(i, j);
  if (std::isnan(x.T0)) {
    if (!(x.c0 > 0.0)) {
      x.T0 = kInf;
    } else {
      const double r0 = regularity_under(i, j);
      x.T0 = face_threshold(ctx_, x.c0, r0, initial_frequency(i, j));
      // r0 known: the unit's bound over frequencies tightens to its masking slope (later steps skip more).
      x.T_lb = std::max(x.T_lb, std::min(x.T0, sh_.threshold_lower_bound_at(x.c0, r0)));
      if (batched())
        scan_kT_[static_cast<std::size_t>(i) * lights_.size() + static_cast<std::size_t>(j)] = sh_.kappa * x.T_lb;
    }
  }
  return x.T0;
}

double FastSearch::initial_frequency(int i, int j) {
  UnitLight& x = ul(i, j);
  UnitAnchor& xa = ua(i, j);
  if (!x.has_f0) {
    const Face& fc = faces_[static_cast<std::size_t>(i)];
    const FaceExtremes e =
        sh_.bounded
            ? extremes_exact(slot_prepared_[static_cast<std::size_t>(face_slot_[static_cast<std::size_t>(fc.id)])],
                             light_dirs_[static_cast<std::size_t>(j)])
            : extremes(lights_[static_cast<std::size_t>(j)], ctx_.scene.method, fc.N0, fc.P0);
    xa.f0 = spatial_frequency(fc.P0 * e.b_min, fc.P0 * e.b_max, ctx_.view);
    x.has_f0 = true;
  }
  return xa.f0;
}

// Returns T, or (not `always`) a lower bound of T where that already shows dc < kappa T: callers only
// compare dc / (kappa T) with 1, and the margin pass (`always`) gets the exact value.
double FastSearch::threshold_after(int i, int j, double f_t, double c, double dc, bool always) {
  // p >= tau  <=>  dc >= kappa T, with T the smaller of the thresholds at f0 and f(t) (Eq. 15).
  UnitLight& x = ul(i, j);
  const bool known = !std::isnan(x.T0);  // fixed light, or computed before
  if (!known && !always && x.c0 > 0.0) {
    // Light sets: the regularity r0 (a least-squares fit over the face's neighbourhood under this
    // light) is the costly part of T. T is monotone in the masking slope s(r), which lies between
    // s_lo and s_hi whatever r0: the smaller of T at both ends, at f0 and f(t), bounds T from below,
    // and a change below kappa times that bound cannot reach tau (Eqs. 13-15).
    const double T_lo = sh_.threshold_any_regularity(ctx_, x.c0, initial_frequency(i, j), f_t);
    if (dc < sh_.kappa * T_lo) return T_lo;
  }
  double T = initial_threshold_smooth(i, j);
  if ((dc < sh_.kappa * T || always) && c > 0.0) {
    const double r0 = x.c0 > 0.0 ? regularity_under(i, j) : 0.0;  // dis(0, r) = 1 for every r
    T = std::min(T, face_threshold(ctx_, x.c0, r0, f_t));
  }
  return T;
}

FastSearch::Face& FastSearch::update_face(Face& fc) {
  fc.step = step_;
  if (sh_.flat) {
    if (fc.corner_v >= 0) {  // incident to v: its normal moves
      const Eigen::Vector3d c = fc.A + t_ * fc.B;
      const double n = c.norm();
      fc.n = n > 0 ? Eigen::Vector3d(c / n) : Eigen::Vector3d::Zero();
    }
    return fc;
  }
  fc.N = fc.N0;
  fc.P = fc.P0;
  for (int k = 0; k < 3; ++k)
    if (fc.local[k] >= 0) fc.N.col(k) = n_t_[static_cast<std::size_t>(fc.local[k])];
  if (fc.corner_v >= 0) fc.P.col(fc.corner_v) = moved_;
  return fc;
}

const FastSearch::Face& FastSearch::prepared_at_step(int i) {
  Face& fc = face_at_step(i);
  if (fc.prepared_step != step_) fc.prepared = prepare_normals(fc.N), fc.prepared_step = step_;
  return fc;
}

// Visits light j's units, skipping those whose threshold bound rules them out, and keeps the best:
// `unit(i, x, floor)` evaluates unit i (UnitLight x), or returns an Outcome with evaluated = false
// when its bound shows that its ratio stays below `floor`.
template <class Unit>
double FastSearch::select(int j, bool margin, int n, std::int32_t* face, bool* dark, Unit&& unit) {
  // Units whose ratio provably stays below `floor` are skipped: 1 for the reach test, the best ratio so
  // far for the margin (whose value is then exact where it is >= 1). The deciding unit is the
  // reference's: the first, in the units' order, of the largest p (which rounds to 1 for large
  // ratios); the reach test starts from the unit that was best for this light last time instead.
  double best = 0.0, best_p = -1.0;
  const int first = margin ? 0 : hint_[static_cast<std::size_t>(j)];
  for (int step = 0; step < n; ++step) {
    const int i = first + step < n ? first + step : first + step - n;
    UnitLight& x = ul(i, j);
    if (t_ < x.t_lb) continue;
    if (unit_ignored(i, x.dark)) continue;
    const Outcome o = unit(i, x, margin ? best : 1.0);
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

double FastSearch::evaluate_smooth(int j, bool margin, std::int32_t* face, bool* dark) {
  const double kappa = sh_.kappa;
  const Eigen::Vector3d& l = light_dirs_[static_cast<std::size_t>(j)];
  return select(j, margin, static_cast<int>(faces_.size()), face, dark, [&](int i, UnitLight& x, double floor) {
    Outcome o;
    UnitAnchor& xa = ua(i, j);
    if (sh_.bounded) {
      const Face& f0 = faces_[static_cast<std::size_t>(i)];
      if (!x.anchored)
        anchor_smooth(x, xa, f0.N0, x.y_max0, true, x.degenerate, l, 0.0);
      else if (floor >= 1.0 && std::fabs(t_ - xa.anchor_t) < xa.silent)
        return o;
      const Rotation r = rotation_from(f0, xa.anchor_t, xa.rho_anchor);
      if (!r.unbounded && contrast_change_bound_smooth(x, xa, r, f0) < floor * kappa * x.T_lb) {
        // The box grows with the distance from the anchor: silent at every step at most as far (the margin
        // pass's floor may pass 1, when the box shows less than kappa T_lb).
        if (floor <= 1.0) xa.silent = std::max(xa.silent, std::fabs(t_ - xa.anchor_t));
        return o;
      }
    }
    if (sh_.bounded && ctx_.scene.shading == Shading::Smooth) {
      // Before shading the face exactly: its darkest cosine is its smallest vertex cosine, and its
      // brightest lies between the largest, vc_max, and vc_max / rho, rho^2 the smallest dot product of
      // its normals (n(b) · l = N b · l / |N b|, |N b| >= rho): if that range keeps the contrast change
      // below the bound, the face is skipped and anchored with the upper end (1e-9 of margin for the
      // rounding of the exact shading).
      const Face& fn = face_at_step(i);
      const Eigen::Vector3d vc = fn.N.transpose() * l;
      double min_dot = 1.0;
      for (int k = 0; k < 3; ++k) min_dot = std::min(min_dot, fn.N.col(k).dot(fn.N.col((k + 1) % 3)));
      const double vc_max = vc.maxCoeff();
      if (min_dot > 0.0) {
        const double y_min = std::max(0.0, vc.minCoeff());
        const double M_lo = std::max(0.0, vc_max) * (1.0 - 1e-9);
        const double M_hi = vc_max > 0.0 ? std::min(1.0, vc_max / std::sqrt(min_dot) * (1.0 + 1e-9)) : 0.0;
        const double dc_hi = std::max(michelson(M_hi, std::max(0.0, y_min * (1.0 - 1e-9)), ctx_.black) - x.c0,
                                      x.c0 - michelson(M_lo, std::min(M_lo, y_min * (1.0 + 1e-9)), ctx_.black));
        if (dc_hi < floor * kappa * x.T_lb) {
          anchor_smooth(x, xa, fn.N, M_hi, false, false, l, t_);
          return o;
        }
      }
    }
    const Face& fc = sh_.bounded ? prepared_at_step(i) : face_at_step(i);  // unbounded: no prepared normals
    if (sh_.bounded && fc.prepared.hemisphere) {
      // The two cosines first (where they lie is needed only for the frequency, past the bound).
      FaceExtremes ec;
      extremes_exact_cosines(fc.prepared, l, &ec.y_max, &ec.y_min);
      anchor_smooth(x, xa, fc.N, ec.y_max, true, false, l, t_);  // the new anchor
      const double dc = std::fabs(contrast_of(ctx_, ec) - x.c0);
      if (ctx_.scene.shading == Shading::Smooth)
        xa.silent =
            silent_radius(faces_[static_cast<std::size_t>(i)], x, xa, ec.y_max + ec.y_min + 2.0 * ctx_.black, dc);
      if (dc == 0.0 || dc < floor * kappa * x.T_lb) return o;
    }
    const FaceExtremes e = sh_.bounded ? extremes_exact(fc.prepared, l)
                                       : extremes(lights_[static_cast<std::size_t>(j)], ctx_.scene.method, fc.N, fc.P);
    if (sh_.bounded && !fc.prepared.hemisphere)
      anchor_smooth(x, xa, fc.N, e.y_max, true, e.degenerate, l, t_);  // the new anchor
    const double c = contrast_of(ctx_, e);
    o.dc = std::fabs(c - x.c0);
    if (o.dc == 0.0 || o.dc < floor * kappa * x.T_lb) return o;
    o.T = threshold_after(i, j, frequency_after(fc, e, c), c, o.dc, margin);
    o.evaluated = true;
    o.ratio = o.dc / (kappa * o.T);
    o.face = fc.id;
    return o;
  });
}

// ---- flat shading (MODEL_NOTES §8) ---------------------------------------------------------------

void FastSearch::setup_flat(std::int32_t v, const Eigen::Vector3d& u) {
  const auto V = mesh_.vertices();
  const auto FN = mesh_.face_normals();
  const auto& F = mesh_.faces();
  const auto& adj = mesh_.face_adjacency();
  const std::size_t nL = lights_.size();
  pairs_.clear();
  // The faces are written over the previous vertex's (a Face is large, and flat shading sets few of its
  // fields), then the vector cut to the count.
  std::size_t count = 0;
  auto add_face = [&](std::int32_t g) {
    for (std::size_t i = 0; i < count; ++i)
      if (faces_[i].id == g) return static_cast<int>(i);
    if (count == faces_.size()) faces_.emplace_back();
    Face& fc = faces_[count++];
    fc.id = g;
    fc.step = 0;
    fc.local[0] = fc.local[1] = fc.local[2] = -1;
    fc.corner_v = -1;
    fc.A.setZero(), fc.B.setZero(), fc.Q = 0.0;
    fc.n = FN.row(g).transpose();
    for (int k = 0; k < 3; ++k) fc.P0.col(k) = V.row(F(g, k)).transpose();
    for (int k = 0; k < 3; ++k)
      if (F(g, k) == v) {
        fc.corner_v = static_cast<std::int8_t>(k);
        fc.A = (fc.P0.col(1) - fc.P0.col(0)).cross(fc.P0.col(2) - fc.P0.col(0));
        fc.B = u.cross(fc.P0.col((k + 1) % 3) - fc.P0.col((k + 2) % 3));
        const double an = fc.A.norm();
        fc.Q = an > 0 ? fc.B.norm() / an : kInf;
      }
    return static_cast<int>(count - 1);
  };
  // The pairs in the reference's order: each interior edge of each face incident to v, once.
  for (const std::int32_t f : mesh_.vertex_faces()[static_cast<std::size_t>(v)]) {
    for (int k = 0; k < 3; ++k) {
      const std::int32_t g = adj(f, k);
      if (g < 0) continue;
      bool seen = false;
      for (const Pair& p : pairs_)
        seen = seen || (faces_[static_cast<std::size_t>(p.f)].id == g && faces_[static_cast<std::size_t>(p.g)].id == f);
      if (seen) continue;
      const std::int32_t a = F(f, k), b = F(f, (k + 1) % 3);
      Pair p{add_face(f), add_face(g), F(f, (k + 2) % 3), opposite_vertex(F, g, a, b), 0.0};
      p.freq0 = spatial_frequency(V.row(p.opp_f).transpose(), V.row(p.opp_g).transpose(), ctx_.view);
      p.moves = p.opp_f == v || p.opp_g == v;
      pairs_.push_back(p);
    }
  }
  faces_.resize(count);
  light_bound_.assign(nL, kInf);
  for (Pair& p : pairs_) p.S0 = csf_flat(p.freq0, ctx_.scene.flat_csf);
  if (batched_flat()) return setup_flat_lights();
  unit_light_.assign(pairs_.size() * nL, UnitLight{});
  const bool point = !sh_.bounded;
  for (std::size_t i = 0; i < pairs_.size(); ++i) {
    const Pair& p = pairs_[i];
    const Face &ff = faces_[static_cast<std::size_t>(p.f)], &fg = faces_[static_cast<std::size_t>(p.g)];
    const double Q = std::max(ff.Q, fg.Q);
    // A pattern that does not move keeps its frequency, so its threshold is T(c0, f0) at every step:
    // bounded by max(1, k1 (k2 c0 S0)^s) / S0 at its own CSF value S0 instead of the largest one.
    const DalyMasking& dm = ctx_.scene.flat_masking;
    for (std::size_t j = 0; j < nL; ++j) {
      UnitLight& x = ul(static_cast<int>(i), static_cast<int>(j));
      const Eigen::Vector3d& l = light_dirs_[j];
      const double cos_f = point ? 0.0 : ff.n.dot(l), cos_g = point ? 0.0 : fg.n.dot(l);
      const double y1 = point ? flat_shade(lights_[j], ff.n, ff.P0.rowwise().mean()) : std::clamp(cos_f, 0.0, 1.0);
      const double y2 = point ? flat_shade(lights_[j], fg.n, fg.P0.rowwise().mean()) : std::clamp(cos_g, 0.0, 1.0);
      x.c0 = pair_contrast(y1, y2, ctx_.black);
      x.A = y1 + y2 + 2.0 * ctx_.black;
      x.dark = y1 == 0.0 && y2 == 0.0;
      x.T_lb = sh_.bound(x.c0);
      if (!p.moves && p.S0 > 0.0) {
        const double k = dm.s == 1.0 ? dm.k1 * dm.k2 * x.c0 * p.S0 : dm.k1 * std::pow(dm.k2 * x.c0 * p.S0, dm.s);
        x.T_lb = std::max(x.T_lb, std::max(1.0, k) / p.S0 * (1.0 - 1e-12));
      }
      if (!sh_.bounded || !std::isfinite(Q)) {
        x.t_lb = 0.0;
      } else {
        const double delta = smooth_critical_change(x.A, sh_.kappa * x.T_lb);
        x.t_lb = delta >= 2.0 ? kInf : smallest_displacement(Q, 1.0, false, sin_of_chord(delta));
        // Two dark faces stay dark until one of them turns past the terminator.
        if (x.dark && cos_f < 0.0 && cos_g < 0.0)
          x.t_lb = std::max(x.t_lb, std::min(smallest_displacement(ff.Q, 1.0, false, -std::max(cos_f, -1.0)),
                                             smallest_displacement(fg.Q, 1.0, false, -std::max(cos_g, -1.0))));
      }
      light_bound_[j] = std::min(light_bound_[j], x.t_lb);
    }
  }
}

// setup_flat's unit loop for a light set of directional lights: the same values, each pair's lights in
// loops that vectorize (the face cosines, the contrasts, the silence bounds), and the scan's arrays.
void FastSearch::setup_flat_lights() {
  const std::size_t nL = lights_.size(), n = pairs_.size() * nL;
  const double black = ctx_.black;  // in a local: a member read in the loops below would keep them scalar
  const DalyMasking& dm = ctx_.scene.flat_masking;
  const bool ignore_dark = ctx_.options.dark_faces == DarkFaces::Ignore;
  scan_c0_.resize(n), scan_kT_.resize(n), scan_t_lb_.resize(n);
  flat_T_lb_.resize(n), flat_dark_.resize(n);
  flat_T0_.assign(n, kNaN);
  setup_A_.resize(nL);
  face_cos_.resize(faces_.size() * nL);
  for (std::size_t f = 0; f < faces_.size(); ++f) {  // n · l as Eigen's dot sums it
    const Eigen::Vector3d& fn = faces_[f].n;
    face_cosines(nL, fn[0], fn[1], fn[2], lx_.data(), ly_.data(), lz_.data(), false, &face_cos_[f * nL]);
  }
  double* A = setup_A_.data();
  const std::size_t nP = pairs_.size();
  flat_nx_.resize(faces_.size()), flat_ny_.resize(faces_.size()), flat_nz_.resize(faces_.size());
  for (std::size_t f = 0; f < faces_.size(); ++f)
    flat_nx_[f] = faces_[f].n[0], flat_ny_[f] = faces_[f].n[1], flat_nz_[f] = faces_[f].n[2];
  pair_f_.resize(nP), pair_g_.resize(nP);
  for (std::size_t i = 0; i < nP; ++i) pair_f_[i] = pairs_[i].f, pair_g_[i] = pairs_[i].g;
  lm_c0_.resize(n), lm_kT_.resize(n), lm_t_lb_.resize(n);
  for (std::size_t i = 0; i < pairs_.size(); ++i) {
    const Pair& p = pairs_[i];
    const Face &ff = faces_[static_cast<std::size_t>(p.f)], &fg = faces_[static_cast<std::size_t>(p.g)];
    const double Q = std::max(ff.Q, fg.Q), Qf = ff.Q, Qg = fg.Q;
    const double* cf = &face_cos_[static_cast<std::size_t>(p.f) * nL];
    const double* cg = &face_cos_[static_cast<std::size_t>(p.g) * nL];
    double *c0 = &scan_c0_[i * nL], *kT = &scan_kT_[i * nL], *t_lb = &scan_t_lb_[i * nL], *T_lb = &flat_T_lb_[i * nL];
    unsigned char* dark = &flat_dark_[i * nL];
    flat_pair_state(nL, cf, cg, black, sh_.bound.value.data(), sh_.bound.n, c0, A, T_lb);
    // See setup_flat: the bound at the pattern's own CSF value where it does not move, then t_lb.
    const bool own = !p.moves && p.S0 > 0.0 && dm.s == 1.0;
    const double k12 = dm.k1 * dm.k2, S0 = p.S0;
    if (!p.moves && p.S0 > 0.0 && dm.s != 1.0)
      for (std::size_t j = 0; j < nL; ++j)
        T_lb[j] = std::max(T_lb[j], std::max(1.0, dm.k1 * std::pow(dm.k2 * c0[j] * S0, dm.s)) / S0 * (1.0 - 1e-12));
    flat_silence_bounds(nL, c0, A, cf, cg, own, k12, S0, sh_.kappa, Q, Qf, Qg, T_lb, kT, t_lb);
    double* bound = light_bound_.data();
    for (std::size_t j = 0; j < nL; ++j) {
      dark[j] = !(cf[j] > 0.0) & !(cg[j] > 0.0);  // y1 == 0 and y2 == 0
      bound[j] = t_lb[j] < bound[j] ? t_lb[j] : bound[j];
    }
    if (ignore_dark)
      for (std::size_t j = 0; j < nL; ++j) t_lb[j] = dark[j] ? kInf : t_lb[j];
    if (unit_ignored(static_cast<int>(i), false))  // neither face seen by the camera
      for (std::size_t j = 0; j < nL; ++j) t_lb[j] = kInf;
    for (std::size_t j = 0; j < nL; ++j)
      lm_c0_[j * nP + i] = c0[j], lm_kT_[j * nP + i] = kT[j], lm_t_lb_[j * nP + i] = t_lb[j];
  }
}

double FastSearch::threshold_flat_after(int i, double c0, double& T0, double c, double dc, bool always) {
  const Scene& sc = ctx_.scene;
  Pair& p = pairs_[static_cast<std::size_t>(i)];
  // threshold_flat(c0, f) = dis(c0 S) / S with S = csf_flat(f): S depends on the pattern only.
  auto T_at = [&](double S) { return discrimination_flat(c0 * S, sc.flat_masking) / S; };
  if (std::isnan(T0)) T0 = c0 > 0.0 ? T_at(p.S0) : kInf;
  double T = T0;
  // The frequency after the move differs from freq0 only where the pattern moves; otherwise
  // T(c0, f(t)) is T0 itself, except where c0 = 0 leaves T0 undefined.
  if ((dc < sh_.kappa * T || always) && c > 0.0 && (p.moves || !(c0 > 0.0))) {
    if (p.S_step != step_) {
      auto position = [&](std::int32_t w) -> Eigen::Vector3d {
        return w == v_ ? moved_ : Eigen::Vector3d(mesh_.vertices().row(w).transpose());
      };
      p.S_t = csf_flat(spatial_frequency(position(p.opp_f), position(p.opp_g), ctx_.view), sc.flat_csf);
      p.S_step = step_;
    }
    T = std::min(T, T_at(p.S_t));
  }
  return T;
}

void FastSearch::scan_flat(std::vector<double>& reached) {
  const double kappa = sh_.kappa;
  const std::size_t nL = lights_.size();
  std::fill(reached.begin(), reached.end(), 0.0);
  for (std::size_t j = 0; j < nL; ++j) evaluations_ += t_ >= light_bound_[j] ? 1 : 0;
  face_cos_.resize(faces_.size() * nL);
  for (std::size_t f = 0; f < faces_.size(); ++f) {
    const Face& fc = face_at_step(static_cast<int>(f));
    double* y = &face_cos_[f * nL];
    // flat_shade: clamp(n · l, 0, 1), written out (as Eigen's dot sums it) so that the loop vectorizes.
    face_cosines(nL, fc.n[0], fc.n[1], fc.n[2], lx_.data(), ly_.data(), lz_.data(), true, y);
  }
  scan_c_.resize(nL), scan_dc_.resize(nL), scan_pass_.resize(nL);
  const double t = t_;
  for (int i = 0; i < static_cast<int>(pairs_.size()); ++i) {
    const Pair& p = pairs_[static_cast<std::size_t>(i)];
    const double* yf = &face_cos_[static_cast<std::size_t>(p.f) * nL];
    const double* yg = &face_cos_[static_cast<std::size_t>(p.g) * nL];
    const std::size_t at = static_cast<std::size_t>(i) * nL;
    const double *kT = &scan_kT_[at], *t_lb = &scan_t_lb_[at];
    double *c = scan_c_.data(), *dc = scan_dc_.data();
    // The pair's contrast change under every light at once, then the lights past their bounds.
    pair_changes(nL, yf, yg, &scan_c0_[at], ctx_.black, c, dc);
    if (!scan_candidates(nL, dc, kT, t_lb, t, reached.data(), scan_pass_.data())) continue;
    for (std::size_t j = 0; j < nL; ++j) {
      if (!scan_pass_[j]) continue;
      const double ratio =
          dc[j] / (kappa * threshold_flat_after(i, scan_c0_[at + j], flat_T0_[at + j], c[j], dc[j], false));
      if (ratio >= 1.0) reached[j] = ratio, hint_[j] = i;
    }
  }
}

double FastSearch::reach_flat(int j) {
  const std::size_t nF = faces_.size(), nP = pairs_.size(), jj = static_cast<std::size_t>(j), at = jj * nP;
  reach_y_.resize(nF), reach_c_.resize(nP), reach_dc_.resize(nP), reach_pass_.resize(nP);
  if (!flat_light_changes(nF, nP, flat_nx_.data(), flat_ny_.data(), flat_nz_.data(), lx_[jj], ly_[jj], lz_[jj],
                          pair_f_.data(), pair_g_.data(), &lm_c0_[at], &lm_kT_[at], &lm_t_lb_[at], t_, ctx_.black,
                          reach_y_.data(), reach_c_.data(), reach_dc_.data(), reach_pass_.data()))
    return 0.0;
  // select's reach test, kept in step with it (the first unit from the hint that reaches; the best ratio
  // and its unit otherwise), over the arrays.
  const int n = static_cast<int>(nP), first = hint_[jj];
  double best = 0.0;
  for (int step = 0; step < n; ++step) {
    const int i = first + step < n ? first + step : first + step - n;
    if (!reach_pass_[static_cast<std::size_t>(i)]) continue;
    const double dc = reach_dc_[static_cast<std::size_t>(i)], c = reach_c_[static_cast<std::size_t>(i)];
    const std::size_t u = static_cast<std::size_t>(i) * lights_.size() + jj;
    const double ratio = dc / (sh_.kappa * threshold_flat_after(i, scan_c0_[u], flat_T0_[u], c, dc, false));
    if (ratio > best) {
      best = ratio, hint_[jj] = i;
      if (ratio >= 1.0) return ratio;
    }
  }
  return best;
}

double FastSearch::evaluate_flat(int j, bool margin, std::int32_t* face, bool* dark) {
  if (batched_flat()) {
    if (!margin) return reach_flat(j);
    // The final evaluation (once per vertex): light j's units from the arrays, for select (unit_light_'s
    // other entries are stale under flat light sets: nothing else reads them).
    const std::size_t nL = lights_.size(), jj = static_cast<std::size_t>(j);
    unit_light_.resize(pairs_.size() * nL);
    for (std::size_t i = 0; i < pairs_.size(); ++i) {
      UnitLight& x = unit_light_[i * nL + jj];
      const std::size_t u = i * nL + jj;
      x.c0 = scan_c0_[u], x.T_lb = flat_T_lb_[u], x.T0 = flat_T0_[u], x.dark = flat_dark_[u] != 0;
      x.t_lb = scan_t_lb_[u];  // +inf where ignored as dark: select skips those either way
    }
  }
  const double kappa = sh_.kappa;
  const Light& light = lights_[static_cast<std::size_t>(j)];
  const bool point = !std::holds_alternative<DirectionalLight>(light);
  const Eigen::Vector3d& l = light_dirs_[static_cast<std::size_t>(j)];
  auto shade_after = [&](int fi) {
    const Face& fc = face_at_step(fi);
    if (!point) return std::clamp(fc.n.dot(l), 0.0, 1.0);  // flat_shade with the normalized direction
    Eigen::Matrix3d P = fc.P0;
    if (fc.corner_v >= 0) P.col(fc.corner_v) = moved_;
    return fc.n.squaredNorm() > 0 ? flat_shade(light, fc.n, P.rowwise().mean()) : 0.0;
  };
  // A pair's shading after the move is two dot products with its faces' normals, which each step updates
  // once for every light: an exact evaluation costs less than bounding it, so every unit past its
  // silence bound (t_lb) is evaluated.
  return select(j, margin, static_cast<int>(pairs_.size()), face, dark, [&](int i, UnitLight& x, double floor) {
    Outcome o;
    const Pair& p = pairs_[static_cast<std::size_t>(i)];
    const double y1 = shade_after(p.f), y2 = shade_after(p.g);
    const double c = pair_contrast(y1, y2, ctx_.black);
    o.dc = std::fabs(c - x.c0);
    if (o.dc == 0.0 || o.dc < floor * kappa * x.T_lb) return o;
    o.T = threshold_flat_after(i, x.c0, x.T0, c, o.dc, margin);
    o.evaluated = true;
    o.ratio = o.dc / (kappa * o.T);
    o.face = faces_[static_cast<std::size_t>(p.f)].id;
    return o;
  });
}

// ---- bounds --------------------------------------------------------------------------------------

// The rotation bound of a face's normals between displacements t' (the anchor) and t. Smooth: a moved
// vertex normal normalize(s + t a) turns by at most asin(|t - t'| |a| / |s + t' a|), and
// |s + t' a| >= |s| (1 - t' |a| / |s|), so by at most asin(x), x = |t - t'| Q / (1 - t' Q) with Q the largest
// |a| / |s| of the face's corners; its chord is at most 2 sin(asin(x) / 2) = x sqrt(2 / (1 + sqrt(1 - x^2))), and an
// interpolated normal N b, |N b| >= rho, turns by at most asin(chord / rho) (which also bounds the
// vertex normals). (Flat shading uses only the face normals' rate fc.Q, for t_lb: normalize(A + t B) turns by at most asin(t Q).)
Rotation FastSearch::rotation_from(const Face& fc, double anchor_t, double rho) const {
  Rotation r;
  const double room = 1.0 - anchor_t * fc.Q;
  if (!(room > 0.0)) {
    r.unbounded = true;
    return r;
  }
  const double x = std::fabs(t_ - anchor_t) * fc.Q / room;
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

void FastSearch::anchor_smooth(UnitLight& u, UnitAnchor& x, const Eigen::Matrix3d& N, double y_max, bool exact,
                               bool degenerate, const Eigen::Vector3d& l, double t) {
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

double FastSearch::silent_radius(const Face& fc, const UnitLight& x, const UnitAnchor& a, double A, double dc) const {
  // From the anchor each extreme moves by at most the chord delta of the interpolated normals' rotation,
  // so the contrast by at most 2 delta / (A - 2 delta) (smooth_critical_change): it stays below kappa T_lb
  // while that is below the room kappa T_lb - dc. rotation_from's bound, inverted for delta.
  const double room = sh_.kappa * x.T_lb - dc;
  const double q_room = 1.0 - a.anchor_t * fc.Q;
  if (!(room > 0.0) || !(a.rho_anchor > 0.0) || !(q_room > 0.0) || !std::isfinite(fc.Q)) return 0.0;
  const double delta = smooth_critical_change(A, room);
  return delta >= 2.0 ? kInf : smallest_displacement(fc.Q / q_room, a.rho_anchor, true, sin_of_chord(delta));
}

double FastSearch::contrast_change_bound_smooth(const UnitLight& u, const UnitAnchor& x, const Rotation& r,
                                                const Face& fc) const {
  const Scene& sc = ctx_.scene;
  Interval M = cosine_interval(r, x.cos_a, x.sin_a), m = cosine_interval(r, x.cos_b, x.sin_b);
  if (!x.lit) M.lo = 0.0;  // only an upper bound of the dark face's brightest cosine is known
  // Each vertex normal turns by its own bound (v's own normal not at all inside the mesh: the area
  // vector of its closed fan does not depend on it): the darkest cosine lies between the smallest lower
  // and the smallest upper vertex bound, and the brightest is at least every vertex's lower bound.
  const double room = std::fabs(t_ - x.anchor_t);
  double m_lo = 2.0, m_hi = 2.0, M_lo = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double g = 1.0 - x.anchor_t * fc.q[k];
    const double xk = fc.q[k] == 0.0 ? 0.0 : (g > 0.0 ? room * fc.q[k] / g : 2.0);
    const Rotation rk = xk < 1.0 ? Rotation{std::sqrt(1.0 - xk * xk), xk, false} : r;
    const Interval vk = cosine_interval(rk, x.vc[k], x.vs[k]);
    m_lo = std::min(m_lo, vk.lo), m_hi = std::min(m_hi, vk.hi), M_lo = std::max(M_lo, vk.lo);
  }
  m = {std::max(m.lo, m_lo), std::min(m.hi, m_hi)};
  M.lo = std::max(M.lo, M_lo);
  if (sc.shading == Shading::Cell) {
    M = {cell_quantize(M.lo, sc.cell_bands), cell_quantize(M.hi, sc.cell_bands)};
    m = {cell_quantize(m.lo, sc.cell_bands), cell_quantize(m.hi, sc.cell_bands)};
  }
  const double c_max = michelson(M.hi, m.lo, ctx_.black);
  const double c_min = M.lo > m.hi ? michelson(M.lo, m.hi, ctx_.black) : 0.0;
  return std::max(c_max - u.c0, u.c0 - c_min);
}

// ---- the search ----------------------------------------------------------------------------------

void FastSearch::set_step(double t) {
  if (t == t_ && step_ != 0) return;
  t_ = t;
  ++step_;
  moved_ = mesh_.vertices().row(v_).transpose() + t * u_;
  if (batched_flat()) {  // every step reads every face (reach_flat, scan_flat): the moving ones now
    for (std::size_t f = 0; f < faces_.size(); ++f) {
      if (faces_[f].corner_v < 0) continue;
      const Eigen::Vector3d& n = update_face(faces_[f]).n;
      flat_nx_[f] = n[0], flat_ny_[f] = n[1], flat_nz_[f] = n[2];
    }
  }
  if (!sh_.flat) {
    for (std::size_t i = 0; i < W_.size(); ++i) {
      const Eigen::Vector3d c = s_[i] + t * a_[i];
      const double n = c.norm();
      n_t_[i] = n > 0 ? Eigen::Vector3d(c / n) : Eigen::Vector3d::Zero();
    }
  }
}

double FastSearch::evaluate(int j, bool margin, std::int32_t* face, bool* dark) {
  ++evaluations_;
  return sh_.flat ? evaluate_flat(j, margin, face, dark) : evaluate_smooth(j, margin, face, dark);
}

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

void FastSearch::scan_lights(std::vector<double>& reached) {
  const double kappa = sh_.kappa;
  const std::size_t nL = lights_.size();
  std::fill(reached.begin(), reached.end(), 0.0);
  std::fill(upper_.begin(), upper_.end(), 0.0);
  deferred_.clear();
  for (std::size_t j = 0; j < nL; ++j) evaluations_ += t_ >= light_bound_[j] ? 1 : 0;
  const bool smooth = ctx_.scene.shading == Shading::Smooth;
  scan_dc_.resize(nL), scan_pass_.resize(nL);
  for (int i = 0; i < static_cast<int>(faces_.size()); ++i) {
    // The lights in play for which this face is not provably silent.
    const std::size_t at = static_cast<std::size_t>(i) * nL;
    const double* t_lb = &scan_t_lb_[at];
    bool any = false;
    for (std::size_t j = 0; j < nL && !any; ++j) any = t_ >= light_bound_[j] && t_ >= t_lb[j];
    if (!any) continue;
    const Face& fc = prepared_at_step(i);
    double* dc = scan_dc_.data();
    if (fc.prepared.hemisphere) {
      extremes_exact_cosines(fc.prepared, lx_.data(), ly_.data(), lz_.data(), nL, y_max_.data(), y_min_.data());
      if (smooth) {
        scan_changes(nL, y_max_.data(), y_min_.data(), &scan_c0_[at], ctx_.black, dc);
      } else {
        for (std::size_t j = 0; j < nL; ++j) {
          FaceExtremes e;
          e.y_max = y_max_[j], e.y_min = y_min_[j];
          dc[j] = std::fabs(contrast_of(ctx_, e) - scan_c0_[at + j]);
        }
      }
    } else {
      for (std::size_t j = 0; j < nL; ++j)
        dc[j] = std::fabs(contrast_of(ctx_, extremes_exact(fc.prepared, light_dirs_[j])) - scan_c0_[at + j]);
    }
    // (t_lb is +inf where the unit is ignored as dark)
    if (!scan_candidates(nL, dc, &scan_kT_[at], t_lb, t_, reached.data(), scan_pass_.data())) continue;
    for (std::size_t j = 0; j < nL; ++j) {
      if (!scan_pass_[j]) continue;
      UnitLight& x = ul(i, static_cast<int>(j));
      // Past the bound: the exact probability (frequency after the move, masking) for this light.
      const FaceExtremes e = extremes_exact(fc.prepared, light_dirs_[j]);
      const double ce = contrast_of(ctx_, e), dce = std::fabs(ce - x.c0);
      if (dce == 0.0 || dce < kappa * x.T_lb) continue;
      const double f_t = frequency_after(fc, e, ce);
      if (std::isnan(x.T0) && x.c0 > 0.0) {
        // The regularity fit (the costly part of T) is still to be done: T over every regularity bounds
        // it from below (Eq. 14); the unit is decided later, and only if its light has to be.
        const double T_lo = sh_.threshold_any_regularity(ctx_, x.c0, initial_frequency(i, static_cast<int>(j)), f_t);
        if (dce < kappa * T_lo) continue;
        deferred_.push_back({i, static_cast<int>(j), ce, dce, f_t});
        upper_[j] = std::max(upper_[j], dce / (kappa * T_lo));
        continue;
      }
      const double ratio = dce / (kappa * threshold_after(i, static_cast<int>(j), f_t, ce, dce, false));
      if (ratio >= 1.0) reached[j] = ratio, hint_[j] = i;
    }
  }
  // Deferred units: one light reaching tau at this grid point is enough to end the scan here (the
  // others are then settled by their bisection, see run), so the lights are decided in the order of
  // their upper bounds until one reaches; if none does, every light in play has been decided.
  for (std::size_t j = 0; j < nL; ++j)
    if (reached[j] >= 1.0) return;
  order_.clear();
  for (std::size_t j = 0; j < nL; ++j)
    if (upper_[j] >= 1.0) order_.emplace_back(-upper_[j], static_cast<int>(j));
  std::sort(order_.begin(), order_.end());
  for (const auto& [neg_upper, j] : order_) {
    for (const Deferred& d : deferred_) {
      if (d.j != j) continue;
      const double ratio = d.dc / (kappa * threshold_after(d.i, j, d.f_t, d.c, d.dc, false));
      if (ratio >= 1.0) {
        reached[static_cast<std::size_t>(j)] = ratio, hint_[static_cast<std::size_t>(j)] = d.i;
        break;
      }
    }
    upper_[static_cast<std::size_t>(j)] = 0.0;  // decided
    if (reached[static_cast<std::size_t>(j)] >= 1.0) return;
  }
}

VertexThreshold FastSearch::run(std::int32_t v, const Eigen::Vector3d& u, const ScanGrid& grid, bool reuse_vertex) {
  VertexThreshold r = run_lights(v, u, grid, reuse_vertex, nullptr);
  if (r.light < 0) return r;
  const int n_set = static_cast<int>(lights_.size());
  refinement_lights(ctx_, v, lights_[static_cast<std::size_t>(r.light)], n_set, sh_.energy, refined_);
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
  const bool reuse = reuse_vertex && v == v_ && !sh_.flat && set_lights_ && !lights;
  if (!reuse) {
    // The previous vertex's local indices and cached faces.
    for (const std::int32_t w : W_) vertex_slot_[static_cast<std::size_t>(w)] = -1;
    for (const std::int32_t g : slot_faces_) face_slot_[static_cast<std::size_t>(g)] = -1;
  }
  v_ = v;
  u_ = u;
  step_ = 0;
  t_ = 0.0;
  evaluations_ = 0;
  if (!reuse) start_vertex(v, lights);
  hint_.assign(lights_.size(), 0);
  if (sh_.flat)
    setup_flat(v, u);
  else
    setup_smooth(v, u, reuse);
  return search(grid);
}

void FastSearch::start_vertex(std::int32_t v, const std::vector<Light>* lights) {
  set_lights_ = !lights;
  if (lights)
    lights_ = *lights;
  else
    vertex_lights(ctx_, v, sh_.energy, lights_, light_dirs_);  // light_dirs_ as its scratch, then normalized:
  light_dirs_.resize(lights_.size());
  for (std::size_t j = 0; j < lights_.size(); ++j)
    if (const auto* dl = std::get_if<DirectionalLight>(&lights_[j])) light_dirs_[j] = dl->direction.normalized();
  lx_.resize(lights_.size()), ly_.resize(lights_.size()), lz_.resize(lights_.size());
  y_max_.resize(lights_.size()), y_min_.resize(lights_.size());
  for (std::size_t j = 0; j < lights_.size(); ++j)
    lx_[j] = light_dirs_[j][0], ly_[j] = light_dirs_[j][1], lz_[j] = light_dirs_[j][2];

  // Local indices of v and its one-ring (smooth shading: their normals move).
  W_.clear();
  W_.push_back(v);
  for (const std::int32_t w : mesh_.vertex_neighbors()[static_cast<std::size_t>(v)]) W_.push_back(w);
  for (std::size_t i = 0; i < W_.size(); ++i)
    vertex_slot_[static_cast<std::size_t>(W_[i])] = static_cast<std::int32_t>(i);
  s_.resize(W_.size());
  a_.resize(W_.size());
  n_t_.resize(W_.size());
  // Faces whose initial contrast under the set's lights is computed here (the two-ring first).
  slot_faces_.clear();
  ++row_stamp_;
  ring_stamp_.resize(lights_.size(), 0);
  if (slot_contrast_.size() < slot_cap_ * lights_.size()) {  // more lights than before
    slot_contrast_.resize(slot_cap_ * lights_.size());
    slot_stamp_.resize(slot_cap_ * lights_.size(), 0);
  }
  ring_slots_ = 0;
  if (!sh_.flat && !(sh_.fixed_light && sh_.analysis)) {
    for (const std::int32_t g : mesh_.two_ring_faces()[static_cast<std::size_t>(v)]) slot_for(g);
    ring_slots_ = slot_faces_.size();
  }
}

VertexThreshold FastSearch::search(const ScanGrid& grid) {
  VertexThreshold out{grid.last};
  const int nL = static_cast<int>(lights_.size());
  // The scan, from the first grid point where some light may reach tau (MODEL_NOTES §7); the lights
  // reaching tau at the first such point are the candidates, the others cannot be the minimum.
  double lowest = kInf;
  for (const double b : light_bound_) lowest = std::min(lowest, b);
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
      if (batched() || batched_flat()) {
        if (batched())
          scan_lights(reached);
        else
          scan_flat(reached);
        for (int j = 0; j < nL; ++j)
          if (reached[static_cast<std::size_t>(j)] >= 1.0) candidates.push_back(j);
      } else {
        for (int j = 0; j < nL; ++j) {
          if (t < light_bound_[static_cast<std::size_t>(j)]) continue;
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
