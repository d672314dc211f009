#include "jndmesh/roughness.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "jndmesh/errors.hpp"
#include "jndmesh/parallel.hpp"

namespace jndmesh {

namespace {

constexpr double kPi = 3.14159265358979323846;

// The corner angle at p between the edges to a and b, and its cotangent. atan2 of |cross| and dot is
// accurate for needle and flat angles alike; a corner with a zero-length edge has angle 0 and an
// infinite cotangent (clamped by the caller), never NaN.
struct Corner {
  double angle, cot;
};
Corner corner(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d e1 = a - p, e2 = b - p;
  const double s = e1.cross(e2).norm(), c = e1.dot(e2);
  const double cot =
      s > 0 ? c / s : (c < 0 ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity());
  return {std::atan2(s, c), cot};
}

// Vertices with a boundary edge: an edge of a face with no face across it.
std::vector<char> boundary_vertices(const Mesh& mesh) {
  std::vector<char> b(mesh.n_vertices(), 0);
  const auto& F = mesh.faces();
  const auto& A = mesh.face_adjacency();
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (A(f, k) < 0) b[static_cast<std::size_t>(F(f, k))] = b[static_cast<std::size_t>(F(f, (k + 1) % 3))] = 1;
  return b;
}

}  // namespace

Eigen::VectorXd angle_deficit(const Mesh& mesh) {
  const auto V = mesh.vertices();
  const auto& F = mesh.faces();
  const auto boundary = boundary_vertices(mesh);
  const auto n = static_cast<Eigen::Index>(mesh.n_vertices());
  Eigen::VectorXd K(n);
  // Each vertex sums its own faces in the one-ring's (ascending) order: independent of the thread count.
#pragma omp parallel for schedule(static) num_threads(num_threads())
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto faces = mesh.vertex_faces()[static_cast<std::size_t>(i)];
    if (faces.empty()) {
      K[i] = 0.0;
      continue;
    }
    double sum = 0.0;
    for (const std::int32_t f : faces) {
      int k = 0;
      while (F(f, k) != i) ++k;
      sum += corner(V.row(i).transpose(), V.row(F(f, (k + 1) % 3)).transpose(), V.row(F(f, (k + 2) % 3)).transpose())
                 .angle;
    }
    K[i] = (boundary[static_cast<std::size_t>(i)] ? kPi : 2.0 * kPi) - sum;
  }
  return K;
}

Eigen::VectorXd roughness(const Mesh& mesh, const RoughnessParameters& params) {
  if (!(params.min_half_weight > 0 && params.max_half_weight >= params.min_half_weight &&
        std::isfinite(params.max_half_weight)))
    throw InvalidInput("roughness: the half-weight bounds must satisfy 0 < min <= max < inf");
  const auto V = mesh.vertices();
  const auto& F = mesh.faces();
  const Eigen::VectorXd K = angle_deficit(mesh).cwiseAbs();
  const auto half = [&](double cot) { return std::clamp(0.5 * cot, params.min_half_weight, params.max_half_weight); };
  const auto n = static_cast<Eigen::Index>(mesh.n_vertices());
  Eigen::VectorXd lr(n);
#pragma omp parallel for schedule(static) num_threads(num_threads())
  for (Eigen::Index i = 0; i < n; ++i) {
    // Edge i-j collects the half-weight of the angle opposite it in each face that holds it, so summing
    // over i's faces gives sum_j w_ij |K_j| and sum_j w_ij without an explicit neighbour map.
    double weighted = 0.0, total = 0.0;
    for (const std::int32_t f : mesh.vertex_faces()[static_cast<std::size_t>(i)]) {
      int k = 0;
      while (F(f, k) != i) ++k;
      const std::int32_t j = F(f, (k + 1) % 3), l = F(f, (k + 2) % 3);
      const Eigen::Vector3d pi = V.row(i).transpose(), pj = V.row(j).transpose(), pl = V.row(l).transpose();
      const double w_ij = half(corner(pl, pi, pj).cot);  // the angle at l is opposite edge i-j
      const double w_il = half(corner(pj, pi, pl).cot);  // the angle at j is opposite edge i-l
      weighted += w_ij * K[j] + w_il * K[l];
      total += w_ij + w_il;
    }
    lr[i] = total > 0 ? std::fabs(K[i] - weighted / total) : 0.0;
  }
  return lr;
}

}  // namespace jndmesh
