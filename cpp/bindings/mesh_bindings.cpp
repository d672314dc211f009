// Python bindings of jndmesh::Mesh, its neighbourhood tables and mesh I/O.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <string>

#include <jndmesh/jndmesh.hpp>

#include "bindings.hpp"

namespace jndmesh_bindings {

using jndmesh::Adjacency;
using jndmesh::ArrayView2D;
using jndmesh::Mesh;
using jndmesh::ScalarType;

namespace {

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// Accepts any array-like (NumPy arrays of any layout are used in place; lists and other sequences go
// through numpy.asarray). Arrays in non-native byte order are converted, since the core reads
// native values.
py::array as_array(const py::object& obj, const char* what) {
  py::array a;
  if (py::isinstance<py::array>(obj)) {
    a = py::reinterpret_borrow<py::array>(obj);
  } else {
    try {
      a = py::module_::import("numpy").attr("asarray")(obj);
    } catch (py::error_already_set& e) {
      // Only a conversion failure says the input is not array-like; an interrupt, a MemoryError or
      // anything else raised meanwhile is the caller's and travels on as it is.
      if (!e.matches(PyExc_TypeError) && !e.matches(PyExc_ValueError)) throw;
      throw jndmesh::InvalidInput(std::string(what) + " is not array-like: " + e.what());
    }
  }
  const char order = a.dtype().attr("byteorder").cast<std::string>()[0];
  const bool little = py::module_::import("sys").attr("byteorder").cast<std::string>() == "little";
  if ((order == '>' && little) || (order == '<' && !little)) a = a.attr("astype")(a.dtype().attr("newbyteorder")("="));
  return a;
}

ScalarType scalar_type(const py::array& a, const char* what) {
  const char kind = a.dtype().kind();
  const auto size = a.itemsize();
  if (kind == 'f' && size == 4) return ScalarType::Float32;
  if (kind == 'f' && size == 8) return ScalarType::Float64;
  if (kind == 'i' || kind == 'u') {
    const bool u = kind == 'u';
    switch (size) {
      case 1:
        return u ? ScalarType::UInt8 : ScalarType::Int8;
      case 2:
        return u ? ScalarType::UInt16 : ScalarType::Int16;
      case 4:
        return u ? ScalarType::UInt32 : ScalarType::Int32;
      case 8:
        return u ? ScalarType::UInt64 : ScalarType::Int64;
      default:
        break;
    }
  }
  const std::string dtype = py::str(a.dtype()).cast<std::string>();
  throw jndmesh::InvalidInput(std::string(what) + " has dtype " + dtype +
                              "; expected float32/float64 coordinates or integer indices");
}

ArrayView2D view_of(const py::array& a, const char* what) {
  if (a.ndim() != 2)
    throw jndmesh::InvalidInput(std::string(what) + " must be a 2-D array of shape (N, 3), got shape " + shape_of(a));
  ArrayView2D v;
  v.type = scalar_type(a, what);
  v.data = a.data();
  v.rows = static_cast<std::size_t>(a.shape(0));
  v.cols = static_cast<std::size_t>(a.shape(1));
  v.row_stride = a.strides(0);
  v.col_stride = a.strides(1);
  return v;
}

std::unique_ptr<Mesh> make_mesh(const py::object& vertices, const py::object& faces) {
  const py::array V = as_array(vertices, "vertices");
  const py::array F = as_array(faces, "faces");
  const ArrayView2D vv = view_of(V, "vertices");
  const ArrayView2D fv = view_of(F, "faces");
  // V and F stay referenced (and their buffers alive) while the GIL is released.
  py::gil_scoped_release release;
  return std::make_unique<Mesh>(vv, fv);
}

py::dict statistics_dict(const Mesh& mesh) {
  const jndmesh::MeshStatistics s = mesh.statistics();
  py::dict d;
  d["vertices"] = s.n_vertices;
  d["faces"] = s.n_faces;
  d["edges"] = s.n_edges;
  d["boundary_edges"] = s.n_boundary_edges;
  d["unreferenced_vertices"] = s.n_unreferenced_vertices;
  d["zero_area_faces"] = s.n_zero_area_faces;
  d["euler_characteristic"] = s.euler_characteristic;
  d["surface_area"] = s.surface_area;
  d["min_edge_length"] = s.min_edge_length;
  d["mean_edge_length"] = s.mean_edge_length;
  d["max_edge_length"] = s.max_edge_length;
  return d;
}

}  // namespace

void bind_mesh(py::module_& m) {
  py::class_<Adjacency>(m, "Adjacency", R"doc(
Neighbourhood table in compressed sparse rows: row ``i`` is ``indices[offsets[i]:offsets[i + 1]]``,
ascending. ``offsets`` and ``indices`` are read-only int32 views of C++ storage.)doc")
      .def_property_readonly("offsets",
                             [](py::object self) {
                               const auto& a = self.cast<const Adjacency&>();
                               return readonly_vector(a.offsets.data(), a.offsets.size(), self);
                             })
      .def_property_readonly("indices",
                             [](py::object self) {
                               const auto& a = self.cast<const Adjacency&>();
                               return readonly_vector(a.indices.data(), a.indices.size(), self);
                             })
      .def("__len__", &Adjacency::rows)
      .def(
          "__getitem__",
          [](py::object self, py::ssize_t i) {
            const auto& a = self.cast<const Adjacency&>();
            const auto n = static_cast<py::ssize_t>(a.rows());
            const py::ssize_t k = i < 0 ? i + n : i;
            if (k < 0 || k >= n)
              throw jndmesh::IndexOutOfRange("row " + std::to_string(i) + " out of range for " + std::to_string(n) +
                                             " rows");
            const auto row = a[static_cast<std::size_t>(k)];
            return readonly_vector(row.first, row.size(), self);
          },
          py::arg("i"), "Row i as a read-only int32 view.")
      .def("__repr__", [](const Adjacency& a) {
        return "<jndmesh.Adjacency: " + std::to_string(a.rows()) + " rows, " + std::to_string(a.nnz()) + " entries>";
      });

  py::class_<Mesh>(m, "Mesh", R"doc(
An immutable triangle mesh (OpenMesh array kernel, double precision) with its area-weighted
normals, bounding box and neighbourhood tables computed once.

``Mesh(vertices, faces)`` takes an (N, 3) float32/float64 array and an (M, 3) integer array (int32,
int64, uint32, ...) in any memory layout, read in place (no intermediate copy). Vertex and face order
are kept. Raises InputError (a ValueError) for a wrong shape or dtype, an empty mesh, NaN/inf
coordinates, a face repeating a vertex or non-manifold topology, and InputIndexError (an IndexError)
for a face index outside [0, N). Array attributes are read-only NumPy views of the C++ storage.)doc")
      .def(py::init(&make_mesh), py::arg("vertices"), py::arg("faces"))
      .def_static(
          "load",
          [](const std::filesystem::path& path, bool triangulate) {
            py::gil_scoped_release release;
            return std::make_unique<Mesh>(jndmesh::read_mesh(path.string(), jndmesh::ReadOptions{triangulate}));
          },
          py::arg("path"), py::arg("triangulate") = true, R"doc(
Read a mesh file (OBJ, OFF, PLY ascii/binary, STL ascii/binary, OM; chosen by extension).
Polygons are split into triangle fans around their first vertex unless ``triangulate=False``, which
rejects them. Raises MeshIOError (an OSError) for a missing, unreadable, truncated or unparsable
file, and InputError/InputIndexError (message prefixed by the path) for invalid content.
OBJ, OFF, PLY and STL coordinates pass through OpenMesh in single precision; OM keeps doubles.)doc")
      .def(
          "save",
          [](const Mesh& self, const std::filesystem::path& path, py::object binary) {
            jndmesh::WriteOptions opt;
            if (!binary.is_none())
              opt.encoding = binary.cast<bool>() ? jndmesh::Encoding::Binary : jndmesh::Encoding::Ascii;
            py::gil_scoped_release release;
            jndmesh::write_mesh(self, path.string(), opt);
          },
          py::arg("path"), py::arg("binary") = py::none(), R"doc(
Write the mesh (format by extension). ``binary=None`` writes PLY, STL and OM in binary and OBJ, OFF
as text. The file is written to a temporary name and renamed: an error never leaves a partial file.)doc")
      .def_static(
          "from_trimesh", [](const py::object& tm) { return make_mesh(tm.attr("vertices"), tm.attr("faces")); },
          py::arg("mesh"), "Build from any object with `vertices` and `faces` arrays (trimesh.Trimesh, and the like).")
      .def_property_readonly("n_vertices", &Mesh::n_vertices)
      .def_property_readonly("n_faces", &Mesh::n_faces)
      .def_property_readonly(
          "vertices",
          [](py::object self) {
            const auto& mesh = self.cast<const Mesh&>();
            return readonly_view(mesh.vertices().data(), mesh.n_vertices(), 3, self);
          },
          "(N, 3) float64 positions: a read-only view of OpenMesh's point storage.")
      .def_property_readonly(
          "faces",
          [](py::object self) {
            const auto& mesh = self.cast<const Mesh&>();
            return readonly_view(mesh.faces().data(), mesh.n_faces(), 3, self);
          },
          "(M, 3) int32 vertex indices, in input order and orientation (read-only view).")
      .def_property_readonly(
          "vertex_normals",
          [](py::object self) {
            const auto& mesh = self.cast<const Mesh&>();
            return readonly_view(mesh.vertex_normals().data(), mesh.n_vertices(), 3, self);
          },
          "(N, 3) area-weighted unit vertex normals (zero for an isolated vertex); read-only view.")
      .def_property_readonly(
          "face_normals",
          [](py::object self) {
            const auto& mesh = self.cast<const Mesh&>();
            return readonly_view(mesh.face_normals().data(), mesh.n_faces(), 3, self);
          },
          "(M, 3) unit face normals, right-hand rule (zero for a zero-area face); read-only view.")
      .def_property_readonly(
          "face_areas",
          [](py::object self) {
            const auto& mesh = self.cast<const Mesh&>();
            return readonly_vector(mesh.face_areas().data(), mesh.n_faces(), self);
          },
          "(M,) face areas; read-only view.")
      .def_property_readonly(
          "triangle_triangle_adjacency",
          [](py::object self) {
            const auto& mesh = self.cast<const Mesh&>();
            return readonly_view(mesh.face_adjacency().data(), mesh.n_faces(), 3, self);
          },
          "(M, 3) int32, libigl's triangle_triangle_adjacency layout: entry (f, i) is the face across edge "
          "(F[f, i], F[f, (i + 1) % 3]), -1 on a boundary.")
      .def_property_readonly("vertex_faces", &Mesh::vertex_faces, py::return_value_policy::reference_internal,
                             "One-ring faces of each vertex (Adjacency).")
      .def_property_readonly("vertex_neighbors", &Mesh::vertex_neighbors, py::return_value_policy::reference_internal,
                             "One-ring vertices of each vertex (Adjacency).")
      .def_property_readonly("two_ring_faces", &Mesh::two_ring_faces, py::return_value_policy::reference_internal,
                             "Faces incident to each vertex or to one of its one-ring vertices (Adjacency).")
      .def_property_readonly(
          "bounds",
          [](const Mesh& mesh) {
            py::array_t<double> b({2, 3});
            auto r = b.mutable_unchecked<2>();
            for (int k = 0; k < 3; ++k) {
              r(0, k) = mesh.bounding_box().min[k];
              r(1, k) = mesh.bounding_box().max[k];
            }
            return b;
          },
          "(2, 3) array: minimum and maximum corner of the bounding box (a new array).")
      .def_property_readonly(
          "diagonal", [](const Mesh& mesh) { return mesh.bounding_box().diagonal(); },
          "Length of the bounding-box diagonal (the scene scale D of MODEL_NOTES).")
      .def("statistics", &statistics_dict, "Counts and sizes: vertices, faces, edges, boundary edges, area, ...")
      .def(py::pickle(
          [](py::object self) {
            py::object np = py::module_::import("numpy");
            return py::make_tuple(np.attr("array")(self.attr("vertices")), np.attr("array")(self.attr("faces")));
          },
          [](const py::tuple& t) {
            if (t.size() != 2) throw jndmesh::InvalidInput("invalid pickled Mesh state");
            return make_mesh(t[0], t[1]);
          }))
      .def("__repr__", [](const Mesh& mesh) {
        return "<jndmesh.Mesh: " + std::to_string(mesh.n_vertices()) + " vertices, " + std::to_string(mesh.n_faces()) +
               " faces>";
      });

  // trimesh's face_adjacency is a list of face pairs, not this layout: the old name stays, deprecated.
  auto mesh_class = py::reinterpret_borrow<py::class_<Mesh>>(m.attr("Mesh"));
  deprecated_alias(mesh_class, "face_adjacency", "triangle_triangle_adjacency");
  m.def("supported_extensions", &jndmesh::supported_extensions, "File extensions Mesh.load and Mesh.save accept.");
}

}  // namespace jndmesh_bindings
