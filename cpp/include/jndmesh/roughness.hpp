// Local surface roughness of [WTM12] (Wang, Torkhani, Montanvert 2012), the modulation of the paper's
// roughness noise (Eq. 17, MODEL_NOTES §9): the difference between a vertex's absolute discrete Gaussian
// curvature and the cotangent-weighted mean of its neighbours'.
#pragma once

#include <Eigen/Core>

#include "jndmesh/mesh.hpp"

namespace jndmesh {

/// Bounds of each half-weight cot(angle) / 2 of the cotangent weights (MODEL_NOTES §9): a right or
/// obtuse angle would give a weight <= 0, a needle one without bound.
struct RoughnessParameters {
  double min_half_weight = 0.001;
  double max_half_weight = 1000.0;
};

/// Angle deficit K_i of every vertex: 2 pi - (sum of its corner angles), pi - (sum) on the boundary
/// (not divided by area). 0 for an unreferenced vertex.
Eigen::VectorXd angle_deficit(const Mesh& mesh);

/// Local roughness lr_i = | |K_i| - sum_j w_ij |K_j| / sum_j w_ij | over the one-ring neighbours j,
/// w_ij = h(alpha_ij) + h(beta_ij), h(x) = clamp(cot(x) / 2, min, max) over the (one or two) angles
/// opposite edge ij. 0 for an unreferenced vertex. Deterministic whatever the thread count.
Eigen::VectorXd roughness(const Mesh& mesh, const RoughnessParameters& params = {});

}  // namespace jndmesh
