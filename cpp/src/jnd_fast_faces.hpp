// The fast search's face units (internal): smooth and cell shading, where a move of v changes the vertex
// normals of v and its one-ring and so the contrast of every two-ring face (MODEL_NOTES §7). Setup,
// the per-light evaluation and the thresholds in jnd_fast_faces.cpp; the all-lights scan of a light set
// in jnd_fast_face_scan.cpp; the anchored rotation bounds in jnd_fast_anchor.cpp.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "jnd_fast.hpp"
#include "jnd_fast_cache.hpp"
#include "jndmesh/contrast.hpp"

namespace jndmesh::detail {

// The normals that move with v (v's own and its one-ring's: normalize(s + t a), affine in t before
// normalizing; point 1 of jnd_fast.cpp's map).
struct MovingNormals {
  std::vector<std::int32_t> W;             // v and its one-ring
  std::vector<Eigen::Vector3d> s, a, n_t;  // area-vector sums, their derivative, normals at t
  std::vector<std::int32_t> vertex_slot;   // mesh vertex -> index in W (-1: not moving)
  void start(const Mesh& mesh, std::int32_t v);
  void rates(const Mesh& mesh, std::int32_t v, const Eigen::Vector3d& u);
  void at(double t);
};

// A two-ring face: its initial normals and positions, how fast its corners' normals turn, and its
// normals and positions at the current step.
struct Face {
  std::int32_t id;
  std::int8_t local[3];       // corners' index among the moved normals (-1: unchanged)
  std::int8_t corner_v = -1;  // the corner that is v (-1: none)
  Eigen::Matrix3d N0 = Eigen::Matrix3d::Zero(), P0 = Eigen::Matrix3d::Zero();  // initial normals and positions
  double Q = 0.0;           // the fastest relative normal change among its corners (per unit t)
  double q[3] = {0, 0, 0};  // each corner's |a_w| / |s_w| (0: unchanged, such as v itself inside the mesh)
  double rho = 0.0;         // lower bound of |N0 b| on the face
  // at the current step
  std::uint32_t step = 0;
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero(), P = Eigen::Matrix3d::Zero();
  PreparedNormals prepared;  // of N, for the exact extremes (prepared_at_step)
  std::uint32_t prepared_step = 0;
};

// A face unit's anchor (read only where UnitLight's flags say it is set): cosines (and sines) of the
// angles from the light, the brightest point's (an upper bound where the face is dark, or where the
// anchor had only a bound) and the darkest vertex's. They are known at the anchor: the last displacement
// at which the unit was evaluated exactly (first 0), with rho_anchor the lower bound of |N b| there; the
// bounds start from it.
struct FaceAnchor {
  double r0 = kNaN;  // regularity, lazily (light sets)
  double f0 = kNaN;  // initial frequency, lazily (light sets)
  double cos_a = 1.0, sin_a = 0.0, cos_b = 1.0, sin_b = 0.0;
  double vc[3] = {1, 1, 1}, vs[3] = {0, 0, 0};  // smooth: the vertex cosines with the light, and sines
  bool lit = false;  // smooth: Ymax > 0, so that the brightest point's cosine is known exactly
  double anchor_t = 0.0, rho_anchor = 0.0;
  // Smooth shading: within this distance of anchor_t the unit provably stays below kappa T_lb (from
  // its contrast at the anchor and the rotation bound, or the box at a step that far), so the reach
  // test skips it without the box.
  double silent = 0.0;
  // Point light: the anchor's face seen from the light, its centroid's distance to the light, the largest
  // distance of a corner from the centroid, and v's corner's distance to the light (0: no bound).
  double light_d = 0.0, radius = 0.0, light_dv = 0.0;
};

// A point light's directions across a face, from its anchor to a displacement d = |t - anchor_t| later:
// the sine of the largest angle between the direction to the light from any point of the face and from
// the anchor's centroid (`face`), and between the directions from v's corner before and after (`corner_v`;
// the other corners do not move). Positions move by at most d (|u| = 1), and only at v's corner.
struct LightSpread {
  double face = 0.0, corner_v = 0.0;
};
LightSpread light_spread(const FaceAnchor& a, double d, bool incident);

// The anchor at displacement t, from the face's normals N there and its brightest cosine y_max under the
// light direction l (`exact`: y_max is the brightest cosine, else an upper bound of it).
void anchor_face(UnitLight& x, FaceAnchor& a, const Eigen::Matrix3d& N, double y_max, bool exact, bool degenerate,
                 const Eigen::Vector3d& l, double t);
// Bound on the rotation of a face's (interpolated) normals between the anchor and displacement t.
Rotation rotation_from(const Face& fc, double anchor_t, double rho, double t);
// The half-width of the displacements around unit (x, a)'s anchor at which it provably stays below
// kappa T_lb, given its extremes' sum A and contrast change dc there (smooth shading; 0: none).
double silent_radius(const Face& fc, const UnitLight& x, const FaceAnchor& a, double A, double dc, double kappa);
// Point light: the anchor at displacement t of a face with normals N (prepared) and positions P, its
// directions taken from the centroid (MODEL_NOTES §2's shading at each point: the brightest and darkest
// cosines under the centroid's direction, the corners' under their own).
void anchor_point(UnitLight& x, FaceAnchor& a, const Eigen::Matrix3d& N, const Eigen::Matrix3d& P, int corner_v,
                  const PreparedNormals& prepared, bool degenerate, const Eigen::Vector3d& light, double t);
// The contrasts a unit can have at displacement t (box over the cosine intervals); under a point light
// (`spread`), that its extremes' search can find (which keeps every corner's value).
Interval contrast_range(const Context& ctx, const FaceAnchor& a, const Rotation& r, const Face& fc, double t,
                        const LightSpread* spread = nullptr);
// Whether n(b) · (light - p(b)) < 0 at every point b of a face (normals N, positions P), with a margin
// the extremes' search's rounding cannot cross: its sign is that of (N b) · (light - P b) =
// sum_ij b_i b_j G_ij, G_ij = n_i · (light - p_j), below -eps whenever every symmetrized G_ij is (b >= 0,
// sum b = 1). Then every point the search visits is dark, and the contrast it finds is 0.
bool unlit_everywhere(const Eigen::Matrix3d& N, const Eigen::Matrix3d& P, const Eigen::Vector3d& light);
// Upper bound of the contrast change of a unit at displacement t: from contrast_range.
double contrast_change_bound(const Context& ctx, const UnitLight& x, const FaceAnchor& a, const Rotation& r,
                             const Face& fc, double t, const LightSpread* spread = nullptr);

class FaceUnits final : public Units {
 public:
  FaceUnits(const FastShared& shared, const Step& step, const VertexLights& lights);
  void start() override;
  void setup(bool reuse) override;
  bool reusable() const override { return true; }
  void on_step() override { normals_.at(step_.t); }
  bool scans_lights() const override { return scan_all_; }
  void scan(std::vector<double>& reached, std::vector<double>& upper) override;
  double evaluate(int j, bool margin, std::int32_t* face, bool* dark) override;

