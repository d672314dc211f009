#include "jndmesh/jnd.hpp"

#include "edge_pairs.hpp"
#include "jnd_common.hpp"
#include "jnd_reference.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "jndmesh/contrast.hpp"
#include "jndmesh/csf.hpp"
#include "jndmesh/errors.hpp"
#include "jndmesh/frequency.hpp"
#include "jndmesh/masking.hpp"
#include "jndmesh/memory.hpp"
#include "jndmesh/parallel.hpp"
#include "jndmesh/regularity.hpp"

namespace jndmesh {

namespace detail {

std::vector<EdgePair> flat_base(const Context& ctx, const Light& light, std::int32_t v) {
  const Mesh& mesh = ctx.mesh;
  const auto& F = mesh.faces();
  const auto V = mesh.vertices();
  auto centroid = [&](std::int32_t f) -> Eigen::Vector3d {
    return (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))).transpose() / 3.0;
  };
  std::vector<EdgeFaces> edges;
  affected_edges(mesh, v, edges);
  std::vector<EdgePair> pairs;
  for (const EdgeFaces& e : edges) {
    EdgePair p{e.f, e.g, e.opp_f, e.opp_g, 0.0, 0.0, false};
    const double y1 = flat_shade(light, mesh.face_normals().row(e.f).transpose(), centroid(e.f));
    const double y2 = flat_shade(light, mesh.face_normals().row(e.g).transpose(), centroid(e.g));
    p.c0 = michelson(std::max(y1, y2), std::min(y1, y2), ctx.black);
    p.f0 = p.c0 > 0 ? spatial_frequency(V.row(p.opp_f).transpose(), V.row(p.opp_g).transpose(), ctx.view)
                    : std::numeric_limits<double>::quiet_NaN();
    p.dark = y1 == 0.0 && y2 == 0.0;
    pairs.push_back(p);
  }
  return pairs;
}

}  // namespace detail

using detail::Context;
using detail::LocalBaseBuilder;
using detail::probability;
using detail::reference_threshold;

double displacement_probability(const Mesh& mesh, const Scene& scene, const FaceAnalysis& base, std::int32_t v,
                                const Eigen::Vector3d& u, double t, const JndOptions& options, std::int32_t* face) {
  if (v < 0 || static_cast<std::size_t>(v) >= mesh.n_vertices()) throw IndexOutOfRange("vertex index out of range");
  if (!(std::isfinite(t) && t >= 0) || !u.allFinite())
    throw InvalidInput(
        "displacement_probability: the displacement must be finite and non-negative, along a finite direction");
  const Context ctx(mesh, scene, options);
  return probability(ctx, scene.light, detail::base_from_analysis(mesh, base, v), v, u, t, face);
}

Eigen::VectorXd displacement_probabilities(const Mesh& mesh, const Scene& scene, const RowMatrixX3d& displacements,
                                           const JndOptions& options) {
  const auto nv = static_cast<Eigen::Index>(mesh.n_vertices());
  if (displacements.rows() != nv || !displacements.allFinite())
    throw InvalidInput("displacement_probabilities: displacements must be a finite (N, 3) array, one row per vertex");
  const FaceAnalysis base = analyze(mesh, scene);
  const Context ctx(mesh, scene, options);
  Eigen::VectorXd p(nv);
#pragma omp parallel for schedule(dynamic, 64) num_threads(num_threads())
  for (Eigen::Index i = 0; i < nv; ++i) {
    const Eigen::Vector3d d = displacements.row(i).transpose();
    const double t = d.norm();
    const auto v = static_cast<std::int32_t>(i);
    p[i] = t > 0 ? probability(ctx, scene.light, detail::base_from_analysis(mesh, base, v), v, d / t, t, nullptr) : 0.0;
  }
  return p;
}

namespace {
std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return std::string(buf);
}
}  // namespace

void validate(const JndSettings& options) {
  if (!(options.tau > 0.0 && options.tau < 1.0))
    throw InvalidInput("jnd: tau must be in (0, 1), got " + num(options.tau));
  // The grid is relative to the diagonal D; a cap above D would be a displacement larger than the mesh.
  if (!(options.scan_start > 0 && options.scan_start < options.scan_end && options.scan_end <= 1))
    throw InvalidInput(
        "jnd: need 0 < scan_start < scan_end <= 1 (relative to the bounding-box diagonal), got scan_start = " +
        num(options.scan_start) + ", scan_end = " + num(options.scan_end));
  // Below ~1e-15 the bracket stops shrinking before it is that narrow (its midpoint rounds to an end) and
  // the bisection would never end.
  if (!(options.bisection_tolerance >= 1e-12 && options.bisection_tolerance < 1))
    throw InvalidInput("jnd: bisection_tolerance must be in [1e-12, 1), got " + num(options.bisection_tolerance));
  // At most 10,000 lights (150 times the default): HemisphereLights(n = 600,000) passed the memory
  // estimate and ended the process with bad_alloc inside the parallel loop; a band of a million ran for
  // minutes. The minimum converges long before (docs/model.md, "Agreement with the paper").
  const int n_lights =
      std::holds_alternative<GrazingBandLights>(options.lights)  ? std::get<GrazingBandLights>(options.lights).n
      : std::holds_alternative<HemisphereLights>(options.lights) ? std::get<HemisphereLights>(options.lights).n
                                                                 : 1;
  if (n_lights > kMaxLights)
    throw InvalidInput("jnd: a light set holds at most " + std::to_string(kMaxLights) + " lights, got " +
                       std::to_string(n_lights));
  if (const auto* b = std::get_if<GrazingBandLights>(&options.lights)) {
    if (b->n < 1 || !(0 < b->lo && b->lo <= b->hi && b->hi < 1))
      throw InvalidInput("jnd: GrazingBandLights needs n >= 1, 0 < lo <= hi < 1");
    if (b->refine < 0 || b->refine % 2 != 0 || b->refine > 64)
      throw InvalidInput("jnd: GrazingBandLights needs an even refine in [0, 64], got " + std::to_string(b->refine));
  } else if (const auto* h = std::get_if<HemisphereLights>(&options.lights)) {
    if (h->n < 1) throw InvalidInput("jnd: HemisphereLights needs n >= 1");
  }
}

