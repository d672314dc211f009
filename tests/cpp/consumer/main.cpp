// Links the installed jndmesh through find_package(jndmesh) and uses its public API.
#include <iostream>

#include <jndmesh/jndmesh.hpp>

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const jndmesh::Mesh mesh = jndmesh::read_mesh(argv[1]);
  const auto s = mesh.statistics();
  std::cout << "jndmesh " << jndmesh::version_string << ": " << s.n_vertices << " vertices, " << s.n_faces
            << " faces, euler " << s.euler_characteristic << ", openmp " << jndmesh::has_openmp() << "\n";
  // The paper's central question through the installed library: is this distortion visible?
  jndmesh::RowMatrixX3d moved = mesh.vertices();
  moved.row(0) += 1e-3 * mesh.bounding_box().diagonal() * mesh.vertex_normals().row(0);
  const jndmesh::Visibility v = jndmesh::visibility(mesh, moved, jndmesh::Scene{});
  std::cout << "visibility S = " << v.score << (v.visible() ? " (visible)" : " (invisible)") << "\n";
  try {
    jndmesh::read_mesh("/nonexistent/mesh.ply");
  } catch (const jndmesh::IOError& e) {
    std::cout << "caught jndmesh::IOError: " << e.what() << "\n";
  }
  return 0;
}
