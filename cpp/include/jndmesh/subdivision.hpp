// Perceptually adaptive subdivision (paper §5.3, Eq. 20, MODEL_NOTES §9): refine the faces whose
// normalized contrast c · csf(f, l) exceeds 1, placing new vertices by Phong tessellation, until no
// face is visible or a face budget is reached. The comparison criterion refines contour faces instead.
//
// Refinement is red-green: a refined face splits 1-to-4 at its edge midpoints; a neighbour with two
// split edges is refined too, one with a single split edge is bisected (green) to stay conforming.
// Green pairs are merged back into their parent before the next round, so a face is never bisected
// twice (no slivers build up). A midpoint depends only on its edge's two vertices, so the result is
// crack-free; it is manifold and watertight when the input is.
//
// The refined mesh is shaded with the normals Phong tessellation carries (the input's vertex normals,
// normalized linear interpolations for new vertices), and each round judges it with them: the
// tessellated surface itself bulges (alpha = 3/4 overshoots a sphere by theta^2 / 16 at an edge's
// midpoint, theta the edge's angle), so normals recomputed from its geometry would show bumps that
// the interpolated shading does not have, and refinement would never end.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "jndmesh/mesh.hpp"
#include "jndmesh/scene.hpp"
#include "jndmesh/seen_faces.hpp"

namespace jndmesh {

enum class SubdivisionCriterion {
  Visibility,  ///< Eq. 20: c · csf(f, l) > 1 under the scene
  Contour,     ///< faces on the contour (front/back-facing edges) larger than `contour_pixels` on screen
};

struct SubdivisionOptions {
  SubdivisionCriterion criterion = SubdivisionCriterion::Visibility;
  std::size_t max_faces = 0;    ///< face budget (0: none); the most visible faces are refined first
  int max_rounds = 10;          ///< refinement rounds at most
  double alpha = 0.75;          ///< Phong tessellation shape factor (Boubekeur & Alexa 2008)
  double contour_pixels = 1.0;  ///< contour criterion: refine contour faces whose longest edge spans more
  /// Faces whose longest edge spans at most this many pixels on screen are not refined (0: the paper's
  /// criterion alone). A pattern below a pixel cannot be displayed: refining it changes nothing seen,
  /// and near the terminator, where a tiny face keeps a high Michelson contrast, Eq. 20 alone would
  /// refine without end (MODEL_NOTES §9 names no stop but the budget).
  double min_pixels = 1.0;
  /// The faces the camera sees from behind or edge-on are not refined (Ignore, the default: Fig. 13 is a
  /// rendering from one viewpoint, and adaptive refinement is view-dependent, §5.3), or refined as any
  /// other (Count: every face visible, as MODEL_NOTES §1 assumed). docs/model.md, "Agreement with the paper".
  UnseenFaces unseen_faces = UnseenFaces::Ignore;
  /// Called after each round with (round, faces); returning false cancels (throws Cancelled).
  std::function<bool(int, std::size_t)> progress;
};

struct SubdivisionResult {
  RowMatrixX3d vertices;
  RowMatrixX3i faces;
  /// The normals Phong tessellation carried: the input's vertex normals, interpolated for new vertices.
  RowMatrixX3d normals;
  std::vector<std::size_t> faces_per_round;  ///< face count after each round (first: the input's)
  int rounds = 0;
  bool budget_reached = false;
  std::size_t selected_faces = 0;  ///< faces the criterion still selects in the result (0: done)
  std::size_t visible_faces = 0;   ///< faces with c · csf > 1 in the result, whatever their size (seen ones, where
                                   ///< unseen faces are ignored)
  double seconds = 0.0;            ///< wall time of the refinement
};

/// Phong tessellation of the midpoint of an edge (p_i, n_i)-(p_j, n_j): p = (p_i + p_j) / 2,
/// p* = (1 - alpha) p + alpha (pi_i(p) + pi_j(p)) / 2, pi_k(p) = p - ((p - p_k) · n_k) n_k.
Eigen::Vector3d phong_midpoint(const Eigen::Vector3d& pi, const Eigen::Vector3d& ni, const Eigen::Vector3d& pj,
                               const Eigen::Vector3d& nj, double alpha);

/// Per-face normalized contrast c · csf(f, l) of the mesh (vertices, faces) shaded with `normals` (one
/// unit row per vertex; nullptr: area-weighted normals of the geometry), under `scene` with the camera and
/// luminance of `reference` (so that refining a mesh does not move its camera). Faces with c = 0 give 0.
Eigen::VectorXd normalized_contrast(const RowMatrixX3d& vertices, const RowMatrixX3i& faces, const Scene& scene,
                                    const Mesh& reference, const RowMatrixX3d* normals = nullptr);

/// Refines `mesh` as described above. Throws InvalidInput for flat shading (the criterion is per face),
/// a bad option, and Cancelled when `progress` says so.
SubdivisionResult adaptive_subdivide(const Mesh& mesh, const Scene& scene, const SubdivisionOptions& options = {});

}  // namespace jndmesh
