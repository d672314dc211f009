// Writes everything a Mesh computes (normals, areas, neighbourhood tables, statistics) to a binary
// file, so that two builds of the library can be compared byte for byte.
#include <cstdio>
#include <fstream>
#include <iostream>

#include <jndmesh/jndmesh.hpp>

template <class T>
void put(std::ofstream& out, const T* data, std::size_t n) {
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n * sizeof(T)));
}

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: jndmesh_dump MESH OUT\n";
    return 2;
  }
  const jndmesh::Mesh m = jndmesh::read_mesh(argv[1]);
  std::ofstream out(argv[2], std::ios::binary);
  put(out, m.vertices().data(), 3 * m.n_vertices());
  put(out, m.vertex_normals().data(), 3 * m.n_vertices());
  put(out, m.face_normals().data(), 3 * m.n_faces());
  put(out, m.face_areas().data(), m.n_faces());
  put(out, m.face_adjacency().data(), 3 * m.n_faces());
  for (const jndmesh::Adjacency* a : {&m.vertex_faces(), &m.vertex_neighbors(), &m.two_ring_faces()}) {
    put(out, a->offsets.data(), a->offsets.size());
    put(out, a->indices.data(), a->indices.size());
  }
  const auto s = m.statistics();
  const double stats[] = {s.surface_area,
                          s.min_edge_length,
                          s.mean_edge_length,
                          s.max_edge_length,
                          static_cast<double>(s.n_edges),
                          static_cast<double>(s.euler_characteristic)};
  put(out, stats, 6);
  std::cout << "openmp " << jndmesh::has_openmp() << ", threads " << jndmesh::num_threads() << "\n";
  return out ? 0 : 1;
}
