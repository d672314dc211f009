// What the reference and the fast JND searches share (internal): the scene context, the affected
// faces' initial state, the flat model's edge pairs, the light set around a vertex, and the scan grid
// of MODEL_NOTES §7.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "jndmesh/analyze.hpp"
#include "jndmesh/contrast.hpp"
#include "jndmesh/csf.hpp"
#include "jndmesh/frequency.hpp"
#include "jndmesh/jnd.hpp"
#include "jndmesh/masking.hpp"
#include "jndmesh/mesh.hpp"
#include "jndmesh/scene.hpp"
#include "jndmesh/seen_faces.hpp"

namespace jndmesh::detail {

// What every probability evaluation needs of the scene, computed once.
struct Context {
  const Mesh& mesh;
  const Scene& scene;
  const JndOptions& options;
  ViewGeometry view;
  double energy;  // effective_energy: E, which the light set's lights carry
  double global_luminance;
  BartenAtLuminance sensitivity;
  double black;                    // relative_black: the displayed black / l
  LightSetSampler light_set;       // options.lights
  std::vector<std::uint8_t> seen;  // per face, where options.unseen_faces ignores the others (else empty)
  Context(const Mesh& m, const Scene& s, const JndOptions& o) : Context(m, s, o, scene_luminance(s, m)) {}
  Context(const Mesh& m, const Scene& s, const JndOptions& o, const Luminance& L)
      : mesh(m),
        scene(s),
        options(o),
        view(view_geometry(s, m)),
        energy(L.energy),
        global_luminance(L.global),
        sensitivity(global_luminance, s.csf),
        black(L.relative_black),
        light_set(o.lights),
        seen(o.unseen_faces == UnseenFaces::Ignore ? camera_facing_faces(m, view) : std::vector<std::uint8_t>{}) {}
  // Whether a face contributes p = 0: dark before the move and ignored as such, or not seen by the camera.
  bool ignores(std::int32_t face, bool dark) const {
    return (options.dark_faces == DarkFaces::Ignore && dark) ||
           (!seen.empty() && !seen[static_cast<std::size_t>(face)]);
  }
  // Flat shading's edge pair: its pattern spans both faces, hidden only when neither is seen.
  bool ignores_pair(std::int32_t f, std::int32_t g, bool dark) const {
    return (options.dark_faces == DarkFaces::Ignore && dark) ||
           (!seen.empty() && !seen[static_cast<std::size_t>(f)] && !seen[static_cast<std::size_t>(g)]);
  }
};

// The state of an affected face before the move, under the light being searched.
struct FaceBase {
  std::int32_t face;
  double c0, f0, r0;  // f0 NaN where c0 = 0
  bool dark;          // Ymax = 0
};

// Contrast of a face under the scene's shading from its extremes.
inline double contrast_of(const Context& ctx, FaceExtremes e) {
  apply_shading(e, ctx.scene.shading, ctx.scene.cell_bands);
  return michelson(e.y_max, e.y_min, ctx.black);
}

// T(c0, f, l, r0) = dis(c0 csf(f, l), r0) / csf(f, l) (Eq. 14).
inline double face_threshold(const Context& ctx, double c0, double r0, double f) {
  const double S = ctx.sensitivity(f);
  return discrimination(c0 * S, r0, ctx.scene.masking) / S;
}

// The affected faces' initial state from the mesh's analysis under the scene's own light.
inline std::vector<FaceBase> base_from_analysis(const Mesh& mesh, const FaceAnalysis& a, std::int32_t v) {
  std::vector<FaceBase> base;
  for (const std::int32_t g : mesh.two_ring_faces()[static_cast<std::size_t>(v)])
    base.push_back({g, a.contrast[g], a.frequency[g], a.regularity[g], a.luminance_max[g] == a.black_luminance});
  return base;
}

// The lights a vertex's threshold is minimized over: the scene's light, or the light set around its
// normal (a grazing band: around its band_axis), carrying the scene light's effective energy; `dirs` is
// scratch space. Returns the axis the set was built around (the vertex normal for the scene's light),
// which the grazing band's refinement lights turn about.
inline Eigen::Vector3d vertex_lights(const Context& ctx, std::int32_t v, std::vector<Light>& lights,
                                     std::vector<Eigen::Vector3d>& dirs) {
  lights.clear();
  const Eigen::Vector3d n = ctx.mesh.vertex_normals().row(v).transpose();
  if (std::holds_alternative<std::monostate>(ctx.options.lights)) {
    lights.push_back(ctx.scene.light);
    return n;
  }
  const BandAxis around = std::holds_alternative<GrazingBandLights>(ctx.options.lights)
                              ? jndmesh::band_axis(ctx.mesh, v)
                              : BandAxis{n, 0.0};
  ctx.light_set.directions(around.axis, around.reference_angle, dirs);
  for (const Eigen::Vector3d& l : dirs) lights.push_back(DirectionalLight{l, ctx.energy});
  return around.axis;
}

// A grazing band's refinement lights (GrazingBandLights::refine) around light `best` of a vertex's set of
// `n_set` lights (rotations about `axis`, the one vertex_lights built the set around), into `out`; none
// for other light sets. Both searches consider them after the set.
inline void refinement_lights(const Context& ctx, const Eigen::Vector3d& axis, const Light& best, int n_set,
                              std::vector<Light>& out) {
  out.clear();
  const auto* band = std::get_if<GrazingBandLights>(&ctx.options.lights);
  if (!band || band->refine <= 0) return;
  for (const Eigen::Vector3d& d :
       refinement_directions(axis, std::get<DirectionalLight>(best).direction, n_set, band->refine))
    out.push_back(DirectionalLight{d, ctx.energy});
}

// An edge between two faces, and the two vertices opposite it (its pattern), with its initial state
// (flat shading, MODEL_NOTES §8).
struct EdgePair {
  std::int32_t f, g;          // the two faces
  std::int32_t opp_f, opp_g;  // the vertices opposite the edge in f and in g
  double c0, f0;              // initial contrast and frequency (NaN where c0 = 0)
  bool dark;                  // both faces unlit before the move
};

// The pairs affected when v moves (edge_pairs.hpp's affected_edges), with their state under `light`.
std::vector<EdgePair> flat_base(const Context& ctx, const Light& light, std::int32_t v);

// The scan of MODEL_NOTES §7: t_k = t_first 2^k while below t_last, then t_last itself.
struct ScanGrid {
  double first, last;
  double operator()(int k) const { return std::min(std::ldexp(first, k), last); }
};

// One vertex's threshold, as either search finds it.
struct VertexThreshold {
  double threshold;
  std::int32_t face = -1;         // the face (flat: one face of the edge) whose probability crossed tau
  std::int32_t light = -1;        // -1: saturated
  bool dark = false;              // that face (flat: both faces of the edge) was unlit before the move
  std::uint32_t evaluations = 0;  // probability evaluations spent (one per light and search step)
};

// The fast search (jnd_fast.cpp): per-JND-call state shared by all threads, then one per thread.
class FastSearch;
struct FastShared;
std::shared_ptr<FastShared> make_fast_shared(const Context& ctx, const FaceAnalysis* base);
std::shared_ptr<FastSearch> make_fast_search(const FastShared& shared);
// `reuse_vertex`: v may be the previous call's vertex (another direction): its direction-independent
// state is kept (same result).
VertexThreshold fast_threshold(FastSearch& search, std::int32_t v, const Eigen::Vector3d& u, const ScanGrid& grid,
                               bool reuse_vertex = false);
/// Whether the fast search bounds this scene's lights (directional lights, exact extremes);
/// otherwise it runs unbounded (every light evaluated at every scan step), still with the shared
/// normal updates and the early exits.
bool fast_search_bounded(const Scene& scene);

}  // namespace jndmesh::detail
