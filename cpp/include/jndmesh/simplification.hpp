// Perceptual simplification (the paper's supplementary material, MODEL_NOTES §9): edge-collapse
// decimation on OpenMesh's Decimater with a module of ours. Every original vertex is tracked on the
// simplified surface (assigned to a face); a collapse is allowed only while each affected original
// vertex stays within its JND of the collapsed surface, and collapses are taken in the order of their
// quadric error relative to the local JND (Q / jnd^2), so that the cheapest collapses, perceptually,
// go first. OpenMesh's normal-flipping module keeps faces from folding over.
#pragma once

#include <cstddef>
#include <functional>

#include <Eigen/Core>

#include "jndmesh/mesh.hpp"

namespace jndmesh {

struct SimplifyOptions {
  std::size_t target_faces = 0;            ///< stop at this many faces (0: as far as the JND allows)
  double margin = 1.0;                     ///< an original vertex may move up to margin * its JND
  double max_normal_deviation_deg = 90.0;  ///< OpenMesh's normal-flipping module: largest face normal turn
};

struct SimplifyResult {
  RowMatrixX3d vertices;
  RowMatrixX3i faces;
  std::size_t collapses = 0;
  double seconds = 0.0;
};

/// Simplifies `mesh` under per-vertex thresholds `jnd` (scene units, one per vertex; a vertex with a
/// non-finite or non-positive threshold may not move). Throws InvalidInput for a bad size or option.
SimplifyResult simplify(const Mesh& mesh, const Eigen::VectorXd& jnd, const SimplifyOptions& options = {});

/// The plain quadric-error decimation (OpenMesh's ModQuadricT, with the same normal-flipping guard) to
/// `target_faces`: the baseline the perceptual simplification is compared with.
SimplifyResult quadric_decimate(const Mesh& mesh, std::size_t target_faces, double max_normal_deviation_deg = 90.0);

}  // namespace jndmesh