JndResult jnd(const Mesh& mesh, const Scene& scene, const RowMatrixX3d* directions, const JndOptions& options) {
  return std::move(jnd_many(mesh, scene, {directions}, options).front());
}

std::string direction_shape_message(std::size_t n_vertices, const std::string& got) {
  return "jnd: directions must have shape (N, 3), one row per vertex (N = " + std::to_string(n_vertices) +
         "), got shape " + got;
}

std::vector<JndResult> jnd_many(const Mesh& mesh, const Scene& scene,
                                const std::vector<const RowMatrixX3d*>& direction_sets, const JndOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (direction_sets.empty()) throw InvalidInput("jnd: no direction field given");
  validate(static_cast<const JndSettings&>(options));
  const auto nv = static_cast<Eigen::Index>(mesh.n_vertices());
  for (const RowMatrixX3d* directions : direction_sets) {
    if (!directions) continue;
    if (directions->rows() != nv)
      throw InvalidInput(direction_shape_message(mesh.n_vertices(), "(" + std::to_string(directions->rows()) + ", 3)"));
    for (Eigen::Index v = 0; v < nv; ++v)
      if (!directions->row(v).allFinite())
        throw InvalidInput("jnd: direction row " + std::to_string(v) + " has non-finite values");
  }

  const std::vector<std::int64_t>* subset = options.vertices ? &*options.vertices : nullptr;
  // A zero row has no direction: it used to give a saturated threshold, silently (a vertex without faces
  // is saturated whatever its row).
  for (const RowMatrixX3d* directions : direction_sets) {
    if (!directions) continue;
    const Eigen::Index count = subset ? static_cast<Eigen::Index>(subset->size()) : nv;
    for (Eigen::Index k = 0; k < count; ++k) {
      const std::int64_t v = subset ? (*subset)[static_cast<std::size_t>(k)] : k;
      if (v < 0 || v >= nv) continue;  // reported below
      if (directions->row(v).cwiseAbs().maxCoeff() == 0.0 && !mesh.vertex_faces()[static_cast<std::size_t>(v)].empty())
        throw InvalidInput("jnd: direction row " + std::to_string(v) +
                           " is zero (a direction is needed for every vertex)");
    }
  }
  if (subset)
    for (std::size_t k = 0; k < subset->size(); ++k)
      if ((*subset)[k] < 0 || (*subset)[k] >= nv)
        throw InvalidInput("jnd: vertices[" + std::to_string(k) + "] = " + std::to_string((*subset)[k]) +
                           " is not a vertex index (the mesh has " + std::to_string(nv) + " vertices)");
  const Eigen::Index n = subset ? static_cast<Eigen::Index>(subset->size()) : nv;

  validate(scene);
  const double D = mesh.bounding_box().diagonal();
  // A first point that rounds to 0 would make every doubling 0: the scan would never end.
  if (!(options.scan_start * D >= std::numeric_limits<double>::min()))
    throw InvalidInput("jnd: the first scan point, scan_start = " + num(options.scan_start) + " times the diagonal " +
                       num(D) + ", is not a positive normal number");
  require_memory(
      memory_cost::jnd(mesh.n_vertices(), mesh.n_faces(), static_cast<std::uint64_t>(std::max(1, num_threads()))),
      "jnd on " + std::to_string(mesh.n_vertices()) + " vertices");
  // The light set's size is the caller's: 2^31 - 1 lights were allocated without this check.
  if (!std::holds_alternative<std::monostate>(options.lights)) {
    const auto* band = std::get_if<GrazingBandLights>(&options.lights);
    const std::uint64_t lights = band ? static_cast<std::uint64_t>(band->n) + static_cast<std::uint64_t>(band->refine)
                                      : static_cast<std::uint64_t>(std::get<HemisphereLights>(options.lights).n);
    std::uint64_t ring = 0;
    for (std::size_t v = 0; v < mesh.n_vertices(); ++v)
      ring = std::max<std::uint64_t>(ring, mesh.two_ring_faces()[v].size());
    require_memory(memory_cost::light_set(lights, ring, static_cast<std::uint64_t>(std::max(1, num_threads()))),
                   "jnd's light set of " + std::to_string(lights) + " lights");
  }
  const bool fixed_light = std::holds_alternative<std::monostate>(options.lights);
  const bool fast = options.search == JndSearch::Fast;
  const FaceAnalysis base = (fixed_light && scene.shading != Shading::Flat) ? analyze(mesh, scene) : FaceAnalysis{};
  const Context ctx(mesh, scene, options);
  const detail::ScanGrid grid{options.scan_start * D, options.scan_end * D};
  const std::shared_ptr<detail::FastShared> shared =
      fast ? detail::make_fast_shared(ctx, fixed_light && scene.shading != Shading::Flat ? &base : nullptr) : nullptr;

  std::vector<JndResult> outs(direction_sets.size());
  for (JndResult& out : outs) {
    out.tau = options.tau;
    out.search = options.search;
    out.threshold.resize(n);
    out.saturated.resize(n);
    out.deciding_face.resize(n);
    out.decided_by_dark_face.resize(n);
    out.light_index.resize(n);
  }
  std::atomic<std::size_t> done{0};
  std::atomic<bool> cancelled{false};
  std::atomic<std::int64_t> next_report{0};  // steady_clock ticks
  const auto report_every = static_cast<std::int64_t>(
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::milliseconds(20)).count());
  std::vector<std::uint64_t> evaluations(direction_sets.size(), 0);  // integer sums: the same in any order

