#include "jndmesh/visibility.hpp"

#include <cmath>
#include <string>

#include "jndmesh/errors.hpp"

namespace jndmesh {

namespace {
void check_minkowski_exponent(double p) {
  if (!(p >= 1.0 && p <= 1e6))
    throw InvalidInput("the Minkowski exponent p must be in [1, 1e6], got " + std::to_string(p));
}
}  // namespace

double minkowski_score(const Eigen::Ref<const Eigen::VectorXd>& theta, double p) {
  check_minkowski_exponent(p);
  if (theta.size() == 0) return 0.0;
  if (!theta.allFinite() || (theta.array() < 0).any()) throw InvalidInput("ϑ must be finite and non-negative");
  const double m = theta.maxCoeff();
  if (!(m > 0)) return 0.0;
  // Scaled by the largest ϑ: every (ϑ/m)^p is in [0, 1], and their mean is at least 1/N.
  const double mean = (theta.array() / m).pow(p).mean();
  return m * std::pow(mean, 1.0 / p);
}

Visibility visibility(const Mesh& mesh, const RowMatrixX3d& displaced, const Scene& scene, const JndOptions& options,
                      double p) {
  const auto nv = static_cast<Eigen::Index>(mesh.n_vertices());
  if (displaced.rows() != nv)
    throw InvalidInput("visibility: displaced vertices must have shape (" + std::to_string(nv) + ", 3), got (" +
                       std::to_string(displaced.rows()) + ", 3)");
  if (!displaced.allFinite()) throw InvalidInput("visibility: displaced vertices contain non-finite values");
  if (options.vertices) throw InvalidInput("visibility: the score pools every vertex (options.vertices must be unset)");
  check_minkowski_exponent(p);  // before the JND, not after it
  const auto V = mesh.vertices();
  const auto N = mesh.vertex_normals();
  const RowMatrixX3d d = displaced - V;
  Eigen::VectorXd mag = d.rowwise().norm();
  // Each vertex's JND along the direction it moved; an unmoved one's along its normal (its ϑ is 0
  // whatever the threshold, which is reported), any direction for one without a normal (no face).
  RowMatrixX3d u(nv, 3);
  for (Eigen::Index i = 0; i < nv; ++i) {
    if (mag[i] > 0)
      u.row(i) = d.row(i) / mag[i];
    else if (N.row(i).squaredNorm() > 0)
      u.row(i) = N.row(i);
    else
      u.row(i) = Eigen::RowVector3d(0, 0, 1);
  }
  const JndResult r = jnd(mesh, scene, &u, options);
  Visibility out;
  out.p = p;
  out.threshold = r.threshold;
  out.theta = Eigen::VectorXd::Zero(nv);
  for (Eigen::Index i = 0; i < nv; ++i)
    if (mag[i] > 0) out.theta[i] = mag[i] / r.threshold[i];
  out.score = minkowski_score(out.theta, p);
  return out;
}

}  // namespace jndmesh
