#include "jndmesh/seen_faces.hpp"

namespace jndmesh {

std::vector<std::uint8_t> camera_facing_faces(const Mesh& mesh, const ViewGeometry& view) {
  const auto V = mesh.vertices();
  const auto& F = mesh.faces();
  const auto FN = mesh.face_normals();
  std::vector<std::uint8_t> seen(static_cast<std::size_t>(F.rows()), 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d c = (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))).transpose() / 3.0;
    seen[static_cast<std::size_t>(f)] = (view.camera_position - c).dot(FN.row(f).transpose()) > 0.0 ? 1 : 0;
  }
  return seen;
}

}  // namespace jndmesh
