#include "jndmesh/mesh.hpp"

#include "jndmesh/memory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "jndmesh/errors.hpp"
#include "jndmesh/memory.hpp"
#include "jndmesh/parallel.hpp"

namespace jndmesh {

static_assert(sizeof(OpenMesh::Vec3d) == 3 * sizeof(double), "the views assume packed OpenMesh points");

namespace {
// Squares of squares stay finite and normal: the analysis compares squared areas (fourth powers of
// lengths) with each other; at 1e140 every face came out degenerate and every threshold NaN, silently.
constexpr double kMaxCoordinate = 1e75;
constexpr double kMinDiagonal = 1e-75;
}  // namespace

namespace {

std::string shape_string(const ArrayView2D& a) {
  return "(" + std::to_string(a.rows) + ", " + std::to_string(a.cols) + ")";
}

std::string face_string(const RowMatrixX3i& F, Eigen::Index f) {
  return "face " + std::to_string(f) + " (" + std::to_string(F(f, 0)) + ", " + std::to_string(F(f, 1)) + ", " +
         std::to_string(F(f, 2)) + ")";
}

// Position of vertex v in face f (0, 1 or 2); the caller guarantees v is a corner of f.
int corner_of(const RowMatrixX3i& F, std::int32_t f, std::int32_t v) {
  return F(f, 0) == v ? 0 : (F(f, 1) == v ? 1 : 2);
}

// Builds a CSR table whose row i is the sorted set of the indices (in [0, universe)) that
// `visit(i, emit)` emits, duplicates removed. Duplicates are found with a per-thread mark array
// (mark[j] == i: already in row i), so a row costs its candidate count plus a sort of its distinct
// entries. Two passes, counting then filling; each row is written by one iteration, so the table is
// the same for any thread count.
template <class Visit>
Adjacency build_unique_csr(std::size_t rows, std::size_t universe, Visit visit) {
  Adjacency a;
  a.offsets.assign(rows + 1, 0);
  const auto n = static_cast<std::ptrdiff_t>(rows);
#pragma omp parallel num_threads(num_threads())
  {
    std::vector<std::ptrdiff_t> mark(universe, -1);
#pragma omp for schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      std::int32_t count = 0;
      visit(static_cast<std::size_t>(i), [&](std::int32_t j) {
        if (mark[static_cast<std::size_t>(j)] != i) {
          mark[static_cast<std::size_t>(j)] = i;
          ++count;
        }
      });
      a.offsets[static_cast<std::size_t>(i) + 1] = count;
    }
  }
  std::int64_t total = 0;
  for (std::size_t i = 0; i < rows; ++i) {
    total += a.offsets[i + 1];
    if (total > std::numeric_limits<std::int32_t>::max())
      throw InvalidInput("mesh too large: a neighbourhood table exceeds 2^31 - 1 entries");
    a.offsets[i + 1] = static_cast<std::int32_t>(total);
  }
  a.indices.resize(static_cast<std::size_t>(total));
#pragma omp parallel num_threads(num_threads())
  {
    std::vector<std::ptrdiff_t> mark(universe, -1);
#pragma omp for schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      std::int32_t* const first = a.indices.data() + a.offsets[static_cast<std::size_t>(i)];
      std::int32_t* out = first;
      visit(static_cast<std::size_t>(i), [&](std::int32_t j) {
        if (mark[static_cast<std::size_t>(j)] != i) {
          mark[static_cast<std::size_t>(j)] = i;
          *out++ = j;
        }
      });
      std::sort(first, out);
    }
  }
  return a;
}

}  // namespace

