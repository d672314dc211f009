// Links the installed jndmesh through find_package(jndmesh) and uses its public API.
#include <iostream>

#include <jndmesh/jndmesh.hpp>

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const jndmesh::Mesh mesh = jndmesh::read_mesh(argv[1]);
  const auto s = mesh.statistics();
  std::cout << "jndmesh " << jndmesh::version_string << ": " << s.n_vertices << " vertices, " << s.n_faces
            << " faces, euler " << s.euler_characteristic << ", openmp " << jndmesh::has_openmp() << "\n";
  try {
    jndmesh::read_mesh("/nonexistent/mesh.ply");
  } catch (const jndmesh::IOError& e) {
    std::cout << "caught jndmesh::IOError: " << e.what() << "\n";
  }
  return 0;
}
