#include "jndmesh/regularity.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "jndmesh/frequency.hpp"
#include "jndmesh/parallel.hpp"

namespace jndmesh {

namespace {

using Centroids = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

Centroids face_centroids(const Mesh& mesh) {
  const auto V = mesh.vertices();
  const auto& F = mesh.faces();
  Centroids C(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) C.row(f) = (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))) / 3.0;
  return C;
}

// Visits the neighbourhood of face f once each; `mark` (size n_faces, per thread) holds the stamp
// `stamp` for faces already taken. `queue` is scratch.
template <class Visit>
void for_each_in_neighborhood(const Mesh& mesh, const Centroids& C, Eigen::Index f, double radius,
                              std::vector<std::int32_t>& mark, std::int32_t stamp, std::vector<std::int32_t>& queue,
                              Visit visit) {
  const auto& F = mesh.faces();
  const auto& A = mesh.face_adjacency();
  const double r2 = radius * radius;
  queue.clear();
  auto take = [&](std::int32_t g) {
    if (mark[static_cast<std::size_t>(g)] == stamp) return false;
    mark[static_cast<std::size_t>(g)] = stamp;
    visit(g);
    return true;
  };
  take(static_cast<std::int32_t>(f));
  queue.push_back(static_cast<std::int32_t>(f));
  // Breadth-first over edge adjacency, within the ball.
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::int32_t g = queue[head];
    for (int k = 0; k < 3; ++k) {
      const std::int32_t h = A(g, k);
      if (h < 0 || mark[static_cast<std::size_t>(h)] == stamp) continue;
      if ((C.row(h) - C.row(f)).squaredNorm() > r2) continue;
      take(h);
      queue.push_back(h);
    }
  }
  // United with the faces sharing a vertex with f.
  for (int k = 0; k < 3; ++k)
    for (const std::int32_t g : mesh.vertex_faces()[static_cast<std::size_t>(F(f, k))]) take(g);
}

// Adjugate of a symmetric 3x3 matrix (its inverse times its determinant).
Eigen::Matrix3d adjugate_symmetric(const Eigen::Matrix3d& M) {
  Eigen::Matrix3d a;
  a(0, 0) = M(1, 1) * M(2, 2) - M(1, 2) * M(1, 2);
  a(0, 1) = a(1, 0) = M(0, 2) * M(1, 2) - M(0, 1) * M(2, 2);
  a(0, 2) = a(2, 0) = M(0, 1) * M(1, 2) - M(0, 2) * M(1, 1);
  a(1, 1) = M(0, 0) * M(2, 2) - M(0, 2) * M(0, 2);
  a(1, 2) = a(2, 1) = M(0, 1) * M(0, 2) - M(0, 0) * M(1, 2);
  a(2, 2) = M(0, 0) * M(1, 1) - M(0, 1) * M(0, 1);
  return a;
}

// Solves the least-squares fit from its accumulated normal equations s (the six distinct entries of
// A^T A, then A^T b) and returns r = |c - x · a| for the face's own row a and contrast c.
double residual(const double s[9], double c, const Eigen::Vector3d& a) {
  Eigen::Matrix3d AtA;
  AtA << s[0], s[1], s[2], s[1], s[3], s[4], s[2], s[4], s[5];
  const Eigen::Vector3d Atb(s[6], s[7], s[8]);
  // Well conditioned (the common case): Cramer's rule on the symmetric 3x3 system. The ratio of
  // the determinant to (trace / 3)^3 is 1 for a multiple of the identity and 0 when singular.
  // Otherwise the minimum-norm solution: the normal equations share A's null space, and the
  // complete orthogonal decomposition returns the minimum-norm solution of a rank-deficient system.
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  const Eigen::Matrix3d adj = adjugate_symmetric(AtA);
  const double det = AtA.row(0).dot(adj.col(0));
  const double tr3 = AtA.trace() / 3.0;
  if (tr3 > 0 && det > 1e-9 * tr3 * tr3 * tr3) {
    x = adj * Atb / det;
  } else if (!AtA.isZero(0.0)) {
    Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix3d> cod;
    cod.setThreshold(1e-12);
    cod.compute(AtA);
    x = cod.solve(Atb);
  }
  return std::fabs(c - x.dot(a));
}

void accumulate(double s[9], const Eigen::Vector3d& a, double c) {
  s[0] += a[0] * a[0], s[1] += a[0] * a[1], s[2] += a[0] * a[2];
  s[3] += a[1] * a[1], s[4] += a[1] * a[2], s[5] += a[2] * a[2];
  s[6] += c * a[0], s[7] += c * a[1], s[8] += c * a[2];
}

double face_radius(const Centroids& C, Eigen::Index f, const ViewGeometry& view, double frequency) {
  const double depth = (view.camera_position - C.row(f).transpose()).norm();
  return cycle_length(frequency, depth, view);
}

}  // namespace

