#include "jnd_reference.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "jndmesh/contrast.hpp"
#include "jndmesh/csf.hpp"
#include "jndmesh/frequency.hpp"
#include "jndmesh/masking.hpp"

namespace jndmesh::detail {

namespace {

// p of a face for a contrast change dc, with threshold T(c0, f, l, r0) at frequency f (Eq. 14-15).
double face_probability(const Context& ctx, const FaceBase& b, double dc, double f) {
  return detection_probability(dc, detail::face_threshold(ctx, b.c0, b.r0, f), ctx.scene.psychometric);
}

// ---- flat shading: the predecessor's per-edge model (MODEL_NOTES §8) -------------------------------

// `face` receives the first face of the edge with the largest p, `pair` (optional) that edge's index.
double probability_flat(const Context& ctx, const Light& light, const std::vector<EdgePair>& pairs, std::int32_t v,
                        const Eigen::Vector3d& u, double t, std::int32_t* face, std::size_t* pair = nullptr) {
  const Mesh& mesh = ctx.mesh;
  const auto& F = mesh.faces();
  const auto V = mesh.vertices();
  const Eigen::Vector3d moved = V.row(v).transpose() + t * u;
  auto position = [&](std::int32_t w) -> Eigen::Vector3d {
    return w == v ? moved : Eigen::Vector3d(V.row(w).transpose());
  };
  auto shade_after = [&](std::int32_t f) {
    const Eigen::Vector3d p0 = position(F(f, 0)), p1 = position(F(f, 1)), p2 = position(F(f, 2));
    const Eigen::Vector3d c = (p1 - p0).cross(p2 - p0);
    const double n = c.norm();
    return n > 0 ? flat_shade(light, c / n, (p0 + p1 + p2) / 3.0) : 0.0;
  };
  double p_max = 0.0;
  std::int32_t arg = -1;
  std::size_t arg_pair = 0;
  for (const EdgePair& e : pairs) {
    if (ctx.ignores_pair(e.f, e.g, e.dark)) continue;
    const double y1 = shade_after(e.f), y2 = shade_after(e.g);
    const double c = michelson(std::max(y1, y2), std::min(y1, y2), ctx.black);
    const double dc = std::fabs(c - e.c0);
    if (dc == 0.0) continue;
    double p = 0.0;
    auto at = [&](double freq) {
      return detection_probability(dc, threshold_flat(e.c0, freq, ctx.scene.flat_csf, ctx.scene.flat_masking),
                                   ctx.scene.psychometric);
    };
    if (std::isfinite(e.f0)) p = at(e.f0);
    if (c > 0.0) p = std::max(p, at(spatial_frequency(position(e.opp_f), position(e.opp_g), ctx.view)));
    if (p > p_max) p_max = p, arg = e.f, arg_pair = static_cast<std::size_t>(&e - pairs.data());
  }
  if (face) *face = arg;
  if (pair) *pair = arg_pair;
  return p_max;
}

}  // namespace

double probability(const Context& ctx, const Light& light, const std::vector<FaceBase>& base, std::int32_t v,
                   const Eigen::Vector3d& u, double t, std::int32_t* face) {
  const Mesh& mesh = ctx.mesh;
  const auto V = mesh.vertices();
  const auto VN = mesh.vertex_normals();
  const auto& F = mesh.faces();
  const Eigen::Vector3d moved = V.row(v).transpose() + t * u;
  auto position = [&](std::int32_t w) -> Eigen::Vector3d {
    return w == v ? moved : Eigen::Vector3d(V.row(w).transpose());
  };

  // Vertex normals of v and of its one-ring after the move (MODEL_NOTES §1: area-weighted).
  thread_local std::vector<std::pair<std::int32_t, Eigen::Vector3d>> normals;
  normals.clear();
  auto renormal = [&](std::int32_t w) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const std::int32_t g : mesh.vertex_faces()[static_cast<std::size_t>(w)])
      sum += (position(F(g, 1)) - position(F(g, 0))).cross(position(F(g, 2)) - position(F(g, 0)));
    const double n = sum.norm();
    normals.emplace_back(w, n > 0 ? Eigen::Vector3d(sum / n) : Eigen::Vector3d::Zero());
  };
  renormal(v);
  for (const std::int32_t w : mesh.vertex_neighbors()[static_cast<std::size_t>(v)]) renormal(w);
  auto normal = [&](std::int32_t w) -> Eigen::Vector3d {
    for (const auto& [x, n] : normals)
      if (x == w) return n;
    return VN.row(w).transpose();
  };

  double p_max = 0.0;
  std::int32_t arg = -1;
  for (const FaceBase& b : base) {
    // Faces dark before the move (Ymax = 0) may be ignored (MODEL_NOTES §7), and those the camera does not see.
    if (ctx.ignores(b.face, b.dark)) continue;
    const std::int32_t g = b.face;
    Eigen::Matrix3d N, P;
    for (int k = 0; k < 3; ++k) {
      N.col(k) = normal(F(g, k));
      P.col(k) = position(F(g, k));
    }
    const FaceExtremes e = extremes(light, ctx.scene.method, N, P);
    const double c = contrast_of(ctx, e);
    const double dc = std::fabs(c - b.c0);
    if (dc == 0.0) continue;
    double p = 0.0;
    if (std::isfinite(b.f0)) p = face_probability(ctx, b, dc, b.f0);
    if (c > 0.0) p = std::max(p, face_probability(ctx, b, dc, spatial_frequency(P * e.b_min, P * e.b_max, ctx.view)));
    if (p > p_max) p_max = p, arg = g;
  }
  if (face) *face = arg;
  return p_max;
}