#pragma omp parallel num_threads(num_threads())
  {
    std::vector<std::uint64_t> thread_evaluations(direction_sets.size(), 0);
    std::unique_ptr<LocalBaseBuilder> local;
    std::shared_ptr<detail::FastSearch> search;
    if (fast)
      search = detail::make_fast_search(*shared);
    else if (!fixed_light)
      local = std::make_unique<LocalBaseBuilder>(ctx);
#pragma omp for schedule(dynamic, 16)
    for (Eigen::Index i = 0; i < n; ++i) {
      if (cancelled.load(std::memory_order_relaxed)) continue;
      const auto v = static_cast<std::int32_t>(subset ? (*subset)[static_cast<std::size_t>(i)] : i);  // checked above
      for (std::size_t d = 0; d < direction_sets.size(); ++d) {
        const RowMatrixX3d* directions = direction_sets[d];
        Eigen::Vector3d u = directions ? Eigen::Vector3d(directions->row(v).transpose())
                                       : Eigen::Vector3d(mesh.vertex_normals().row(v).transpose());
        // A row whose squared norm under- or overflows (1e-300 n, 1e160 n) is scaled by its largest
        // component first: its norm was 0 or inf, and the vertex came out saturated.
        const double sq = u.squaredNorm();
        if (!(sq >= std::numeric_limits<double>::min() && sq <= std::numeric_limits<double>::max())) {
          const double m = u.cwiseAbs().maxCoeff();
          if (m > 0) u /= m;
        }
        const double un = u.norm();
        detail::VertexThreshold r{grid.last};
        if (un > 0 && !mesh.vertex_faces()[static_cast<std::size_t>(v)].empty()) {
          u /= un;
          // Further directions of the same vertex keep the fast search's direction-independent state.
          r = fast ? detail::fast_threshold(*search, v, u, grid, d > 0)
                   : reference_threshold(ctx, base, local.get(), v, u, grid);
        }
        JndResult& out = outs[d];
        thread_evaluations[d] += r.evaluations;
        out.threshold[i] = r.threshold;
        out.saturated[i] = r.light < 0 ? 1 : 0;
        out.deciding_face[i] = r.face;
        out.light_index[i] = r.light;
        out.decided_by_dark_face[i] = r.dark ? 1 : 0;
      }
      const std::size_t n_done = ++done;
      // Progress at most every 20 ms (and at the end): the Python binding takes the GIL in the callback,
      // which called every 64 vertices cost the fast search a tenth of its thread scaling.
      const bool last = n_done == static_cast<std::size_t>(n);
      if (options.progress && (n_done % 64 == 0 || last)) {
        const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
        if (last || now >= next_report.load(std::memory_order_relaxed)) {
#pragma omp critical(jndmesh_progress)
          {
            if (last || now >= next_report.load(std::memory_order_relaxed)) {
              next_report.store(now + report_every, std::memory_order_relaxed);
              if (!cancelled && !options.progress(n_done, static_cast<std::size_t>(n))) cancelled = true;
            }
          }
        }
      }
    }
#pragma omp critical(jndmesh_evaluations)
    for (std::size_t d = 0; d < evaluations.size(); ++d) evaluations[d] += thread_evaluations[d];
  }
  if (cancelled) throw Cancelled("jnd: cancelled");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (std::size_t d = 0; d < outs.size(); ++d) outs[d].evaluations = evaluations[d], outs[d].seconds = seconds;
  return outs;
}

}  // namespace jndmesh
