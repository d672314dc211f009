// Helpers shared by the binding units: zero-copy NumPy views of C++ storage.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstddef>
#include <vector>

#include <jndmesh/scene.hpp>

namespace jndmesh_bindings {

namespace py = pybind11;

/// A read-only NumPy view of `rows x cols` elements at `data` (C order) that keeps `owner` alive:
/// the array's `.base` is `owner`, so the memory outlives every Python reference to the owner.
template <class T>
py::array readonly_view(const T* data, std::size_t rows, std::size_t cols, py::handle owner) {
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(rows)};
  std::vector<py::ssize_t> strides{static_cast<py::ssize_t>((cols > 0 ? cols : 1) * sizeof(T))};
  if (cols > 0) {
    shape.push_back(static_cast<py::ssize_t>(cols));
    strides.push_back(static_cast<py::ssize_t>(sizeof(T)));
  }
  py::array a(py::dtype::of<T>(), shape, strides, data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

/// A read-only 1-D view (cols = 0 means "no second axis").
template <class T>
py::array readonly_vector(const T* data, std::size_t n, py::handle owner) {
  return readonly_view(data, n, 0, owner);
}

/// Binds the Eigen vector member `member` of T as a read-only view property (a uint8 flag vector as
/// a bool view when `as_bool`).
template <class T, class Vector>
void vector_property(py::class_<T>& c, const char* name, Vector T::*member, const char* doc, bool as_bool = false) {
  c.def_property_readonly(
      name,
      [member, as_bool](py::object self) -> py::object {
        const Vector& v = self.cast<const T&>().*member;
        py::array a = readonly_vector(v.data(), static_cast<std::size_t>(v.size()), self);
        return as_bool ? a.attr("view")("bool") : py::object(a);
      },
      doc);
}

/// Binds the row-major Eigen matrix member `member` of T as a read-only (rows, cols) view property.
template <class T, class Matrix>
void matrix_property(py::class_<T>& c, const char* name, Matrix T::*member, const char* doc) {
  static_assert(Matrix::IsRowMajor, "matrix_property views C-ordered (row-major) storage");
  c.def_property_readonly(
      name,
      [member](py::object self) {
        const Matrix& a = self.cast<const T&>().*member;
        return readonly_view(a.data(), static_cast<std::size_t>(a.rows()), static_cast<std::size_t>(a.cols()), self);
      },
      doc);
}

void bind_mesh(py::module_& m);
void bind_model(py::module_& m);
void bind_jnd(py::module_& m);
void bind_applications(py::module_& m);

/// The scene dict conversion of model_bindings.cpp (None: the default scene).
jndmesh::Scene scene_or_default(const py::object& scene);

}  // namespace jndmesh_bindings