 private:
  // evaluate under the scene's point light (jnd_fast_point.cpp).
  double evaluate_point(int j, bool margin, std::int32_t* face, bool* dark);
  // setup's unit loop for face i under a light set (smooth shading, its extremes in columns_): the same
  // values in loops that vectorize.
  void setup_lights(int i);
  // Face i's normals and positions at the current step (updated on its first use there).
  Face& face_at_step(int i) {
    Face& fc = faces_[static_cast<std::size_t>(i)];
    return fc.step == step_.index ? fc : update_face(fc);
  }
  Face& update_face(Face& fc);
  const Face& prepared_at_step(int i);  // and its prepared normals (bounded searches)
  FaceAnchor& anchor(int i, int j) {
    return anchors_[static_cast<std::size_t>(i) * lights_.size() + static_cast<std::size_t>(j)];
  }
  bool ignored(int i, bool dark) const { return ctx_.ignores(faces_[static_cast<std::size_t>(i)].id, dark); }
  // The frequency of face fc's pattern after the move (NaN where its contrast c is 0).
  double frequency_after(const Face& fc, const FaceExtremes& e, double c) const {
    return c > 0.0 ? spatial_frequency(fc.P * e.b_min, fc.P * e.b_max, ctx_.view) : kNaN;
  }
  // Point 4 of the map: T0, r0 and f0 lazily (light sets), and T after the move (Eq. 14).
  double initial_threshold(int i, int j);
  double initial_frequency(int i, int j);
  double regularity_under(int i, int j);
  // Unit i under light j from its exact extremes e at the current step (face fc): its contrast change,
  // and past the bound (floor kappa T_lb) its threshold and ratio.
  Outcome exact_outcome(int i, int j, const Face& fc, const FaceExtremes& e, const UnitLight& x, double floor,
                        bool margin);
  // T = min(T(c0, f0), T(c0, f(t))) of a face past its bound (Eq. 14): the initial one lazily, the one
  // after the move when it matters (dc below kappa T0, or `always`).
  double threshold_after(int i, int j, double f_t, double c, double dc, bool always);

  const FastShared& sh_;
  const Mesh& mesh_;
  const bool scan_all_;                 // a light set of directional lights, bounded: scan decides all lights
  const bool point_;                    // the scene's point light
  std::optional<LightSetCache> cache_;  // light sets (the fixed light's state comes from sh_.analysis)
  MovingNormals normals_;
  std::vector<Face> faces_;  // v's two-ring
  std::vector<FaceAnchor> anchors_;
  // One face's values under every light (setup and scan scratch): its extremes, A, T_lb, c0, the
  // largest vertex cosine and t_lb.
  struct Columns {
    std::vector<double> y_max, y_min, A, T_lb, c0, vc, t_lb;
  } columns_;
  // Light sets: what the scan reads of each unit, as arrays (its loops over the lights then vectorize):
  // c0, kappa T_lb, and t_lb (+inf where the unit is ignored as dark); one face's contrast change under
  // every light and which lights pass the bounds.
  struct ScanArrays {
    std::vector<double> c0, kT, t_lb, dc;
    std::vector<unsigned char> pass;
  } scan_;
  // Units whose threshold needs the regularity fit, and the lights in the order they are decided.
  struct Deferred {
    struct Unit {
      int i, j;
      double c, dc, f_t;
    };
    std::vector<Unit> units;
    std::vector<std::pair<double, int>> order;
  } deferred_;
};

}  // namespace jndmesh::detail