// The reference search of MODEL_NOTES §7 for one vertex and unit direction u: every light, every scan
// point and bisection step recomputes the affected normals and contrasts from scratch.
VertexThreshold reference_threshold(const Context& ctx, const FaceAnalysis& base, LocalBaseBuilder* local,
                                    std::int32_t v, const Eigen::Vector3d& u, const ScanGrid& grid) {
  const Mesh& mesh = ctx.mesh;
  const Scene& scene = ctx.scene;
  const JndOptions& options = ctx.options;
  const bool fixed_light = std::holds_alternative<std::monostate>(options.lights);
  const bool flat = scene.shading == Shading::Flat;
  VertexThreshold best{grid.last};
  std::vector<Light> lights;
  std::vector<Eigen::Vector3d> scratch;
  const Eigen::Vector3d axis = detail::vertex_lights(ctx, v, lights, scratch);
  // Each light in turn (index j of `lights`); the first smallest threshold wins.
  auto consider = [&](std::size_t j) {
    // Flat shading (MODEL_NOTES §8): per-edge pairs, evaluated locally under every light.
    const std::vector<EdgePair> pairs = flat ? detail::flat_base(ctx, lights[j], v) : std::vector<EdgePair>{};
    const std::vector<FaceBase> fb = flat          ? std::vector<FaceBase>{}
                                     : fixed_light ? detail::base_from_analysis(mesh, base, v)
                                                   : (*local)(v, lights[j]);
    std::int32_t face = -1;
    std::size_t pair = 0, pair_g = 0;
    auto reaches = [&](double t, std::int32_t* g) {
      ++best.evaluations;
      const double p = flat ? probability_flat(ctx, lights[j], pairs, v, u, t, g, &pair_g)
                            : probability(ctx, lights[j], fb, v, u, t, g);
      return p >= options.tau;
    };
    // Scan t_k = t_first 2^k while below t_last, then t_last itself; the first point reaching tau and
    // its predecessor bracket the crossing.
    double lo = 0.0, hi = -1.0;
    for (int k = 0;; ++k) {
      const double tk = grid(k);
      if (reaches(tk, &face)) {
        hi = tk;
        pair = pair_g;
        break;
      }
      if (tk >= grid.last) break;
      lo = tk;
    }
    if (hi < 0) return;
    if (lo > 0) {  // bisect the bracket (lo, hi]
      while (hi - lo > options.bisection_tolerance * hi) {
        const double mid = 0.5 * (lo + hi);
        std::int32_t g = -1;
        if (reaches(mid, &g))
          hi = mid, face = g, pair = pair_g;
        else
          lo = mid;
      }
    }
    if (best.light < 0 || hi < best.threshold) {
      best.threshold = hi;
      best.face = face;
      best.light = static_cast<std::int32_t>(j);
      best.dark = false;
      for (const FaceBase& b : fb)
        if (b.face == face) best.dark = b.dark;
      if (flat && face >= 0) best.dark = pairs[pair].dark;  // the deciding edge's two faces were unlit
    }
  };
  const std::size_t n_set = lights.size();
  for (std::size_t j = 0; j < n_set; ++j) consider(j);
  // A grazing band's refinement lights around its best light, then.
  if (best.light >= 0) {
    std::vector<Light> refined;
    detail::refinement_lights(ctx, axis, lights[static_cast<std::size_t>(best.light)], static_cast<int>(n_set),
                              refined);
    lights.insert(lights.end(), refined.begin(), refined.end());
    for (std::size_t j = n_set; j < lights.size(); ++j) consider(j);
  }
  return best;
}

}  // namespace jndmesh::detail
