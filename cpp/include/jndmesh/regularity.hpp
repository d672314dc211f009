// Visual regularity (Eqs. 10-12, MODEL_NOTES §5): how well a face's contrast is predicted, linearly,
// from the contrasts of its edge neighbours, with coefficients fitted over its neighbourhood.
//   - neighbour contrasts (c1, c2, c3) in descending order, 0 for a missing (boundary) neighbour;
//   - neighbourhood: breadth-first over edge adjacency, entering faces whose centroid is within R of
//     the face's centroid (R: one cycle at 3.5 cpd at the face's depth), united with every face that
//     shares a vertex with it;
//   - least squares over the neighbourhood, minimum-norm when rank-deficient; r = |c - x · (c1, c2, c3)|.
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "jndmesh/mesh.hpp"
#include "jndmesh/scene.hpp"

namespace jndmesh {

/// Neighbour contrasts of face f, descending (MODEL_NOTES §5).
Eigen::Vector3d neighbor_contrasts(const Mesh& mesh, const Eigen::VectorXd& contrast, Eigen::Index f);

/// Regularity neighbourhood of face f (ascending face indices).
std::vector<std::int32_t> regularity_neighborhood(
    const Mesh& mesh, const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& centroids, Eigen::Index f,
    double radius);

/// The least-squares fit of Eq. (11) from its rows: add each neighbourhood face's descending neighbour
/// contrasts `a` and its own contrast `c`, in a fixed order (the sums then do not depend on threads),
/// then `residual` gives r = |c - x · a| for the face itself (minimum-norm x when rank-deficient).
class RegularityFit {
 public:
  void add(const Eigen::Vector3d& a, double c);
  double residual(double c, const Eigen::Vector3d& a) const;

 private:
  double s_[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};  // the six distinct entries of A^T A, then A^T b
};

/// Regularity of single faces under contrasts supplied by the caller (`contrast_of(face)`), for code
/// that evaluates contrast locally, such as the JND under a set of lights. Keeps scratch space: use
/// one object per thread.
class LocalRegularity {
 public:
  LocalRegularity(const Mesh& mesh, const Scene& scene);
  double operator()(Eigen::Index f, const std::function<double(std::int32_t)>& contrast_of);
  /// Face f's neighbourhood in the fit's order (breadth-first, then the faces sharing a vertex),
  /// replacing `out`: it does not depend on the light, so callers fitting under many lights keep it.
  void neighborhood(Eigen::Index f, std::vector<std::int32_t>& out);

 private:
  const Mesh& mesh_;
  ViewGeometry view_;
  double frequency_;
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> centroids_;
  std::vector<std::int32_t> mark_;
  std::vector<std::int32_t> queue_;
  std::vector<std::int32_t> neighborhood_;  // operator()'s scratch
  std::int32_t stamp_ = 0;
};

/// Per-face regularity r of the per-face `contrast` under the scene's viewing geometry.
Eigen::VectorXd regularity(const Mesh& mesh, const Eigen::VectorXd& contrast, const Scene& scene);

}  // namespace jndmesh
