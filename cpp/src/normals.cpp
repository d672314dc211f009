#include "jndmesh/normals.hpp"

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

}  // namespace jndmesh
