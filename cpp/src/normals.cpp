#include "jndmesh/normals.hpp"

#include <vector>

#include "jndmesh/parallel.hpp"

namespace jndmesh {

namespace {
Eigen::Vector3d normalized_or_zero(const Eigen::Vector3d& v) {
  const double n = v.norm();
  return n > 0.0 ? Eigen::Vector3d(v / n) : Eigen::Vector3d::Zero();
}
}  // namespace

void compute_face_normals(const Eigen::Ref<const RowMatrixX3d>& V, const Eigen::Ref<const RowMatrixX3i>& F,
                          Eigen::Ref<RowMatrixX3d> normals, Eigen::Ref<Eigen::VectorXd> areas) {
  const Eigen::Index nf = F.rows();
#pragma omp parallel for schedule(static) num_threads(num_threads())
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d c = face_cross(V, F, f);
    normals.row(f) = normalized_or_zero(c).transpose();
    areas[f] = 0.5 * c.norm();
  }
}

void compute_vertex_normals(const Eigen::Ref<const RowMatrixX3d>& V, const Eigen::Ref<const RowMatrixX3i>& F,
                            const Adjacency& vertex_faces, Eigen::Ref<RowMatrixX3d> normals) {
  const Eigen::Index nv = V.rows();
#pragma omp parallel for schedule(static) num_threads(num_threads())
  for (Eigen::Index v = 0; v < nv; ++v) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const std::int32_t f : vertex_faces[static_cast<std::size_t>(v)]) sum += face_cross(V, F, f);
    normals.row(v) = normalized_or_zero(sum).transpose();
  }
}

Adjacency vertex_face_adjacency(const Eigen::Ref<const RowMatrixX3i>& F, Eigen::Index n_vertices) {
  Adjacency a;
  a.offsets.assign(static_cast<std::size_t>(n_vertices) + 1, 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++a.offsets[static_cast<std::size_t>(F(f, k)) + 1];
  for (std::size_t i = 1; i < a.offsets.size(); ++i) a.offsets[i] += a.offsets[i - 1];
  a.indices.resize(static_cast<std::size_t>(a.offsets.back()));
  std::vector<std::int32_t> next(a.offsets.begin(), a.offsets.end() - 1);
  for (Eigen::Index f = 0; f < F.rows(); ++f)  // ascending f: each row comes out sorted
    for (int k = 0; k < 3; ++k)
      a.indices[static_cast<std::size_t>(next[static_cast<std::size_t>(F(f, k))]++)] = static_cast<std::int32_t>(f);
  return a;
}

RowMatrixX3d area_weighted_vertex_normals(const Eigen::Ref<const RowMatrixX3d>& V,
                                          const Eigen::Ref<const RowMatrixX3i>& F) {
  RowMatrixX3d N(V.rows(), 3);
  compute_vertex_normals(V, F, vertex_face_adjacency(F, V.rows()), N);
  return N;
}

}  // namespace jndmesh
