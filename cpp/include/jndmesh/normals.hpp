// Face and vertex normals (MODEL_NOTES §1): a vertex normal is the normalized sum of the
// unnormalized cross products of its incident faces, so each face weighs by its area. Zero-area faces
// contribute nothing; a vertex whose sum vanishes (isolated, or only degenerate faces) gets the zero
// vector, never NaN.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "jndmesh/adjacency.hpp"

namespace jndmesh {

using RowMatrixX3d = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using RowMatrixX3i = Eigen::Matrix<std::int32_t, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// Unnormalized cross product (p1 - p0) x (p2 - p0) of face f: its direction is the face normal,
/// its length twice the face area.
inline Eigen::Vector3d face_cross(const Eigen::Ref<const RowMatrixX3d>& V, const Eigen::Ref<const RowMatrixX3i>& F,
                                  Eigen::Index f) {
  const Eigen::Vector3d p0 = V.row(F(f, 0)).transpose();
  const Eigen::Vector3d p1 = V.row(F(f, 1)).transpose();
  const Eigen::Vector3d p2 = V.row(F(f, 2)).transpose();
  return (p1 - p0).cross(p2 - p0);
}

/// Unit face normals (rows; zero for a zero-area face) and face areas.
void compute_face_normals(const Eigen::Ref<const RowMatrixX3d>& V, const Eigen::Ref<const RowMatrixX3i>& F,
                          Eigen::Ref<RowMatrixX3d> normals, Eigen::Ref<Eigen::VectorXd> areas);

/// Area-weighted unit vertex normals. `vertex_faces` is the one-ring (Mesh::vertex_faces()); each
/// vertex sums its faces in that row's order, which makes the result independent of the thread count.
void compute_vertex_normals(const Eigen::Ref<const RowMatrixX3d>& V, const Eigen::Ref<const RowMatrixX3i>& F,
                            const Adjacency& vertex_faces, Eigen::Ref<RowMatrixX3d> normals);

/// Each vertex's faces, ascending (the layout of Mesh::vertex_faces()), for a face array not held by a Mesh.
Adjacency vertex_face_adjacency(const Eigen::Ref<const RowMatrixX3i>& F, Eigen::Index n_vertices);

/// Area-weighted unit vertex normals of a face array not held by a Mesh (a refined mesh between rounds):
/// compute_vertex_normals over vertex_face_adjacency, so the same sums in the same order as a Mesh's.
RowMatrixX3d area_weighted_vertex_normals(const Eigen::Ref<const RowMatrixX3d>& V,
                                          const Eigen::Ref<const RowMatrixX3i>& F);

}  // namespace jndmesh
