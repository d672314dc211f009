// jndmesh._core: the thin pybind11 layer over the C++ library. It converts arguments, releases the GIL
// around C++ work, maps C++ exceptions to Python ones, and returns results as NumPy views of C++
// storage. Behaviour belongs in the C++ library or in the Python package, not here.
#include <limits>
#include <pybind11/pybind11.h>

#include <cstring>

#include <jndmesh/jndmesh.hpp>

#include "bindings.hpp"

namespace py = pybind11;

namespace {

// Python exception classes. Each derives from jndmesh.Error and from the builtin a user would catch
// anyway (ValueError, IndexError, OSError), so `except ValueError` keeps working.
PyObject* make_exception(py::module_& m, const char* name, PyObject* base, PyObject* builtin, const char* doc) {
  PyObject* bases = base ? PyTuple_Pack(2, base, builtin) : PyTuple_Pack(1, builtin);
  const std::string qualified = std::string("jndmesh.") + name;  // shown as jndmesh.InputError
  PyObject* cls = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases, nullptr);
  Py_DECREF(bases);
  if (!cls) throw py::error_already_set();
  m.add_object(name, py::handle(cls));
  return cls;
}

// Raise `type` with `msg`, whose bytes need not be UTF-8 (a path or a file's bytes quoted in it):
// PyErr_SetString would raise a UnicodeDecodeError instead, losing the reason.
void set_error(PyObject* type, const char* msg) {
  PyObject* text = PyUnicode_DecodeUTF8(msg, static_cast<Py_ssize_t>(std::strlen(msg)), "backslashreplace");
  if (!text) {
    PyErr_Clear();
    PyErr_SetString(type, "(an error whose message could not be decoded)");
    return;
  }
  PyErr_SetObject(type, text);
  Py_DECREF(text);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "jndmesh compiled core (C++17, OpenMesh, Eigen, OpenMP). Use the `jndmesh` package.";
  m.attr("__version__") = jndmesh::version_string;

  static PyObject* error = make_exception(m, "Error", nullptr, PyExc_Exception, "Base class of jndmesh's errors.");
  static PyObject* input_error =
      make_exception(m, "InputError", error, PyExc_ValueError,
                     "Invalid input: wrong shape or dtype, NaN/inf coordinates, empty or non-manifold mesh.");
  static PyObject* index_error = make_exception(m, "InputIndexError", error, PyExc_IndexError,
                                                "An index out of range, e.g. a face naming a missing vertex.");
  static PyObject* io_error =
      make_exception(m, "MeshIOError", error, PyExc_OSError, "A mesh file that cannot be opened, parsed or written.");
  static PyObject* memory_error =
      make_exception(m, "OutOfMemoryError", error, PyExc_MemoryError,
                     "A request that would not fit in the memory this process can use (checked before allocating).");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const jndmesh::OutOfMemory& e) {
      set_error(memory_error, e.what());
    } catch (const jndmesh::IndexOutOfRange& e) {
      set_error(index_error, e.what());
    } catch (const jndmesh::InvalidInput& e) {
      set_error(input_error, e.what());
    } catch (const jndmesh::IOError& e) {
      set_error(io_error, e.what());
    } catch (const jndmesh::Error& e) {
      set_error(error, e.what());
    }
  });

  m.def("num_threads", &jndmesh::num_threads,
        "Number of threads jndmesh's parallel loops use (OpenMP's default unless set).");
  m.def(
      "set_num_threads",
      [](const py::object& n) {
        // Any Python integer (a bool is not one): a value beyond int, or a float, gave pybind11's
        // "incompatible function arguments" TypeError instead of the range message.
        if (!PyLong_Check(n.ptr()) || PyBool_Check(n.ptr()))
          throw jndmesh::InvalidInput("set_num_threads: the thread count must be an integer, got " +
                                      py::repr(n).cast<std::string>());
        int overflow = 0;
        const long long v = PyLong_AsLongLongAndOverflow(n.ptr(), &overflow);
        if (overflow || v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
          throw jndmesh::InvalidInput("set_num_threads: the thread count must be in 0..64 per core, got " +
                                      py::repr(n).cast<std::string>());
        jndmesh::set_num_threads(static_cast<int>(v));
      },
      py::arg("n"),
      "Set the thread count of jndmesh's parallel loops for the whole process (0: OpenMP's default). "
      "Results do not depend on it.");
  m.def("available_memory", &jndmesh::available_memory,
        "Bytes this process can still allocate: the smallest of the system's MemAvailable, the cgroup's "
        "limit less its usage, RLIMIT_AS/RLIMIT_DATA less the mapped size, and $JNDMESH_MEMORY_LIMIT less the "
        "resident set (2**64 - 1 where none is known).");
  m.def("require_memory", &jndmesh::require_memory, py::arg("nbytes"), py::arg("what"),
        "Raise OutOfMemoryError naming `what` when `nbytes` exceed available_memory().");
  m.def("has_openmp", &jndmesh::has_openmp, "True when the core was built with OpenMP.");

  jndmesh_bindings::bind_mesh(m);
  jndmesh_bindings::bind_model(m);
  jndmesh_bindings::bind_jnd(m);
  jndmesh_bindings::bind_applications(m);
}
