#include "jndmesh/analyze.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "edge_pairs.hpp"
#include "jndmesh/contrast.hpp"
#include "jndmesh/csf.hpp"
#include "jndmesh/errors.hpp"
#include "jndmesh/frequency.hpp"
#include "jndmesh/masking.hpp"
#include "jndmesh/memory.hpp"
#include "jndmesh/parallel.hpp"
#include "jndmesh/regularity.hpp"

namespace jndmesh {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The scene's luminance levels, also recorded in the result (FaceAnalysis or EdgeAnalysis).
template <class Result>
Luminance lighting(const Scene& scene, const Mesh& mesh, Result& out) {
  const Luminance L = scene_luminance(scene, mesh);
  out.black_luminance = L.black;
  out.effective_energy = L.energy;
  out.energy_capped = L.capped;
  out.global_luminance = L.global;
  return L;
}

Eigen::Matrix3d corner_matrix(const Eigen::Map<const RowMatrixX3d>& A, const RowMatrixX3i& F, Eigen::Index f) {
  Eigen::Matrix3d M;
  for (int k = 0; k < 3; ++k) M.col(k) = A.row(F(f, k)).transpose();
  return M;
}
}  // namespace

FaceExtremes face_extremes(const Mesh& mesh, const Scene& scene, Eigen::Index f) {
  const auto& F = mesh.faces();
  return extremes(scene.light, scene.method, corner_matrix(mesh.vertex_normals(), F, f),
                  corner_matrix(mesh.vertices(), F, f));
}

FacePattern face_pattern(const Scene& scene, const ViewGeometry& view, const BartenAtLuminance& sensitivity,
                         double black, const Eigen::Matrix3d& N, const Eigen::Matrix3d& P) {
  FacePattern out;
  out.extremes = extremes(scene.light, scene.method, N, P);
  apply_shading(out.extremes, scene.shading, scene.cell_bands);
  out.x_max = P * out.extremes.b_max;
  out.x_min = P * out.extremes.b_min;
  out.contrast = michelson(out.extremes.y_max, out.extremes.y_min, black);
  if (out.contrast > 0.0) {
    out.frequency = spatial_frequency(out.x_min, out.x_max, view);
    out.sensitivity = sensitivity(out.frequency);
  } else {
    out.frequency = out.sensitivity = kNaN;
  }
  return out;
}

FaceAnalysis analyze(const Mesh& mesh, const Scene& scene) {
  const auto start = std::chrono::steady_clock::now();
  validate(scene);
  if (scene.shading == Shading::Flat) throw InvalidInput("analyze: flat shading is analyzed per edge (analyze_flat)");
  const ViewGeometry view = view_geometry(scene, mesh);
  FaceAnalysis out;
  const Luminance L = lighting(scene, mesh, out);
  const double l = L.global, b_black = L.relative_black;

  const auto nf = static_cast<Eigen::Index>(mesh.n_faces());
  require_memory(memory_cost::analysis(mesh.n_faces()), "analyze on " + std::to_string(mesh.n_faces()) + " faces");
  out.contrast.resize(nf);
  out.brightest.resize(nf, 3);
  out.darkest.resize(nf, 3);
  out.luminance_max.resize(nf);
  out.luminance_min.resize(nf);
  out.frequency.resize(nf);
  out.normalized_contrast.resize(nf);
  out.threshold.resize(nf);
  out.degenerate.resize(nf);
  const auto& F = mesh.faces();
  const auto V = mesh.vertices();
  const BartenAtLuminance sensitivity(l, scene.csf);
  Eigen::VectorXd S(nf);  // csf(f, l) of each face, reused by the threshold

#pragma omp parallel for schedule(static) num_threads(num_threads())
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Matrix3d P = corner_matrix(V, F, f);
    const FacePattern pt =
        face_pattern(scene, view, sensitivity, b_black, corner_matrix(mesh.vertex_normals(), F, f), P);
    const double c = pt.contrast;
    out.contrast[f] = c;
    out.brightest.row(f) = pt.x_max.transpose();
    out.darkest.row(f) = pt.x_min.transpose();
    out.luminance_max[f] = L.black + l * pt.extremes.y_max;
    out.luminance_min[f] = L.black + l * pt.extremes.y_min;
    // Counted as degenerate: extremes found by the sampling fallback, and zero-area faces (MODEL_NOTES §2).
    out.degenerate[f] = (pt.extremes.degenerate || mesh.face_areas()[f] == 0.0) ? 1 : 0;
    out.frequency[f] = pt.frequency;
    S[f] = pt.sensitivity;
    out.normalized_contrast[f] = pt.normalized_contrast();
  }
  out.regularity = regularity(mesh, out.contrast, scene);
