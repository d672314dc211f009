// Helpers shared by the binding units: zero-copy NumPy views of C++ storage.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstddef>
#include <string>
#include <vector>

#include <jndmesh/adjacency.hpp>
#include <jndmesh/analyze.hpp>
#include <jndmesh/errors.hpp>
#include <jndmesh/jnd.hpp>
#include <jndmesh/mesh.hpp>
#include <jndmesh/scene.hpp>

// Every bound class refuses an instance whose C++ object was never made (`jndmesh.Mesh.__new__(
// jndmesh.Mesh)` without __init__): pybind11 would hand the function an unconstructed object, which read
// garbage or crashed. The check is in the argument caster, so it covers every function, method and
// property that takes one of these types; it raises jndmesh.InputError. (Each binding unit includes
// this header before its first use of the types, as the specializations must be seen everywhere.)
#define JNDMESH_CHECKED_CASTER(T, NAME)                                                              \
  namespace pybind11::detail {                                                                       \
  template <>                                                                                        \
  class type_caster<T> : public type_caster_base<T> {                                                \
   public:                                                                                           \
    bool load(handle src, bool convert) {                                                            \
      if (!type_caster_base<T>::load(src, convert)) return false;                                    \
      if (!src.is_none() && isinstance<T>(src)) {                                                    \
        auto* inst = reinterpret_cast<instance*>(src.ptr());                                         \
        const value_and_holder vh = inst->get_value_and_holder(get_type_info(typeid(T)), false);     \
        /* made by __init__ or __setstate__ (its holder), or handed out by reference (registered) */ \
        if (!vh || !(vh.holder_constructed() || vh.instance_registered()))                           \
          throw ::jndmesh::InvalidInput("this jndmesh." NAME                                         \
                                        " was never initialized (made with __new__ and "             \
                                        "no __init__)");                                             \
      }                                                                                              \
      return true;                                                                                   \
    }                                                                                                \
  };                                                                                                 \
  }
JNDMESH_CHECKED_CASTER(jndmesh::Mesh, "Mesh")
JNDMESH_CHECKED_CASTER(jndmesh::Adjacency, "Adjacency")
JNDMESH_CHECKED_CASTER(jndmesh::FaceAnalysis, "FaceAnalysis")
JNDMESH_CHECKED_CASTER(jndmesh::EdgeAnalysis, "EdgeAnalysis")
JNDMESH_CHECKED_CASTER(jndmesh::JndResult, "JndResult")
#undef JNDMESH_CHECKED_CASTER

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

/// An enumeration's values and their Python spellings: one table serves both directions.
template <typename E>
using Names = std::vector<std::pair<E, const char*>>;

/// The Python spelling of `e` in `names`.
template <typename E>
const char* name_of(const Names<E>& names, E e) {
  for (const auto& [x, name] : names)
    if (x == e) return name;
  return "";
}

/// The value `s` spells in `names`, or nullptr.
template <typename E>
const E* value_of(const Names<E>& names, const std::string& s) {
  for (const auto& [e, name] : names)
    if (s == name) return &e;
  return nullptr;
}

/// "'a' or 'b'": the spellings, for messages.
template <typename E>
std::string spellings(const Names<E>& names, const char* sep = " or ", bool quote = true) {
  std::string all;
  for (const auto& [e, name] : names)
    all += (all.empty() ? "" : sep) + (quote ? "'" + std::string(name) + "'" : std::string(name));
  return all;
}

inline const Names<jndmesh::UnseenFaces> kUnseenFaces = {{jndmesh::UnseenFaces::Count, "count"},
                                                         {jndmesh::UnseenFaces::Ignore, "ignore"}};

/// `unseen_faces` from its Python spelling ("count" or "ignore"), for the JND and the subdivision.
inline jndmesh::UnseenFaces parse_unseen_faces(const std::string& s) {
  if (const auto* e = value_of(kUnseenFaces, s)) return *e;
  throw jndmesh::InvalidInput("unseen_faces must be " + spellings(kUnseenFaces) + ", got '" + s + "'");
}

/// What a progress callback returned: None or True go on, False stops. Anything else raises
/// jndmesh.InputError in Python, thrown as error_already_set (the callers keep it as the pending error):
/// never a C++ cast error through the computation's threads, which would end the process.
inline bool keep_going(const py::object& r, const char* who) {
  if (r.is_none()) return true;
  if (PyBool_Check(r.ptr())) return r.ptr() == Py_True;
  if (py::isinstance(r, py::module_::import("numpy").attr("bool_"))) return PyObject_IsTrue(r.ptr()) == 1;
  const std::string msg = std::string(who) + " must return None or a bool, got " + Py_TYPE(r.ptr())->tp_name;
  PyErr_SetString(py::module_::import("jndmesh._core").attr("InputError").ptr(), msg.c_str());
  throw py::error_already_set();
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

/// A read-only property `old_name` that returns `new_name` with a DeprecationWarning (a renamed field).
template <class T>
void deprecated_alias(py::class_<T>& c, const char* old_name, const char* new_name) {
  const std::string message = std::string(old_name) + " is deprecated: use " + new_name;
  const std::string target = new_name;
  c.def_property_readonly(
      old_name,
      [message, target](py::object self) -> py::object {
        if (PyErr_WarnEx(PyExc_DeprecationWarning, message.c_str(), 1) < 0) throw py::error_already_set();
        return self.attr(target.c_str());
      },
      ("Deprecated alias of " + target + ".").c_str());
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
