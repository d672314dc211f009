// jndmesh::Mesh: an immutable triangle mesh on OpenMesh's array kernel (double-precision points and
// normals) with everything the perceptual model reads over and over computed once at construction:
// area-weighted normals (MODEL_NOTES §1), the bounding box (camera fit, §3; search scale, §7), and
// the neighbourhoods of §5 and §7 as flat CSR arrays.
//
// Construction validates its input and throws (never crashes, never stores NaN):
//   InvalidInput    wrong shape or scalar type, empty mesh, non-finite coordinate, a face that repeats
//                   a vertex, a non-manifold edge or inconsistent orientation, a closed fan of faces
//                   meeting another fan at a vertex (open fans meeting at a boundary vertex, a bow-tie,
//                   are accepted: the half-edge mesh holds them and every result stays finite);
//   IndexOutOfRange a face index < 0 or >= the vertex count (checked before any narrowing to int32).
// Vertex and face order are kept exactly as given: vertex i and face j of the input are vertex i and
// face j of the mesh. Unreferenced vertices are kept (their normal is zero).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include <Eigen/Core>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "jndmesh/adjacency.hpp"
#include "jndmesh/array_view.hpp"
#include "jndmesh/normals.hpp"

namespace jndmesh {

/// OpenMesh traits: double-precision points and normals on vertices and faces.
struct OpenMeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Normal);
  FaceAttributes(OpenMesh::Attributes::Normal);
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<OpenMeshTraits>;

/// Axis-aligned bounding box of all vertices (unreferenced ones included).
struct BoundingBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  Eigen::Vector3d center() const { return 0.5 * (min + max); }
  Eigen::Vector3d extent() const { return max - min; }
  /// Length of the diagonal: the scene scale D of MODEL_NOTES §3-4 and §7.
  double diagonal() const { return extent().norm(); }
};

/// Summary numbers of a mesh (what `jndmesh info` prints).
struct MeshStatistics {
  std::size_t n_vertices = 0;
  std::size_t n_faces = 0;
  std::size_t n_edges = 0;
  std::size_t n_boundary_edges = 0;
  std::size_t n_unreferenced_vertices = 0;
  std::size_t n_zero_area_faces = 0;
  long euler_characteristic = 0;  ///< V - E + F over referenced vertices
  double surface_area = 0.0;
  double min_edge_length = 0.0;
  double mean_edge_length = 0.0;
  double max_edge_length = 0.0;
};

/// The corner of triangle f that is neither a nor b (f contains the edge a-b).
inline std::int32_t opposite_vertex(const RowMatrixX3i& F, Eigen::Index f, std::int32_t a, std::int32_t b) {
  for (int k = 0; k < 3; ++k)
    if (F(f, k) != a && F(f, k) != b) return F(f, k);
  return F(f, 0);
}

class Mesh {
 public:
  /// Builds a mesh from an (N, 3) array of coordinates (float32 or float64) and an (M, 3) array of
  /// vertex indices (any integer type), in any memory layout. Throws as described above.
  Mesh(const ArrayView2D& vertices, const ArrayView2D& faces);

  /// Builds a mesh from any dense Eigen matrices (N x 3 coordinates, M x 3 indices).
  template <class DV, class DF>
  Mesh(const Eigen::DenseBase<DV>& vertices, const Eigen::DenseBase<DF>& faces)
      : Mesh(view_of(vertices), view_of(faces)) {}

  std::size_t n_vertices() const { return n_vertices_; }
  std::size_t n_faces() const { return static_cast<std::size_t>(faces_.rows()); }

  /// Vertex positions, a view of OpenMesh's point storage (N x 3, row-major).
  Eigen::Map<const RowMatrixX3d> vertices() const;
  /// Triangles as vertex indices (M x 3), in input order and orientation.
  const RowMatrixX3i& faces() const { return faces_; }
  /// Area-weighted unit vertex normals, a view of OpenMesh's vertex-normal property (zero if isolated).
  Eigen::Map<const RowMatrixX3d> vertex_normals() const;
  /// Unit face normals (right-hand rule), a view of OpenMesh's face-normal property (zero if area 0).
  Eigen::Map<const RowMatrixX3d> face_normals() const;
  /// Face areas.
  const Eigen::VectorXd& face_areas() const { return face_areas_; }
  const BoundingBox& bounding_box() const { return bbox_; }

  /// One-ring faces of each vertex: the faces incident to it, ascending.
  const Adjacency& vertex_faces() const { return vertex_faces_; }
  /// One-ring vertices of each vertex: the vertices sharing an edge with it, ascending.
  const Adjacency& vertex_neighbors() const { return vertex_neighbors_; }
  /// Two-ring faces of each vertex: the faces incident to it or to one of its one-ring vertices,
  /// ascending. These are the faces whose smooth-shaded contrast changes when the vertex moves
  /// (MODEL_NOTES §7).
  const Adjacency& two_ring_faces() const { return two_ring_faces_; }
  /// Edge-adjacent faces: entry (f, i) is the face across the edge (F(f, i), F(f, (i + 1) % 3)), or -1
  /// on a boundary. Used for the neighbour contrasts of the regularity (MODEL_NOTES §5).
  const RowMatrixX3i& face_adjacency() const { return face_adjacency_; }

  MeshStatistics statistics() const;

  /// The underlying OpenMesh mesh (for OpenMesh's tools). Read-only: jndmesh meshes are immutable.
  const TriMesh& openmesh() const { return *om_; }

 private:
  void build_openmesh(const ArrayView2D& vertices);
  void build_vertex_faces();
  void check_manifold() const;
  void build_neighborhoods();
  void build_face_adjacency();
  void compute_geometry();

  std::size_t n_vertices_ = 0;
  // Held by pointer so that the views stay valid when a Mesh is moved.
  std::shared_ptr<TriMesh> om_;
  RowMatrixX3i faces_;
  Eigen::VectorXd face_areas_;
  BoundingBox bbox_;
  Adjacency vertex_faces_;
  Adjacency vertex_neighbors_;
  Adjacency two_ring_faces_;
  RowMatrixX3i face_adjacency_;
};

}  // namespace jndmesh
