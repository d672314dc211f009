#include "jndmesh/jnd.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include "jndmesh/contrast.hpp"
#include "jndmesh/csf.hpp"
#include "jndmesh/errors.hpp"
#include "jndmesh/frequency.hpp"
#include "jndmesh/masking.hpp"
#include "jndmesh/parallel.hpp"

namespace jndmesh {

namespace {

// What every probability evaluation needs of the scene, computed once.
struct Context {
  const Mesh& mesh;
  const Scene& scene;
  const FaceAnalysis& base;
  const JndOptions& options;
  ViewGeometry view;
  BartenAtLuminance sensitivity;
  double black;  // L_black / l
  Context(const Mesh& m, const Scene& s, const FaceAnalysis& b, const JndOptions& o)
      : mesh(m), scene(s), base(b), options(o), view(view_geometry(s, m)), sensitivity(b.global_luminance, s.csf),
        black(s.display.black_luminance / b.global_luminance) {}
};

// p of face g for a contrast change dc, with threshold T(c0, f, l, r0) at frequency f (Eq. 14-15).
double face_probability(const Context& ctx, std::int32_t g, double dc, double f) {
  const double S = ctx.sensitivity(f);
  const double T = discrimination(ctx.base.contrast[g] * S, ctx.base.regularity[g], ctx.scene.masking) / S;
  return detection_probability(dc, T, ctx.scene.psychometric);
}

double probability(const Context& ctx, std::int32_t v, const Eigen::Vector3d& u, double t, std::int32_t* face) {
  const Mesh& mesh = ctx.mesh;
  const auto V = mesh.vertices();
  const auto VN = mesh.vertex_normals();
  const auto& F = mesh.faces();
  const Eigen::Vector3d moved = V.row(v).transpose() + t * u;
  auto position = [&](std::int32_t w) -> Eigen::Vector3d { return w == v ? moved : Eigen::Vector3d(V.row(w).transpose()); };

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
  const Scene& scene = ctx.scene;
  for (const std::int32_t g : mesh.two_ring_faces()[static_cast<std::size_t>(v)]) {
    // Faces dark before the move (Ymax = 0) may be ignored (MODEL_NOTES §7).
    if (ctx.options.dark_faces == DarkFaces::Ignore && ctx.base.luminance_max[g] == scene.display.black_luminance) continue;
    Eigen::Matrix3d N, P;
    for (int k = 0; k < 3; ++k) {
      N.col(k) = normal(F(g, k));
      P.col(k) = position(F(g, k));
    }
    FaceExtremes e;
    if (const auto* dl = std::get_if<DirectionalLight>(&scene.light)) {
      const Eigen::Vector3d l = dl->direction.normalized();
      e = scene.method == ContrastMethod::Exact ? extremes_exact(N, l) : extremes_gnomonic(N, l);
    } else {
      e = extremes_point(N, P, std::get<PointLight>(scene.light).position);
    }
    double y_max = e.y_max, y_min = e.y_min;
    if (scene.shading == Shading::Cell) {
      y_max = cell_quantize(y_max, scene.cell_bands);
      y_min = cell_quantize(y_min, scene.cell_bands);
    }
    const double c = michelson(y_max, y_min, ctx.black);
    const double dc = std::fabs(c - ctx.base.contrast[g]);
    if (dc == 0.0) continue;
    double p = 0.0;
    const double f0 = ctx.base.frequency[g];
    if (std::isfinite(f0)) p = face_probability(ctx, g, dc, f0);
    if (c > 0.0) p = std::max(p, face_probability(ctx, g, dc, spatial_frequency(P * e.b_min, P * e.b_max, ctx.view)));
    if (p > p_max) p_max = p, arg = g;
  }
  if (face) *face = arg;
  return p_max;
}

}  // namespace

double displacement_probability(const Mesh& mesh, const Scene& scene, const FaceAnalysis& base, std::int32_t v,
                                const Eigen::Vector3d& u, double t, const JndOptions& options, std::int32_t* face) {
  if (v < 0 || static_cast<std::size_t>(v) >= mesh.n_vertices()) throw IndexOutOfRange("vertex index out of range");
  const Context ctx(mesh, scene, base, options);
  return probability(ctx, v, u, t, face);
}

Eigen::VectorXd displacement_probabilities(const Mesh& mesh, const Scene& scene, const RowMatrixX3d& displacements,
                                           const JndOptions& options) {
  const auto nv = static_cast<Eigen::Index>(mesh.n_vertices());
  if (displacements.rows() != nv || !displacements.allFinite())
    throw InvalidInput("displacement_probabilities: displacements must be a finite (N, 3) array, one row per vertex");
  const FaceAnalysis base = analyze(mesh, scene);
  const Context ctx(mesh, scene, base, options);
  Eigen::VectorXd p(nv);
#pragma omp parallel for schedule(dynamic, 64) num_threads(num_threads())
  for (Eigen::Index i = 0; i < nv; ++i) {
    const Eigen::Vector3d d = displacements.row(i).transpose();
    const double t = d.norm();
    p[i] = t > 0 ? probability(ctx, static_cast<std::int32_t>(i), d / t, t, nullptr) : 0.0;
  }
  return p;
}

JndResult jnd(const Mesh& mesh, const Scene& scene, const RowMatrixX3d* directions, const JndOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (!(options.tau > 0.0 && options.tau < 1.0)) throw InvalidInput("jnd: tau must be in (0, 1)");
  if (!(options.scan_start > 0 && options.scan_start < options.scan_end))
    throw InvalidInput("jnd: need 0 < scan_start < scan_end");
  if (!(options.bisection_tolerance > 0 && options.bisection_tolerance < 1))
    throw InvalidInput("jnd: bisection_tolerance must be in (0, 1)");
  if (scene.shading == Shading::Flat) throw InvalidInput("jnd: flat shading is not implemented yet");
  const auto nv = static_cast<Eigen::Index>(mesh.n_vertices());
  if (directions && (directions->rows() != nv || !directions->allFinite()))
    throw InvalidInput("jnd: directions must be a finite (N, 3) array with one row per vertex");

  const FaceAnalysis base = analyze(mesh, scene);
  const Context ctx(mesh, scene, base, options);
  const double D = mesh.bounding_box().diagonal();
  const double t_first = options.scan_start * D, t_last = options.scan_end * D;

  JndResult out;
  out.tau = options.tau;
  out.threshold.resize(nv);
  out.saturated.resize(nv);
  out.deciding_face.resize(nv);
  out.decided_by_dark_face.resize(nv);
  std::atomic<std::size_t> done{0};
  std::atomic<bool> cancelled{false};

#pragma omp parallel for schedule(dynamic, 64) num_threads(num_threads())
  for (Eigen::Index i = 0; i < nv; ++i) {
    if (cancelled.load(std::memory_order_relaxed)) continue;
    const auto v = static_cast<std::int32_t>(i);
    Eigen::Vector3d u = directions ? Eigen::Vector3d(directions->row(i).transpose()) : Eigen::Vector3d(mesh.vertex_normals().row(i).transpose());
    const double un = u.norm();
    double threshold = t_last;
    bool saturated = true;
    std::int32_t face = -1;
    if (un > 0 && !mesh.vertex_faces()[static_cast<std::size_t>(i)].empty()) {
      u /= un;
      auto reaches = [&](double t, std::int32_t* g) { return probability(ctx, v, u, t, g) >= options.tau; };
      // Scan t_k = t_first 2^k while below t_last, then t_last itself (MODEL_NOTES §7).
      double lo = 0.0, hi = -1.0;
      for (double t = t_first;; t *= 2.0) {
        const double tk = std::min(t, t_last);
        if (reaches(tk, &face)) {
          hi = tk;
          break;
        }
        if (tk >= t_last) break;
        lo = tk;
      }
      if (hi > 0) {
        saturated = false;
        if (lo > 0) {  // bisect the bracket (lo, hi]; t_first itself needs no bisection
          while (hi - lo > options.bisection_tolerance * hi) {
            const double mid = 0.5 * (lo + hi);
            std::int32_t g = -1;
            if (reaches(mid, &g)) hi = mid, face = g;
            else lo = mid;
          }
        }
        threshold = hi;
      } else {
        face = -1;
      }
    }
    out.threshold[i] = threshold;
    out.saturated[i] = saturated ? 1 : 0;
    out.deciding_face[i] = face;
    out.decided_by_dark_face[i] =
        (face >= 0 && base.luminance_max[face] == scene.display.black_luminance) ? 1 : 0;
    const std::size_t n_done = ++done;
    if (options.progress && (n_done % 256 == 0 || n_done == static_cast<std::size_t>(nv))) {
#pragma omp critical(jndmesh_progress)
      {
        if (!cancelled && !options.progress(n_done, static_cast<std::size_t>(nv))) cancelled = true;
      }
    }
  }
  if (cancelled) throw Cancelled("jnd: cancelled");
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace jndmesh