Mesh::Mesh(const ArrayView2D& V, const ArrayView2D& F) : om_(std::make_shared<TriMesh>()) {
  // --- shapes and types ------------------------------------------------------------------------
  if (V.data == nullptr && V.rows > 0) throw InvalidInput("vertices: null data pointer");
  if (F.data == nullptr && F.rows > 0) throw InvalidInput("faces: null data pointer");
  if (!is_floating(V.type)) throw InvalidInput("vertices must be float32 or float64, got " + scalar_type_name(V.type));
  if (is_floating(F.type)) throw InvalidInput("faces must be an integer array, got " + scalar_type_name(F.type));
  if (V.cols != 3) throw InvalidInput("vertices must have shape (N, 3), got " + shape_string(V));
  if (F.cols != 3) {
    throw InvalidInput("faces must have shape (M, 3) (triangles only; Mesh.load triangulates polygons), got " +
                       shape_string(F));
  }
  if (V.rows == 0) throw InvalidInput("empty mesh: vertices has no rows");
  if (F.rows == 0) throw InvalidInput("empty mesh: faces has no rows");
  if (V.rows > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw InvalidInput("mesh too large: " + std::to_string(V.rows) + " vertices (at most 2^31 - 1)");
  if (F.rows > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max() / 3))
    throw InvalidInput("mesh too large: " + std::to_string(F.rows) + " faces (at most (2^31 - 1) / 3)");
  // Before anything large is allocated: a clear error rather than the out-of-memory killer.
  require_memory(memory_cost::mesh(V.rows, F.rows),
                 "a mesh of " + std::to_string(V.rows) + " vertices and " + std::to_string(F.rows) + " faces");
  n_vertices_ = V.rows;

  // --- faces: range check on the full 64-bit value, before narrowing to int32 --------------------
  const auto nf = static_cast<Eigen::Index>(F.rows);
  faces_.resize(nf, 3);
  for (Eigen::Index f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      bool overflow = false;
      const std::int64_t idx = F.integer(static_cast<std::size_t>(f), static_cast<std::size_t>(k), overflow);
      if (overflow || idx < 0 || idx >= static_cast<std::int64_t>(n_vertices_)) {
        std::ostringstream msg;
        msg << "face " << f << " refers to vertex ";
        if (overflow)
          msg << "index above 2^63 - 1";
        else
          msg << idx;
        msg << ", but the mesh has " << n_vertices_ << " vertices (valid indices are 0.." << n_vertices_ - 1 << ")";
        throw IndexOutOfRange(msg.str());
      }
      faces_(f, k) = static_cast<std::int32_t>(idx);
    }
    if (faces_(f, 0) == faces_(f, 1) || faces_(f, 1) == faces_(f, 2) || faces_(f, 0) == faces_(f, 2))
      throw InvalidInput(face_string(faces_, f) + " repeats a vertex (a degenerate face)");
  }

  build_openmesh(V);
  build_vertex_faces();
  check_manifold();
  // Topology is valid: hand the faces to OpenMesh's half-edge structure for its tools.
  for (Eigen::Index f = 0; f < nf; ++f) {
    const auto fh = om_->add_face(OpenMesh::VertexHandle(faces_(f, 0)), OpenMesh::VertexHandle(faces_(f, 1)),
                                  OpenMesh::VertexHandle(faces_(f, 2)));
    if (!fh.is_valid()) {
      // Edges are already known to be manifold and consistently oriented, so what is left is a vertex
      // whose faces form more than one fan, one of them closed: a half-edge mesh cannot hold that.
      throw InvalidInput(face_string(faces_, f) +
                         " makes one of its vertices non-manifold (two fans of faces meeting at one vertex)");
    }
  }
  build_neighborhoods();
  build_face_adjacency();
  compute_geometry();
}

void Mesh::build_openmesh(const ArrayView2D& V) {
  om_->reserve(n_vertices_, 3 * static_cast<std::size_t>(faces_.rows()) / 2 + 1,
               static_cast<std::size_t>(faces_.rows()));
  for (std::size_t i = 0; i < n_vertices_; ++i) {
    const OpenMesh::Vec3d p(V.real(i, 0), V.real(i, 1), V.real(i, 2));
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      std::ostringstream msg;
      msg << "vertex " << i << " has a non-finite coordinate (" << p[0] << ", " << p[1] << ", " << p[2] << ")";
      throw InvalidInput(msg.str());
    }
    // Squared areas are fourth powers of the coordinates: beyond 1e75 they overflow to inf.
    if (std::fabs(p[0]) > kMaxCoordinate || std::fabs(p[1]) > kMaxCoordinate || std::fabs(p[2]) > kMaxCoordinate) {
      std::ostringstream msg;
      msg << "vertex " << i << " has a coordinate beyond 1e75 in magnitude (" << p[0] << ", " << p[1] << ", " << p[2]
          << "); rescale the mesh";
      throw InvalidInput(msg.str());
    }
    om_->add_vertex(p);
  }
}

void Mesh::build_vertex_faces() {
  // Counting sort of the corners by vertex: rows come out sorted by face index.
  const auto nf = faces_.rows();
  vertex_faces_.offsets.assign(n_vertices_ + 1, 0);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) ++vertex_faces_.offsets[static_cast<std::size_t>(faces_(f, k)) + 1];
  for (std::size_t v = 0; v < n_vertices_; ++v) vertex_faces_.offsets[v + 1] += vertex_faces_.offsets[v];
  vertex_faces_.indices.resize(static_cast<std::size_t>(3 * nf));
  std::vector<std::int32_t> cursor(vertex_faces_.offsets.begin(), vertex_faces_.offsets.end() - 1);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k)
      vertex_faces_.indices[static_cast<std::size_t>(cursor[static_cast<std::size_t>(faces_(f, k))]++)] =
          static_cast<std::int32_t>(f);
}

