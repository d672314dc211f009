// The visibility of a distortion (paper Eqs. 18-19, MODEL_NOTES §9): each vertex's displacement divided
// by its JND along the direction it actually moved (ϑ), pooled over the mesh by a Minkowski mean (S).
// S <= 1: the distortion is predicted invisible. The answer a mesh tool linking jndmesh asks for.
#pragma once

#include <Eigen/Core>

#include "jndmesh/jnd.hpp"
#include "jndmesh/mesh.hpp"
#include "jndmesh/scene.hpp"

namespace jndmesh {

/// The Minkowski exponent of Eq. 19 by default (the paper's p = 2).
constexpr double kMinkowskiExponent = 2.0;

struct Visibility {
  Eigen::VectorXd theta;      ///< ϑ per vertex: |v' - v| / jnd(v; direction of v' - v); 0 for an unmoved vertex
  Eigen::VectorXd threshold;  ///< the JND along each vertex's displacement (its normal's, unmoved), scene units
  double score = 0.0;         ///< S = (mean ϑ^p)^(1/p) over all vertices, unmoved ones included
  double p = kMinkowskiExponent;
  bool visible() const { return score > 1.0; }
};

/// S = (mean ϑ^p)^(1/p) (Eq. 19), computed as m (mean (ϑ/m)^p)^(1/p) with m the largest ϑ, which no p
/// in [1, 1e6] over- or underflows; 0 for an empty or all-zero ϑ. InvalidInput for p outside [1, 1e6]
/// (below 1 it is no mean of the kind Eq. 19 intends: p -> 0 sends S to 0 whatever the distortion) or
/// a ϑ that is negative or not finite.
double minkowski_score(const Eigen::Ref<const Eigen::VectorXd>& theta, double p = kMinkowskiExponent);

/// ϑ and S of moving the mesh's vertices to `displaced` (N x 3, same connectivity), each vertex's JND
/// taken along its own displacement under `options` (the settings; `vertices` must be unset). Another
/// connectivity: give each vertex's closest point on the other surface (the Python layer does, with libigl).
Visibility visibility(const Mesh& mesh, const RowMatrixX3d& displaced, const Scene& scene,
                      const JndOptions& options = {}, double p = kMinkowskiExponent);

}  // namespace jndmesh
