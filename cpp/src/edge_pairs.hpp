// The flat model's units (MODEL_NOTES §8): an interior edge between two faces, whose pattern runs between
// the two vertices opposite it. One enumeration for the analysis, both JND searches and the fast
// search's pair units (internal).
#pragma once

#include <cstdint>
#include <vector>

#include "jndmesh/mesh.hpp"

namespace jndmesh::detail {

struct EdgeFaces {
  std::int32_t f, g;          // the two faces
  std::int32_t opp_f, opp_g;  // the vertices opposite the edge in f and in g
};

// The edge at corner k of face f (from F(f, k) to F(f, k + 1)), shared with face g = face_adjacency(f, k) >= 0.
inline EdgeFaces edge_faces(const RowMatrixX3i& F, std::int32_t f, int k, std::int32_t g) {
  const std::int32_t a = F(f, k), b = F(f, (k + 1) % 3);
  return {f, g, F(f, (k + 2) % 3), opposite_vertex(F, g, a, b)};
}

// The edges a move of v affects: every interior edge of a face incident to v (the edges incident to v and
// those opposite it), each once (the first of f-g and g-f), in vertex_faces' and then corner order.
inline void affected_edges(const Mesh& mesh, std::int32_t v, std::vector<EdgeFaces>& out) {
  const auto& F = mesh.faces();
  const auto& adj = mesh.face_adjacency();
  out.clear();
  for (const std::int32_t f : mesh.vertex_faces()[static_cast<std::size_t>(v)]) {
    for (int k = 0; k < 3; ++k) {
      const std::int32_t g = adj(f, k);
      if (g < 0) continue;
      bool seen = false;
      for (const EdgeFaces& p : out) seen = seen || (p.f == g && p.g == f) || (p.f == f && p.g == g);
      if (!seen) out.push_back(edge_faces(F, f, k, g));
    }
  }
}

}  // namespace jndmesh::detail