void Mesh::check_manifold() const {
  // An oriented 2-manifold (with boundary) uses each directed edge at most once: a directed edge
  // used twice is either an orientation flip between two faces or an edge shared by three or more
  // faces (by pigeonhole, two of them agree in direction). Checked per vertex over its outgoing edges.
  //
  // Around a vertex, each incident face is a wedge from its next corner to its previous corner; the
  // wedges chain into fans. A half-edge mesh holds any number of open fans at a vertex, but a closed
  // fan must be the only one: a closed fan next to another fan is a non-manifold vertex.
  std::vector<std::pair<std::int32_t, std::int32_t>> out;    // (target vertex, face), sorted by target
  std::vector<std::pair<std::int32_t, std::int32_t>> wedge;  // (from, to), sorted by from
  std::vector<char> used;
  for (std::size_t v = 0; v < n_vertices_; ++v) {
    out.clear();
    wedge.clear();
    for (const std::int32_t f : vertex_faces_[v]) {
      const int k = corner_of(faces_, f, static_cast<std::int32_t>(v));
      out.emplace_back(faces_(f, (k + 1) % 3), f);
      wedge.emplace_back(faces_(f, (k + 1) % 3), faces_(f, (k + 2) % 3));
    }
    std::sort(out.begin(), out.end());
    for (std::size_t i = 1; i < out.size(); ++i) {
      if (out[i].first == out[i - 1].first) {
        std::ostringstream msg;
        msg << "faces " << out[i - 1].second << " and " << out[i].second << " both use the edge " << v << " -> "
            << out[i].first
            << " in the same direction: the edge is shared by more than two faces or the orientation "
               "of the faces is inconsistent (non-manifold input)";
        throw InvalidInput(msg.str());
      }
    }
    // Wedge starts are unique (they are the targets above). Walk each fan once; a walk that comes back
    // to its first wedge is a closed fan.
    std::sort(wedge.begin(), wedge.end());
    auto find_from = [&](std::int32_t from) {
      const auto it =
          std::lower_bound(wedge.begin(), wedge.end(), std::make_pair(from, std::numeric_limits<std::int32_t>::min()));
      return (it != wedge.end() && it->first == from) ? static_cast<std::ptrdiff_t>(it - wedge.begin()) : -1;
    };
    used.assign(wedge.size(), 0);
    auto walk = [&](std::size_t start) {  // marks the fan through wedge `start`
      for (std::ptrdiff_t i = static_cast<std::ptrdiff_t>(start); i >= 0 && !used[static_cast<std::size_t>(i)];
           i = find_from(wedge[static_cast<std::size_t>(i)].second))
        used[static_cast<std::size_t>(i)] = 1;
    };
    std::size_t fans = 0;
    bool closed = false;
    // Open fans first: they start at a wedge whose start is no wedge's end. What is left is closed.
    std::vector<std::int32_t> ends;
    for (const auto& w : wedge) ends.push_back(w.second);
    std::sort(ends.begin(), ends.end());
    for (std::size_t start = 0; start < wedge.size(); ++start)
      if (!std::binary_search(ends.begin(), ends.end(), wedge[start].first)) ++fans, walk(start);
    for (std::size_t start = 0; start < wedge.size(); ++start)
      if (!used[start]) ++fans, closed = true, walk(start);
    if (closed && fans > 1) {
      throw InvalidInput("vertex " + std::to_string(v) + " is non-manifold: its faces form " + std::to_string(fans) +
                         " fans, one of them closed (e.g. two closed surfaces touching at a single vertex)");
    }
  }
}

void Mesh::build_neighborhoods() {
  const Adjacency& vf = vertex_faces_;
  const RowMatrixX3i& F = faces_;
  // One-ring vertices: the corners of every incident face, other than v itself.
  vertex_neighbors_ = build_unique_csr(n_vertices_, n_vertices_, [&](std::size_t v, auto&& emit) {
    for (const std::int32_t f : vf[v])
      for (int k = 0; k < 3; ++k)
        if (F(f, k) != static_cast<std::int32_t>(v)) emit(F(f, k));
  });
  // Two-ring faces: the one-ring faces of v and of each of its one-ring vertices, i.e. the faces
  // incident to any corner of a face incident to v.
  two_ring_faces_ = build_unique_csr(n_vertices_, static_cast<std::size_t>(F.rows()), [&](std::size_t v, auto&& emit) {
    for (const std::int32_t f : vf[v])
      for (int k = 0; k < 3; ++k)
        for (const std::int32_t g : vf[static_cast<std::size_t>(F(f, k))]) emit(g);
  });
}