#pragma omp parallel for schedule(static) num_threads(num_threads())
  for (Eigen::Index f = 0; f < nf; ++f) {
    const double c = out.contrast[f];
    // T = dis(c · csf, r) / csf (Eq. 14), with the face's csf from the first pass.
    out.threshold[f] =
        c > 0.0 ? discrimination(out.normalized_contrast[f], out.regularity[f], scene.masking) / S[f] : kNaN;
  }
  for (Eigen::Index f = 0; f < nf; ++f) out.n_degenerate += out.degenerate[f];
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

EdgeAnalysis analyze_flat(const Mesh& mesh, const Scene& scene) {
  const auto start = std::chrono::steady_clock::now();
  validate(scene);
  const ViewGeometry view = view_geometry(scene, mesh);
  EdgeAnalysis out;
  const Luminance L = lighting(scene, mesh, out);
  const double b_black = L.relative_black;
  const auto& F = mesh.faces();
  const auto& A = mesh.face_adjacency();
  const auto V = mesh.vertices();
  const auto FN = mesh.face_normals();
  require_memory(memory_cost::analysis(mesh.n_faces()), "analyze_flat on " + std::to_string(mesh.n_faces()) + " faces");

  // Interior edges, each once (from its lower-numbered face), in face order.
  std::vector<std::array<std::int32_t, 3>> list;  // face, corner, other face
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (A(f, k) > f) list.push_back({static_cast<std::int32_t>(f), k, A(f, k)});
  const auto ne = static_cast<Eigen::Index>(list.size());
  out.edges.resize(ne, 2);
  out.faces.resize(ne, 2);
  out.contrast.resize(ne);
  out.frequency.resize(ne);
  out.normalized_contrast.resize(ne);
  out.threshold.resize(ne);

  auto shade = [&](std::int32_t f) {
    const Eigen::Vector3d centroid = (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))).transpose() / 3.0;
    return flat_shade(scene.light, FN.row(f).transpose(), centroid);
  };
#pragma omp parallel for schedule(static) num_threads(num_threads())
  for (Eigen::Index e = 0; e < ne; ++e) {
    const auto [f, k, g] = list[static_cast<std::size_t>(e)];
    const detail::EdgeFaces edge = detail::edge_faces(F, f, k, g);
    const std::int32_t opp_f = edge.opp_f, opp_g = edge.opp_g;
    out.edges.row(e) << F(f, k), F(f, (k + 1) % 3);
    out.faces.row(e) << f, g;
    const double y1 = shade(f), y2 = shade(g);
    out.contrast[e] = michelson(std::max(y1, y2), std::min(y1, y2), b_black);
    if (out.contrast[e] > 0.0) {
      const double freq = spatial_frequency(V.row(opp_f).transpose(), V.row(opp_g).transpose(), view);
      out.frequency[e] = freq;
      out.normalized_contrast[e] = out.contrast[e] * csf_flat(freq, scene.flat_csf);
      out.threshold[e] = threshold_flat(out.contrast[e], freq, scene.flat_csf, scene.flat_masking);
    } else {
      out.frequency[e] = kNaN;
      out.normalized_contrast[e] = 0.0;
      out.threshold[e] = kNaN;
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace jndmesh