void RegularityFit::add(const Eigen::Vector3d& a, double c) { accumulate(s_, a, c); }
double RegularityFit::residual(double c, const Eigen::Vector3d& a) const { return jndmesh::residual(s_, c, a); }

Eigen::Vector3d neighbor_contrasts(const Mesh& mesh, const Eigen::VectorXd& contrast, Eigen::Index f) {
  Eigen::Vector3d c;
  for (int k = 0; k < 3; ++k) {
    const std::int32_t g = mesh.face_adjacency()(f, k);
    c[k] = g >= 0 ? contrast[g] : 0.0;
  }
  std::sort(c.data(), c.data() + 3, std::greater<double>());
  return c;
}

std::vector<std::int32_t> regularity_neighborhood(const Mesh& mesh, const Centroids& C, Eigen::Index f, double radius) {
  std::vector<std::int32_t> mark(mesh.n_faces(), -1);
  std::vector<std::int32_t> queue, out;
  for_each_in_neighborhood(mesh, C, f, radius, mark, 0, queue, [&](std::int32_t g) { out.push_back(g); });
  std::sort(out.begin(), out.end());
  return out;
}

LocalRegularity::LocalRegularity(const Mesh& mesh, const Scene& scene)
    : mesh_(mesh),
      view_(view_geometry(scene, mesh)),
      frequency_(scene.regularity_frequency),
      centroids_(face_centroids(mesh)),
      mark_(mesh.n_faces(), -1) {}

void LocalRegularity::neighborhood(Eigen::Index f, std::vector<std::int32_t>& out) {
  if (++stamp_ == std::numeric_limits<std::int32_t>::max()) {
    std::fill(mark_.begin(), mark_.end(), -1);
    stamp_ = 0;
  }
  out.clear();
  for_each_in_neighborhood(mesh_, centroids_, f, face_radius(centroids_, f, view_, frequency_), mark_, stamp_, queue_,
                           [&](std::int32_t g) { out.push_back(g); });
}

double LocalRegularity::operator()(Eigen::Index f, const std::function<double(std::int32_t)>& contrast_of) {
  auto row = [&](std::int32_t g) {
    Eigen::Vector3d c;
    for (int k = 0; k < 3; ++k) {
      const std::int32_t h = mesh_.face_adjacency()(g, k);
      c[k] = h >= 0 ? contrast_of(h) : 0.0;
    }
    std::sort(c.data(), c.data() + 3, std::greater<double>());
    return c;
  };
  const Eigen::Vector3d a = row(static_cast<std::int32_t>(f));
  const double c = contrast_of(static_cast<std::int32_t>(f));
  if (a.isZero(0.0)) return std::fabs(c);
  neighborhood(f, neighborhood_);
  RegularityFit fit;
  for (const std::int32_t g : neighborhood_) fit.add(row(g), contrast_of(g));
  return fit.residual(c, a);
}

Eigen::VectorXd regularity(const Mesh& mesh, const Eigen::VectorXd& contrast, const Scene& scene) {
  const ViewGeometry view = view_geometry(scene, mesh);
  const Centroids C = face_centroids(mesh);
  const auto nf = static_cast<Eigen::Index>(mesh.n_faces());
  // Neighbour contrasts of every face, computed once.
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> nc(nf, 3);
#pragma omp parallel for schedule(static) num_threads(num_threads())
  for (Eigen::Index f = 0; f < nf; ++f) nc.row(f) = neighbor_contrasts(mesh, contrast, f).transpose();

  Eigen::VectorXd r(nf);
#pragma omp parallel num_threads(num_threads())
  {
    std::vector<std::int32_t> mark(static_cast<std::size_t>(nf), -1);
    std::vector<std::int32_t> queue;
    // Dynamic: the cost per face varies (dark faces are free); each r[f] is computed by one
    // iteration on its own, so the result does not depend on the schedule.
#pragma omp for schedule(dynamic, 1024)
    for (Eigen::Index f = 0; f < nf; ++f) {
      // With all three neighbour contrasts 0 (a dark region, e.g. the unlit half of the mesh) the
      // prediction x · (c1, c2, c3) is 0 whatever the fit: r = |c| without solving it.
      if (nc.row(f).isZero(0.0)) {
        r[f] = std::fabs(contrast[f]);
        continue;
      }
      // Normal equations of the least-squares fit (Eq. 11), accumulated over the neighbourhood in
      // breadth-first order (fixed, so the sums do not depend on the thread count): the six distinct
      // entries of A^T A and the three of A^T b.
      double s[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
      for_each_in_neighborhood(mesh, C, f, face_radius(C, f, view, scene.regularity_frequency), mark, f, queue,
                               [&](std::int32_t g) { accumulate(s, nc.row(g).transpose(), contrast[g]); });
      r[f] = residual(s, contrast[f], nc.row(f).transpose());
    }
  }
  return r;
}

}  // namespace jndmesh