void Mesh::build_face_adjacency() {
  const auto nf = faces_.rows();
  face_adjacency_.resize(nf, 3);
#pragma omp parallel for schedule(static) num_threads(num_threads())
  for (Eigen::Index f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = faces_(f, k), b = faces_(f, (k + 1) % 3);
      // The neighbour across a -> b is the face that contains the opposite directed edge b -> a
      // (unique, by check_manifold).
      std::int32_t across = -1;
      for (const std::int32_t g : vertex_faces_[static_cast<std::size_t>(b)]) {
        if (g == f) continue;
        if (faces_(g, (corner_of(faces_, g, b) + 1) % 3) == a) {
          across = g;
          break;
        }
      }
      face_adjacency_(f, k) = across;
    }
  }
}

void Mesh::compute_geometry() {
  const auto nf = faces_.rows();
  const auto nv = static_cast<Eigen::Index>(n_vertices_);
  const Eigen::Map<const RowMatrixX3d> V = vertices();
  Eigen::Map<RowMatrixX3d> vn(om_->property(om_->vertex_normals_pph()).data_vector().data()->data(), nv, 3);
  Eigen::Map<RowMatrixX3d> fn(om_->property(om_->face_normals_pph()).data_vector().data()->data(), nf, 3);
  face_areas_.resize(nf);
  compute_face_normals(V, faces_, fn, face_areas_);
  compute_vertex_normals(V, faces_, vertex_faces_, vn);
  bbox_.min = V.colwise().minCoeff().transpose();
  bbox_.max = V.colwise().maxCoeff().transpose();
  if (!(bbox_.diagonal() > kMinDiagonal))
    throw InvalidInput("the mesh spans less than 1e-75 (all vertices coincide, or nearly): rescale it");
}

Eigen::Map<const RowMatrixX3d> Mesh::vertices() const {
  return Eigen::Map<const RowMatrixX3d>(om_->points()->data(), static_cast<Eigen::Index>(n_vertices_), 3);
}

Eigen::Map<const RowMatrixX3d> Mesh::vertex_normals() const {
  return Eigen::Map<const RowMatrixX3d>(om_->vertex_normals()->data(), static_cast<Eigen::Index>(n_vertices_), 3);
}

Eigen::Map<const RowMatrixX3d> Mesh::face_normals() const {
  return Eigen::Map<const RowMatrixX3d>(om_->property(om_->face_normals_pph()).data()->data(), faces_.rows(), 3);
}

MeshStatistics Mesh::statistics() const {
  MeshStatistics s;
  s.n_vertices = n_vertices_;
  s.n_faces = n_faces();
  const Eigen::Map<const RowMatrixX3d> V = vertices();
  double sum_len = 0.0;
  std::size_t n_len = 0;
  s.min_edge_length = std::numeric_limits<double>::infinity();
  for (Eigen::Index f = 0; f < faces_.rows(); ++f) {
    s.surface_area += face_areas_[f];
    if (face_areas_[f] == 0.0) ++s.n_zero_area_faces;
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = faces_(f, k), b = faces_(f, (k + 1) % 3);
      const bool boundary = face_adjacency_(f, k) < 0;
      // Each interior edge is seen from both faces: count it from the smaller face index only.
      if (!boundary && face_adjacency_(f, k) < f) continue;
      ++s.n_edges;
      if (boundary) ++s.n_boundary_edges;
      const double len = (V.row(a) - V.row(b)).norm();
      sum_len += len;
      ++n_len;
      s.min_edge_length = std::min(s.min_edge_length, len);
      s.max_edge_length = std::max(s.max_edge_length, len);
    }
  }
  s.mean_edge_length = sum_len / static_cast<double>(n_len);
  for (std::size_t v = 0; v < n_vertices_; ++v)
    if (vertex_faces_[v].empty()) ++s.n_unreferenced_vertices;
  s.euler_characteristic = static_cast<long>(s.n_vertices - s.n_unreferenced_vertices) - static_cast<long>(s.n_edges) +
                           static_cast<long>(s.n_faces);
  return s;
}

}  // namespace jndmesh
